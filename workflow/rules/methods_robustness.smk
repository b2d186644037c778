# The robustness of the methods: every run's best SAM (each planned strategy x n, and every AFPO seed)
# under the first methods_robustness.n_controllers offset sets of the robustness test's draw.


if METHODS["enabled"]:

    rule methods_robustness:
        """Simulate every run's best SAM with the robustness test's random controllers; one row per body."""
        input:
            coevolution=COEVOLUTION_BEST,
            afpo=AFPO_BEST,
        output:
            bodies=METHODS_BODIES[0],
        params:
            config=used_config,
            results=results_dir,
            out=output_dir,
            settings=METHODS_SETTINGS,
        log:
            f"{LOGS}/methods_robustness.log",
        benchmark:
            f"{BENCHMARKS}/methods_robustness.tsv"
        threads: config["threads"]
        resources:
            mem_mb=2000,
            runtime=methods_robustness_runtime,
        shell:
            "softcoevo methods-robustness --config {params.config:q} --results {params.results:q}"
            " --out {params.out:q} --threads {threads:q} > {log:q} 2>&1"
