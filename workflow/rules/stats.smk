# Statistics over every run and the robustness test, and the claims table (summary.md).


rule stats:
    """Normality, omnibus and post hoc tests, robustness tests and the claims table."""
    input:
        coevolution=COEVOLUTION_GENERATIONS,
        afpo=AFPO_GENERATIONS,
        robustness=f"{ROBUSTNESS_DIR}/{layout.ROBUSTNESS_TSV}",
        methods=METHODS_BODIES,
        environments=[f"{ENVIRONMENTS_DIR}/{layout.ENVIRONMENT_TESTS}.tsv"] if ENV else [],
    output:
        summary=report(
            STATS_OUTPUTS[0],
            category="Statistics",
            labels={"table": "summary and claims"},
        ),
        tables=STATS_OUTPUTS[1:],
    params:
        config=used_config,
        results=results_dir,
        out=output_dir,
        settings=STATS_SETTINGS,
    log:
        f"{LOGS}/stats.log",
    benchmark:
        f"{BENCHMARKS}/stats.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "softcoevo stats --config {params.config:q} --results {params.results:q} --out {params.out:q} > {log:q} 2>&1"
