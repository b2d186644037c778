"""Fig. 1: mean best SAM fitness per generation over seeds, one panel per strategy, one line per n.

The fitness is the study's reading (softcoevo.stats.measure): the paper's corner rise in metres with the
threshold line, as published; another reading (the bending task's end rise or tip angle) in millimetres or
degrees, without the paper's threshold, which does not apply to it."""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd

from softcoevo.figures.common import plt
from softcoevo.stats.groups import LATTICE_M, mean_curve
from softcoevo.stats.measure import PAPER, Measure

PANEL_TITLES = {
    "NF": "n fittest vs all (NF)",
    "NW": "n worst vs all (NW)",
    "NFW": "n fittest and worst vs all (NFW)",
    "NR": "n random vs all (NR)",
}


def plot_convergence(
    curves: pd.DataFrame,
    *,
    strategies: Sequence[str],
    n_values: Sequence[int],
    threshold_m: float,
    confidence: float = 0.95,
    measure: Measure = PAPER,
):
    """Draw Fig. 1 and return ``(fig, axes)``; ``axes`` maps strategy -> its Axes.

    ``curves`` is :attr:`softcoevo.stats.groups.Collected.curves` (rows of the ``sam`` population).
    Each panel has one line per n with data (mean over seeds), a t-interval band where there are at
    least two seeds, and a dashed threshold line (the paper's reading only); a panel without data says so.
    """
    unit, factor = measure.display
    ncols = 2
    nrows = int(np.ceil(len(strategies) / ncols)) or 1
    fig, grid = plt.subplots(nrows, ncols, figsize=(10, 3.6 * nrows), sharex=True, sharey=True, squeeze=False)
    cmap = plt.get_cmap("tab10")
    colours = {int(n): cmap(i % 10) for i, n in enumerate(n_values)}
    axes: dict[str, object] = {}
    coev = curves[curves["method"] == "coevolution"] if len(curves) else curves
    for k, strategy in enumerate(strategies):
        ax = grid[k // ncols][k % ncols]
        axes[strategy] = ax
        letter = "abcdefgh"[k]
        ax.set_title(f"({letter}) {PANEL_TITLES.get(strategy, strategy)}", fontsize=10)
        sub = coev[coev["strategy"] == strategy] if len(coev) else coev
        drawn = 0
        for n in n_values:
            g = sub[sub["n"] == int(n)] if len(sub) else sub
            if g is None or g.empty:
                continue
            mc = mean_curve(g, confidence=confidence)
            if factor != 1.0:
                mc = mc.assign(**{c: mc[c] * factor for c in ("mean", "ci_low", "ci_high")})
            seeds = int(g["seed"].nunique())
            ax.plot(mc["generation"], mc["mean"], color=colours[int(n)], lw=1.4, label=f"n={n} ({seeds} seeds)")
            band = mc["n_seeds"] >= 2
            if band.any():
                ax.fill_between(mc["generation"][band], mc["ci_low"][band], mc["ci_high"][band], color=colours[int(n)], alpha=0.2, lw=0)
            drawn += 1
        if measure.is_paper:
            ax.axhline(threshold_m, color="k", ls="--", lw=1.0, label=f"threshold {threshold_m / LATTICE_M:g} vl = {threshold_m:g} m")
        if drawn == 0:
            ax.text(0.5, 0.5, "no runs found", transform=ax.transAxes, ha="center", va="center", color="0.4")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, loc="best", framealpha=0.7)
    for k in range(len(strategies), nrows * ncols):
        grid[k // ncols][k % ncols].set_visible(False)
    for ax in grid[-1]:
        ax.set_xlabel("generation")
    for row in grid:
        row[0].set_ylabel("best SAM fitness, mean over seeds (m)" if measure.is_paper else
                          f"best SAM {measure.name}{' at rest' if measure.at_rest else ''}, mean over seeds ({unit})")
    fig.suptitle(f"Mean fitness of the fittest SAM ({int(confidence * 100)}% t-interval bands)", fontsize=11)
    fig.tight_layout()
    return fig, axes
