# Every figure of the study, from the finished runs, the robustness test and the statistics.


rule figures:
    """Fig. 1-3, the best SAM's animation and phase map (PNG for the report, PDF for print)."""
    input:
        coevolution=COEVOLUTION_BEST + COEVOLUTION_GENERATIONS,
        afpo=AFPO_BEST + AFPO_GENERATIONS,
        robustness=ROBUSTNESS_OUTPUTS,
        methods=METHODS_BODIES,
        stats=STATS_OUTPUTS,
    output:
        fig1_png=report_figure(f"{layout.FIG_CONVERGENCE}.png", "Fig. 1 convergence"),
        fig1_pdf=f"{FIGURES_DIR}/{layout.FIG_CONVERGENCE}.pdf",
        fig2_png=report_figure(f"{layout.FIG_ROBUSTNESS}.png", "Fig. 2 robustness"),
        fig2_pdf=f"{FIGURES_DIR}/{layout.FIG_ROBUSTNESS}.pdf",
        fig3_png=report_figure(f"{layout.FIG_MORPHOLOGIES}.png", "Fig. 3 morphologies"),
        fig3_pdf=f"{FIGURES_DIR}/{layout.FIG_MORPHOLOGIES}.pdf",
        animation=report_figure(layout.ANIMATION_GIF, "best SAM animation"),
        phase_png=report_figure(f"{layout.PHASE_MAP}.png", "best SAM phase map"),
        phase_pdf=f"{FIGURES_DIR}/{layout.PHASE_MAP}.pdf",
        methods=[f"{FIGURES_DIR}/{layout.FIG_METHODS_ROBUSTNESS}.{ext}" for ext in ("png", "pdf")] if METHODS["enabled"] else [],
    params:
        config=used_config,
        results=results_dir,
        out=output_dir,
        settings=FIGURES_SETTINGS,
    log:
        f"{LOGS}/figures.log",
    benchmark:
        f"{BENCHMARKS}/figures.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    shell:
        "softcoevo figures --config {params.config:q} --results {params.results:q} --out {params.out:q} > {log:q} 2>&1"
