# The environment study (config `environments`): coevolution runs evolved in the presets other than
# the config's own (those are the main study's runs), then the evolved-in x tested-in tables, the
# home-advantage tests and their figure. Rules as in coevolution.smk; docs/environment.md.


rule environment_coevolution:
    """One coevolution run of the environment study, evolved in a preset other than the config's own."""
    input:
        neat_configs=neat_config_files,
    output:
        **run_outputs(ENVIRONMENT_RUN),
    wildcard_constraints:
        preset="|".join(ENV_AWAY) or "(?!)",
    params:
        config=environment_config_file,
        out=output_dir,
        settings=environment_settings,
        attempt=environment_attempt,
    log:
        f"{LOGS}/environments/{{preset}}/coevolution/{{strategy}}/n{{n}}/seed{{seed}}.log",
    benchmark:
        f"{BENCHMARKS}/environments/{{preset}}/coevolution/{{strategy}}/n{{n}}/seed{{seed}}.tsv"
    threads: config["threads"]
    resources:
        mem_mb=1500,
        runtime=environment_coevolution_runtime,
    shell:
        "softcoevo coevolve --config {params.config:q} --strategy {wildcards.strategy:q} --n {wildcards.n:q}"
        " --seed {wildcards.seed:q} --out {params.out:q} --threads {threads:q}"
        " --attempt {params.attempt:q} > {log:q} 2>&1"


rule environments:
    """Every run's fittest SAM tested in every environment; the fittest per environment under random
    controllers; the home-advantage tests; fig_environments."""
    input:
        best=ENV_BEST,
    output:
        tables=[f"{ENVIRONMENTS_DIR}/{t}.tsv" for t in layout.ENVIRONMENT_TABLES],
        summary=report(f"{ENVIRONMENTS_DIR}/{layout.SUMMARY_MD}", category="Environments", labels={"table": "environment study"}),
        figure=report(f"{ENVIRONMENTS_DIR}/{layout.ENVIRONMENT_FIGURE}.png", category="Environments", labels={"figure": "environments"}),
        figure_pdf=f"{ENVIRONMENTS_DIR}/{layout.ENVIRONMENT_FIGURE}.pdf",
    params:
        config=used_config,
        results=results_dir,
        out=output_dir,
        settings=ENVIRONMENTS_SETTINGS,
    log:
        f"{LOGS}/environments.log",
    benchmark:
        f"{BENCHMARKS}/environments.tsv"
    threads: config["threads"]
    resources:
        mem_mb=2000,
        runtime=environments_runtime,
    shell:
        "softcoevo environments --config {params.config:q} --results {params.results:q} --out {params.out:q}"
        " --threads {threads:q} > {log:q} 2>&1"
