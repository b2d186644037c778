"""Shared plumbing of the figures: the non-interactive backend, saving as PNG (300 dpi) and PDF, colours."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; never open a window (also on machines without a display)

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

DPI = 300
ACTIVE_COLOUR = "#d62728"  # red: active tissue, as in the paper's Fig. 3
PASSIVE_COLOUR = "#1f5fbf"  # blue: passive tissue


def save_figure(fig: Figure, out_dir: str | Path, stem: str, *, dpi: int = DPI) -> list[Path]:
    """Write ``stem.png`` (at ``dpi``) and ``stem.pdf`` into ``out_dir``; close the figure; return the paths."""
    import io

    from softcoevo.runio import atomic_write_bytes, output_dir

    out_dir = output_dir(out_dir)
    paths = [out_dir / f"{stem}.png", out_dir / f"{stem}.pdf"]
    png, pdf = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png", dpi=dpi, bbox_inches="tight")
    # No creation date in the PDF, so that the same results give byte-identical figure files.
    fig.savefig(pdf, format="pdf", bbox_inches="tight", metadata={"CreationDate": None})
    plt.close(fig)
    atomic_write_bytes(paths[0], png.getvalue())
    atomic_write_bytes(paths[1], pdf.getvalue())
    return paths
