# Stiffness: EI_i and EI_p (Table II) per test from the load log (ingest) and from the DIC
# moment-curvature (profiles), with fit windows, standard errors and status flags.


rule stiffness:
    input:
        ingest="results/ingest/{test}.nc",
        profiles="results/profiles/{test}.nc",
    output:
        nc="results/stiffness/{test}.nc",
    params:
        code=CODE_VERSIONS["stiffness"],
        cfg=section_json("stiffness"),
    log:
        "results/logs/stiffness/{test}.log",
    conda:
        "../envs/vppdic.yaml"
    script:
        "../scripts/stiffness.py"


ALL_TARGETS.extend(expand("results/stiffness/{test}.nc", test=TEST_IDS))
