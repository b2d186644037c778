"""Figure of the environment study: the evolved-in x tested-in tables as heat maps (softcoevo.environments)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from softcoevo import layout
from softcoevo.figures.common import plt, save_figure


def plot_environments(own: pd.DataFrame, random: pd.DataFrame, out_dir: str | Path) -> list[Path]:
    """``fig_environments.png/.pdf``: left, the mean fitness of each run's fittest SAM with its own
    controller; right, the fittest SAM of each environment under random controllers (mean), in mm.
    Both are ``environments.cross_table``s (evolved-in rows, tested-in columns, metres)."""
    panels = [(own, "fittest SAM of each run, own controller\n(mean over runs, mm)"),
              (random, "fittest SAM of each environment,\nrandom controllers (mean, mm)")]
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4.0))
    for ax, (table, title) in zip(axes, panels):
        values = 1e3 * table.to_numpy(dtype=float)
        im = ax.imshow(values, cmap="viridis")
        ax.set_xticks(range(len(table.columns)), table.columns)
        ax.set_yticks(range(len(table.index)), table.index)
        ax.set_xlabel("tested in")
        ax.set_ylabel("evolved in")
        ax.set_title(title, fontsize=10)
        finite = values[np.isfinite(values)]
        mid = (finite.min() + finite.max()) / 2 if len(finite) else 0.0
        for (i, j), v in np.ndenumerate(values):
            ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=9, color="black" if v > mid else "white")
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.tight_layout()
    return save_figure(fig, out_dir, layout.ENVIRONMENT_FIGURE, dpi=150)
