"""Build every figure of the study from a results directory (no evolution; two single simulations).

Figures whose inputs are absent are skipped with a message naming the missing file; the others are
still drawn.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from softcoevo import layout
from softcoevo.bodies import LoadedSam, fittest, validate_materials
from softcoevo.canvas import DIMS, flat_to_xyz
from softcoevo.figures.common import save_figure
from softcoevo.layout import locate, read_sams_json
from softcoevo.stats.groups import collect_runs, threshold_metres

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig


def best_json_paths(results_dir: str | Path, config: StudyConfig, *, method: str) -> list[Path]:
    """The existing best.json files of the robustness strategy (method coevolution) or of AFPO."""
    if method == "coevolution":
        strategy = config.robustness.strategy
        coev = config.coevolution
        paths = [layout.coevolution_run_dir(results_dir, strategy, n, s) / layout.BEST_JSON for n in coev.n_values for s in coev.seeds]
    elif method == "afpo":
        paths = [layout.afpo_run_dir(results_dir, s) / layout.BEST_JSON for s in config.afpo.seeds]
    else:
        raise ValueError(f"method must be 'coevolution' or 'afpo', got {method!r}")
    return [p for p in paths if locate(p) is not None]


def _sams_for_fig3(results_dir: Path, config: StudyConfig, gaps: list[str]) -> list[tuple[str, object]]:
    """(title, materials) of the tested SAMs: robustness/sams.json when present, else the best.json files."""
    sams_json = layout.robustness_dir(results_dir) / layout.SAMS_JSON
    out: list[tuple[str, object]] = []
    if sams_json.is_file():
        data = read_sams_json(sams_json)
        order = {"afpo": 0, "published": 1, "user": 2, "coevolution": 3}
        for label, info in sorted(data.items(), key=lambda kv: order.get(kv[1].get("role", "user"), 2)):
            m = validate_materials(flat_to_xyz(info["materials"], tuple(info.get("dims", DIMS))), source=f"{sams_json}[{label}]")
            out.append((_fig3_title(label, info.get("role", "user"), str(info.get("source", ""))), m))
        return out
    gaps.append(f"{sams_json}: missing; Fig. 3 uses the fittest best.json of each method instead")
    for method in ("afpo", "coevolution"):
        paths = best_json_paths(results_dir, config, method=method)
        if not paths:
            gaps.append(f"{results_dir}: no {method} best.json found for Fig. 3")
            continue
        sam = fittest(paths)
        out.append((_fig3_title(sam.label, method, sam.source), sam.materials))
    return out


def _fig3_title(label: str, role: str, source: str = "") -> str:
    """Panel title: the method, and the run the SAM came from (e.g. ``coevolution NF/n2/seed3``)."""
    parts = Path(source.split("#")[0]).parent.parts
    run = ""
    if role == "coevolution" and "coevolution" in parts:
        run = "/".join(parts[parts.index("coevolution") + 1 :])
    elif role == "afpo" and "afpo" in parts:
        run = "/".join(parts[parts.index("afpo") + 1 :])
    names = {"afpo": "AFPO", "coevolution": "coevolution", "published": f"authors' AFPO SAM ({label})"}
    title = names.get(role, label)
    return f"{title} {run}".strip()


def build_figures(config: StudyConfig, *, results: str | Path, out: str | Path, animate: bool = True) -> tuple[list[Path], list[str]]:
    """Draw Fig. 1-3, the animation and the phase map into ``out``; return (files written, gaps)."""
    from softcoevo.figures.convergence import plot_convergence
    from softcoevo.figures.morphology import plot_morphologies
    from softcoevo.figures.phasemap import plot_phase_map
    from softcoevo.figures.violins import plot_robustness
    from softcoevo.runio import output_dir
    from softcoevo.stats.measure import measure_of
    from softcoevo.stats.robust import metrics_for, read_robustness

    results = Path(results)
    out = output_dir(out, within=results)  # a real directory, also below results (no planted link)
    written: list[Path] = []
    coev = config.coevolution
    collected = collect_runs(results, strategies=coev.strategies, n_values=coev.n_values, seeds=coev.seeds)
    gaps = list(collected.gaps)
    thr = threshold_metres(float(config.stats.threshold_voxel_lengths))
    measure = measure_of(config)
    fig, _ = plot_convergence(collected.curves, strategies=list(coev.strategies), n_values=list(coev.n_values), threshold_m=thr,
                              measure=measure)
    written += save_figure(fig, out, layout.FIG_CONVERGENCE)

    rob_dir = layout.robustness_dir(results)
    try:
        rob = read_robustness(rob_dir / layout.ROBUSTNESS_TSV)
        sams = read_sams_json(rob_dir / layout.SAMS_JSON)
        roles = {k: v.get("role", "user") for k, v in sams.items()}
        metric = metrics_for(rob, measure.name)[0] if not measure.is_paper else "displacement_yz"  # the study's reading
        fig, _, _ = plot_robustness(rob, roles=roles, metric=metric)
        written += save_figure(fig, out, layout.FIG_ROBUSTNESS)
    except (FileNotFoundError, ValueError) as exc:
        gaps.append(f"Fig. 2 skipped: {exc}")

    if config.methods_robustness.enabled:
        from softcoevo.figures.violins import plot_methods_robustness
        from softcoevo.stats.methods import methods_metrics, read_bodies

        try:
            bodies = read_bodies(layout.methods_robustness_dir(results) / layout.METHODS_BODIES_TSV)
            metric = next(iter(methods_metrics(bodies, measure.name)))  # the study's reading where bodies.tsv has it
            fig, _ = plot_methods_robustness(bodies, strategies=list(coev.strategies), metric=metric)
            written += save_figure(fig, out, layout.FIG_METHODS_ROBUSTNESS)
        except (FileNotFoundError, ValueError) as exc:
            gaps.append(f"robustness of the methods' figure skipped: {exc}")

    fig3 = _sams_for_fig3(results, config, gaps)
    if fig3:
        fig, _ = plot_morphologies(fig3)
        written += save_figure(fig, out, layout.FIG_MORPHOLOGIES)
    else:
        gaps.append("Fig. 3 skipped: no SAM found")

    paths = best_json_paths(results, config, method="coevolution")
    if not paths:
        gaps.append(f"animation and phase map skipped: no best.json of strategy {config.robustness.strategy} under {results / 'coevolution'}")
        return written, gaps
    best: LoadedSam = fittest(paths)
    title = f"fittest {best.label} (fitness {best.fitness:.4g} {measure.unit})"
    fig, _ = plot_phase_map(best.materials, best.offsets, title=title)
    written += save_figure(fig, out, layout.PHASE_MAP)
    if animate:
        from softcoevo.figures.animation import animate_sam

        try:
            animate_sam(best.materials, best.offsets, out / layout.ANIMATION_GIF, params=config.physics.params(), title=best.label)
            written.append(out / layout.ANIMATION_GIF)
        except ValueError as exc:
            gaps.append(f"animation skipped: {exc}")
    return written, gaps
