"""Animation (GIF) of a SAM over one actuation period, from the engine's recorded voxel positions.

The motion of a 1 m actuator is a few millimetres, invisible at true scale, so displacements from the
lattice rest positions are magnified by a stated factor; the side view also draws the free-end path.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from PIL import Image

from softcoevo.canvas import EMPTY, is_active
from softcoevo.figures.common import ACTIVE_COLOUR, PASSIVE_COLOUR, plt


def rest_positions(shape: tuple[int, int, int], lattice_m: float) -> np.ndarray:
    """Lattice centres ``(i + 0.5) * lattice`` of every site, shape ``(nx, ny, nz, 3)``."""
    idx = np.stack(np.meshgrid(*[np.arange(s) for s in shape], indexing="ij"), axis=-1)
    return (idx + 0.5) * lattice_m


def magnified(history: np.ndarray, rest: np.ndarray, *, factor: float) -> np.ndarray:
    """Positions with their displacement from rest multiplied by ``factor`` (NaN stays NaN)."""
    return rest[None] + factor * (history - rest[None])


def auto_factor(history: np.ndarray, rest: np.ndarray, *, lattice_m: float, target_voxels: float = 2.0) -> float:
    """Magnification that makes the largest displacement about ``target_voxels`` voxel lengths (>= 1)."""
    d = np.linalg.norm(history - rest[None], axis=-1)
    peak = float(np.nanmax(d)) if np.isfinite(d).any() else 0.0
    if peak <= 0:
        return 1.0
    return float(max(1.0, np.round(target_voxels * lattice_m / peak)))


def render_frames(
    materials: np.ndarray,
    history: np.ndarray,
    *,
    times: np.ndarray,
    lattice_m: float,
    factor: float,
    free_end: tuple[int, int, int],
    title: str = "",
    dpi: int = 90,
) -> list[Image.Image]:
    """One image per recorded frame: a 3-D view and a side (x-z) view with the free-end path."""
    m = np.asarray(materials)
    rest = rest_positions(m.shape, lattice_m)
    pos = magnified(history, rest, factor=factor)
    present = m != EMPTY
    active = is_active(m) & present
    colours = np.where(active[present], ACTIVE_COLOUR, PASSIVE_COLOUR)
    all_pts = pos[:, present].reshape(-1, 3)
    lo, hi = np.nanmin(all_pts, axis=0), np.nanmax(all_pts, axis=0)
    pad = lattice_m
    fe_path = pos[:, free_end[0], free_end[1], free_end[2], :]
    frames: list[Image.Image] = []
    for j in range(pos.shape[0]):
        fig = plt.figure(figsize=(10, 3.4), dpi=dpi)
        gs = fig.add_gridspec(1, 2, width_ratios=(1.25, 1), left=0.0, right=0.97, bottom=0.14, top=0.86, wspace=0.08)
        ax3 = fig.add_subplot(gs[0], projection="3d")
        p = pos[j][present]
        ax3.scatter(p[:, 0], p[:, 1], p[:, 2], c=colours, s=4, depthshade=False, alpha=0.8)
        ax3.set_xlim(lo[0] - pad, hi[0] + pad)
        ax3.set_ylim(lo[1] - pad, hi[1] + pad)
        ax3.set_zlim(lo[2] - pad, hi[2] + pad)
        ax3.set_box_aspect((hi[0] - lo[0] + 2 * pad, hi[1] - lo[1] + 2 * pad, hi[2] - lo[2] + 2 * pad), zoom=1.5)
        ax3.view_init(elev=18, azim=-65)
        ax3.set_proj_type("ortho")
        ax3.tick_params(labelsize=5)
        ax2 = fig.add_subplot(gs[1])
        ax2.scatter(p[:, 0], p[:, 2], c=colours, s=3, alpha=0.5)
        ax2.plot(fe_path[: j + 1, 0], fe_path[: j + 1, 2], "k-", lw=1)
        ax2.plot([fe_path[j, 0]], [fe_path[j, 2]], "ko", ms=4)
        ax2.set_xlim(lo[0] - pad, hi[0] + pad)
        ax2.set_ylim(lo[2] - pad, hi[2] + pad)
        ax2.set_aspect("equal")
        ax2.set_xlabel("x (m)", fontsize=7)
        ax2.set_ylabel("z (m)", fontsize=7)
        ax2.tick_params(labelsize=6)
        ax2.set_title("side view, free-end path", fontsize=8)
        fig.suptitle(f"{title}  t = {times[j]:.3f} s  (displacements x{factor:g})", fontsize=9)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        plt.close(fig)
        buf.seek(0)
        frames.append(Image.open(buf).convert("RGB"))
    return frames


def write_gif(frames: list[Image.Image], path: str | Path, *, frame_ms: int = 80) -> Path:
    """Save frames as a looping GIF."""
    if not frames:
        raise ValueError(f"{path}: no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    gif = io.BytesIO()
    frames[0].save(gif, format="GIF", save_all=True, append_images=frames[1:], duration=frame_ms, loop=0, optimize=False)
    from softcoevo.runio import atomic_write_bytes

    atomic_write_bytes(path, gif.getvalue())
    return path


HELD_RECORD_EVERY = 60
"""Steps per frame of a held-actuation animation: the bending task's 12 s run (3,747 steps) in 63 frames
(about 3 MB of GIF; one frame per 0.19 s shows the bend and its settling)."""


def animate_sam(
    materials: np.ndarray,
    offsets: np.ndarray,
    path: str | Path,
    *,
    params=None,
    period_s: float | None = None,
    record_every: int = 2,
    title: str = "",
    factor: float | None = None,
) -> dict:
    """Simulate one SAM for one actuation period, recording positions, and write the GIF. With held actuation
    (``physics.presets.HELD_PERIOD_S``, docs/bend.md) there is no period to show: the animation covers the run, the
    bend to its rest, recording every ``HELD_RECORD_EVERY`` steps at least.

    Returns facts about the animation (frames, factor, times) for logs and tests.
    """
    from softcoevo.physics import PhysicsParams, simulate
    from softcoevo.physics.presets import HELD_PERIOD_S

    base = params if params is not None else PhysicsParams.paper()
    period = float(period_s if period_s is not None else base.temp_period)
    if period_s is None and period >= HELD_PERIOD_S:  # held actuation (physics.actuation: held): the run itself
        period, record_every = float(base.stop_time), max(record_every, HELD_RECORD_EVERY)
    run_params = base.replace(stop_time=period)
    res = simulate(np.asarray(materials, dtype=np.uint8), np.asarray(offsets, dtype=np.float64), run_params, record_every=record_every)
    if res.diverged:
        raise ValueError(f"{title or 'SAM'}: the one-period simulation diverged after {res.num_steps} steps; no animation")
    hist = res.positions_history
    times = np.arange(hist.shape[0]) * record_every * res.dt
    rest = rest_positions(np.asarray(materials).shape, base.lattice_dim)
    f = factor if factor is not None else auto_factor(hist, rest, lattice_m=base.lattice_dim)
    frames = render_frames(materials, hist, times=times, lattice_m=base.lattice_dim, factor=f, free_end=res.free_end_ijk, title=title)
    write_gif(frames, path)
    return {"frames": len(frames), "factor": f, "t_end": float(times[-1]), "dt": res.dt, "num_steps": res.num_steps}
