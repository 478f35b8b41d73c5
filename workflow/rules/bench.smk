# Accuracy-versus-time studies (not part of `all`): snakemake bench --cores 2


rule bench:
    output:
        h5="results/bench/accuracy_cost.h5",
        figure="results/figures/accuracy_cost.png",
        md="results/bench/accuracy_cost.md",
    params:
        code=CODE_VERSIONS["report"],
    log:
        "results/logs/bench/accuracy_cost.log",
    threads: 2
    conda:
        "../envs/vppdic.yaml"
    shell:
        "vppdic bench accuracy-cost --out {output.h5} --figure {output.figure} "
        "--threads {threads} > {log} 2>&1"
