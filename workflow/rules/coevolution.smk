# One cooperative-coevolution run per (strategy, n, seed). The command checkpoints after every
# half-step into its output directory; checkpoint.json is deliberately not a declared output, so that
# Snakemake's removal of incomplete outputs before a rerun leaves it in place, and the command
# (--attempt) resumes it only when the previous attempt of the same job was interrupted (a forced or
# settings-triggered rerun starts afresh). A job whose run directory another Snakemake invocation is
# writing (a second checkout on the same results_dir) waits for it and then takes its finished run.


rule coevolution:
    """Coevolve SAMs and controllers for one strategy, collaborator count n and seed."""
    input:
        neat_configs=neat_config_files,
    output:
        **run_outputs(COEVOLUTION_RUN),
    params:
        config=used_config,
        out=output_dir,
        settings=COEVOLUTION_SETTINGS,
        attempt=attempt_digest(COEVOLUTION_SETTINGS),
    log:
        f"{LOGS}/coevolution/{{strategy}}/n{{n}}/seed{{seed}}.log",
    benchmark:
        f"{BENCHMARKS}/coevolution/{{strategy}}/n{{n}}/seed{{seed}}.tsv"
    threads: config["threads"]
    resources:
        mem_mb=1500,
        runtime=coevolution_runtime,
    shell:
        "softcoevo coevolve --config {params.config:q} --strategy {wildcards.strategy:q} --n {wildcards.n:q}"
        " --seed {wildcards.seed:q} --out {params.out:q} --threads {threads:q}"
        " --attempt {params.attempt:q} > {log:q} 2>&1"


rule coevolution_runs:
    """Every coevolution run of the config (a convenience target: `snakemake coevolution_runs`)."""
    input:
        COEVOLUTION_BEST,
