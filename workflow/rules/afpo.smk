# One AFPO baseline run per seed; checkpointed and resumed like the coevolution runs.


rule afpo:
    """Evolve SAMs with Age-Fitness Pareto Optimisation for one seed."""
    output:
        **run_outputs(AFPO_RUN),
    params:
        config=used_config,
        out=output_dir,
        settings=AFPO_SETTINGS,
        attempt=attempt_digest(AFPO_SETTINGS),
    log:
        f"{LOGS}/afpo/seed{{seed}}.log",
    benchmark:
        f"{BENCHMARKS}/afpo/seed{{seed}}.tsv"
    threads: config["threads"]
    resources:
        mem_mb=1500,
        runtime=afpo_runtime,
    shell:
        "softcoevo afpo --config {params.config:q} --seed {wildcards.seed:q} --out {params.out:q}"
        " --threads {threads:q} --attempt {params.attempt:q} > {log:q} 2>&1"


rule afpo_runs:
    """Every AFPO run of the config (`snakemake afpo_runs`)."""
    input:
        AFPO_BEST,
