# The robustness test: the fittest SAM of robustness.strategy (over all its n and seeds) and the
# fittest AFPO SAM, each driven by the same K random phase-offset sets.


rule robustness:
    """Simulate the fittest coevolution and AFPO SAMs with K shared random controllers."""
    input:
        coevolution=robustness_coevolution_best,
        afpo=AFPO_BEST,
        published=published_sams_file,
    output:
        offsets=f"{ROBUSTNESS_DIR}/{layout.OFFSET_SETS_NPY}",
        table=f"{ROBUSTNESS_DIR}/{layout.ROBUSTNESS_TSV}",
        sams=f"{ROBUSTNESS_DIR}/{layout.SAMS_JSON}",
    params:
        config=used_config,
        out=output_dir,
        settings=ROBUSTNESS_SETTINGS,
    log:
        f"{LOGS}/robustness.log",
    benchmark:
        f"{BENCHMARKS}/robustness.tsv"
    threads: config["threads"]
    resources:
        mem_mb=2000,
        runtime=robustness_runtime,
    shell:
        "softcoevo robustness --config {params.config:q} --coevolution {input.coevolution:q}"
        " --afpo {input.afpo:q} --out {params.out:q} --threads {threads:q} > {log:q} 2>&1"
