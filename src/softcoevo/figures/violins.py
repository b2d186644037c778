"""Fig. 2: violins of the yz-plane displacement of each SAM under the same K random offset sets.

Under a reading at rest (the bending task) the violins show the study's reading instead (end rise in mm, tip
angle in degrees; softcoevo.stats.measure), and a set whose body was not at rest is left out like a diverged
one and counted under its SAM."""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd

from softcoevo.figures.common import plt
from softcoevo.physics.readings import UNITS
from softcoevo.stats.measure import DESCRIPTIONS, DISPLAY

ROLE_ORDER = {"afpo": 0, "published": 1, "user": 2, "coevolution": 3}
"""AFPO on the left and coevolution on the right, as in the paper; other arms in between."""


def violin_order(labels: Sequence[str], roles: dict[str, str]) -> list[str]:
    """SAM labels ordered AFPO, published, user SAMs, coevolution (stable within a role)."""
    return sorted(labels, key=lambda s: ROLE_ORDER.get(roles.get(s, "user"), 2))


def _axis(metric: str) -> tuple[str, str, float]:
    """(axis text without its unit, unit, factor) of a robustness metric: the displacements in mm as published,
    a reading of the end slab in its display unit."""
    if metric in ("displacement_yz", "displacement_z"):
        return ("yz-plane" if metric == "displacement_yz" else "z") + " displacement of the free end", "mm", 1000.0
    unit, factor = DISPLAY[UNITS[metric]]
    return f"{metric}: {DESCRIPTIONS[metric]}", unit, factor


def plot_robustness(df: pd.DataFrame, *, roles: dict[str, str] | None = None, metric: str = "displacement_yz"):
    """Draw Fig. 2 and return ``(fig, ax, parts)``; diverged simulations (and, where robustness.tsv records rest,
    those not at rest when read) are left out and counted.

    Each violin shows the kernel density, with the minimum, maximum and median marked, as in the paper.
    """
    from softcoevo.stats.robust import AT_REST

    roles = roles or {}
    labels = violin_order(list(dict.fromkeys(df["sam"].tolist())), roles)
    text, unit, factor = _axis(metric)
    data, ticks = [], []
    for s in labels:
        sub = df[df["sam"] == s]
        rest = AT_REST in sub.columns
        ok = sub[~sub["diverged"] & (sub[AT_REST] if rest else True)][metric].to_numpy(np.float64)
        ok = ok[np.isfinite(ok)]
        if ok.size == 0:
            raise ValueError(f"SAM {s!r} has no finite {metric} values to plot")
        data.append(ok * factor)  # millimetres read better than 1e-3 m
        role = {"afpo": "our AFPO", "published": "authors' AFPO", "coevolution": "coevolution"}.get(roles.get(s, "user"), "user SAM")
        if rest:
            nd, nr = int(sub["diverged"].sum()), int((~sub["diverged"] & ~sub[AT_REST]).sum())
            left = [f"{nd} diverged"] * bool(nd) + [f"{nr} not at rest"] * bool(nr)
            ticks.append(f"{s}\n{role}, K={len(sub)}" + "".join(f", {x}" for x in left))
        else:
            nd = int(len(sub) - ok.size)
            ticks.append(f"{s}\n{role}, K={len(sub)}" + (f", {nd} diverged" if nd else ""))
    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(labels), 4.2))
    pos = np.arange(1, len(labels) + 1)
    parts = ax.violinplot(data, positions=pos, showextrema=True, showmedians=True, widths=0.8)
    cmap = {"afpo": "#8c8c8c", "published": "#c49a6c", "user": "#9467bd", "coevolution": "#d62728"}
    for body, s in zip(parts["bodies"], labels):
        body.set_facecolor(cmap.get(roles.get(s, "user"), "#9467bd"))
        body.set_edgecolor("k")
        body.set_alpha(0.6)
    for key in ("cmins", "cmaxes", "cbars", "cmedians"):
        parts[key].set_color("k")
        parts[key].set_linewidth(1.0)
    for x, d in zip(pos, data):
        ax.plot([x], [d.mean()], marker="D", ms=4, color="w", mec="k", zorder=3)
    ax.set_xticks(pos, ticks, fontsize=8)
    ax.set_ylabel(f"{text} ({unit})")
    ax.set_title("Robustness under random phase-offset sets\n(bars: min, median, max; diamond: mean)", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return fig, ax, parts


def plot_methods_robustness(bodies: pd.DataFrame, *, strategies: Sequence[str], metric: str = "displacement_yz"):
    """The robustness of the methods: per method (AFPO, then each strategy) the per-body means of every run's best
    SAM, one dot per run over a violin of their distribution; returns ``(fig, ax)``.

    Beside Fig. 2: there each violin is one body under K controllers, here each dot is one body (one run)."""
    col = {"displacement_yz": "mean_yz", "displacement_z": "mean_z"}.get(metric, f"mean_{metric}")
    if col not in bodies.columns:
        raise ValueError(f"bodies.tsv has no column {col!r} for the metric {metric!r}")
    text, unit, factor = _axis(metric)
    text = text.split(":")[0].replace(" of the free end", "")  # a short label: the figure is 4.2 in high
    groups = [("AFPO", bodies[bodies["method"] == "afpo"])]
    groups += [(s, bodies[(bodies["method"] == "coevolution") & (bodies["strategy"] == s)]) for s in strategies]
    groups = [(name, sub[col].to_numpy(np.float64) * factor) for name, sub in groups if len(sub)]
    groups = [(name, v[np.isfinite(v)]) for name, v in groups]
    groups = [(name, v) for name, v in groups if v.size]
    if not groups:
        raise ValueError(f"no finite per-body {metric} values to plot")
    fig, ax = plt.subplots(figsize=(1.8 + 1.4 * len(groups), 4.2))
    pos = np.arange(1, len(groups) + 1)
    parts = ax.violinplot([v for _, v in groups], positions=pos, showextrema=False, widths=0.8)
    for body, (name, _) in zip(parts["bodies"], groups):
        body.set_facecolor("#8c8c8c" if name == "AFPO" else "#d62728")
        body.set_edgecolor("k")
        body.set_alpha(0.35)
    rng = np.random.default_rng(0)  # a fixed jitter: the figure's bytes do not change between runs
    for x, (_, v) in zip(pos, groups):
        ax.scatter(x + rng.uniform(-0.15, 0.15, size=v.size), v, s=10, color="k", alpha=0.7, zorder=3)
        ax.plot([x - 0.25, x + 0.25], [np.median(v)] * 2, color="k", lw=1.5, zorder=4)
    ax.set_xticks(pos, [f"{name}\n{v.size} runs" for name, v in groups], fontsize=8)
    ax.set_ylabel(f"{text}, per-body mean ({unit})")
    ax.set_title("Robustness of the methods: every run's best SAM\n"
                 "(dot: one body's mean under the same random controllers; bar: median)", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return fig, ax
