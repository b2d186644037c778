# The interactive 3-D pages (softcoevo view) of the fittest SAMs of the robustness test, beside the figures.


rule viewer:
    """The fittest SAM of a method (the robustness test's pick) in 3-D, its motion with self-collision on and off."""
    input:
        viewer_best,
    output:
        report(
            VIEWER_PAGE,
            category="Viewer",
            labels={"page": "{method}", "file": layout.VIEWER_PAGE},
        ),
    params:
        config=used_config,
        settings=VIEWER_SETTINGS,
    log:
        f"{LOGS}/viewer_{{method}}.log",
    benchmark:
        f"{BENCHMARKS}/viewer_{{method}}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "softcoevo view {input:q} --config {params.config:q} --compare self_collisions=off --out {output:q} > {log:q} 2>&1"
