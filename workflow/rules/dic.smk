# DIC stage: results/ingest/{test}.nc -> results/dic/{test}.nc, one job per test (frames
# looped inside; DESIGN 6b: per-job start-up ~0.6 s). Bumping CODE_VERSIONS["dic"] re-runs it.


rule dic:
    input:
        ingest="results/ingest/{test}.nc",
    output:
        nc="results/dic/{test}.nc",
    params:
        code=CODE_VERSIONS["dic"],
        cfg=section_json("dic"),
    threads: 2
    log:
        "results/logs/dic/{test}.log",
    conda:
        "../envs/vppdic.yaml"
    script:
        "../scripts/dic.py"


ALL_TARGETS.extend(expand("results/dic/{test}.nc", test=TEST_IDS))
