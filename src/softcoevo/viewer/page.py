"""The viewer page: a plotly figure (one 3-D scene per run, the free-end rise below) in one HTML file.

The figure's layout and traces are built here with plotly; the traces start empty and the page's script
(``viewer.js``) fills them from the embedded data block (:mod:`softcoevo.viewer.payload`), because what
is drawn depends on the controls (colouring, passive voxels, empty sites, slices, time, magnification).
plotly.js is embedded (``include_plotlyjs=True``): the file works offline and can be sent as it is.

The page's numbers give every reading at the end of each run (the corner's rise beside the end slab's rise
and tip angle, in mm and degrees) and whether the body was at rest; the rise plot draws the end slab's
centroid (dashed) beside the corner, so a bend shows as one and a swelling as a corner alone.
"""

from __future__ import annotations

import html
import time
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np

from softcoevo.canvas import ACTIVE_MINUS, ACTIVE_PLUS, PASSIVE_HARD, PASSIVE_SOFT
from softcoevo.figures.animation import auto_factor, rest_positions
from softcoevo.figures.common import ACTIVE_COLOUR, PASSIVE_COLOUR
from softcoevo.viewer.motion import Motion
from softcoevo.viewer.payload import DATA_ID, build_payload, to_script_json
from softcoevo.viewer.source import ViewSource

COLOURS: dict[int, str] = {
    PASSIVE_SOFT: PASSIVE_COLOUR,  # the figures' blue and red, a darker and a lighter shade for the second
    PASSIVE_HARD: "#0d2f66",
    ACTIVE_PLUS: ACTIVE_COLOUR,
    ACTIVE_MINUS: "#ff8c1a",
}
LIGHTING = {"ambient": 0.7, "diffuse": 0.45, "specular": 0.05, "roughness": 0.9, "fresnel": 0.1}
PLOT_ID = "softcoevo-plot"
RISE_COLOURS = ("#222222", "#888888", "#555555", "#aaaaaa")  # greys: the body's colours stay the body's


def _cyclic_scale() -> list[list]:
    from plotly.colors import cyclical

    colours = cyclical.Twilight
    return [[i / (len(colours) - 1), c] for i, c in enumerate(colours)]


def magnification(motions: Sequence[Motion], lattice_m: float) -> float:
    """The page's default magnification of displacements: the GIF's rule (largest about two voxel lengths)."""
    hist = np.concatenate([m.positions for m in motions])
    return auto_factor(hist, rest_positions(hist.shape[1:4], lattice_m), lattice_m=lattice_m)


def build_figure(payload: dict):
    """The plotly figure: per run a scene of empty mesh/marker traces (meta ``run:role[:id]``), then the rise plot."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    runs = payload["runs"]
    cols = len(runs)
    fig = make_subplots(
        rows=2, cols=cols, row_heights=[0.76, 0.24], vertical_spacing=0.07, horizontal_spacing=0.02,
        specs=[[{"type": "scene"}] * cols, [{"type": "xy", "colspan": cols}] + [None] * (cols - 1)],
        subplot_titles=[r["label"] for r in runs] + ["free-end rise (mm) over time (s); dots: the trace; dashed: the end slab's centroid"],
    )
    scale = _cyclic_scale()
    for r in range(cols):
        first = r == 0
        for p in payload["palette"]:
            fig.add_trace(go.Mesh3d(
                x=[], y=[], z=[], i=[], j=[], k=[], color=p["colour"], flatshading=True, lighting=LIGHTING,
                name=p["name"], legendgroup=p["name"], showlegend=first, meta=f"{r}:material:{p['id']}",
                hoverinfo="skip"), row=1, col=r + 1)
        fig.add_trace(go.Mesh3d(
            x=[], y=[], z=[], i=[], j=[], k=[], intensity=[], intensitymode="vertex", colorscale=scale, cmin=0, cmax=1,
            flatshading=True, lighting=LIGHTING, name="phase offset (cycles)", showscale=first, showlegend=False,
            colorbar={"title": {"text": "phase (cycles)", "side": "right"}, "len": 0.6, "y": 0.68},
            meta=f"{r}:phase", visible=False, hoverinfo="skip"), row=1, col=r + 1)
        fig.add_trace(go.Scatter3d(
            x=[], y=[], z=[], mode="markers", marker={"size": 2, "color": "#7f7f7f"}, name="empty sites",
            legendgroup="empty", showlegend=first, meta=f"{r}:empty", visible=False), row=1, col=r + 1)
        fig.add_trace(go.Scatter3d(
            x=[], y=[], z=[], mode="lines", line={"color": "#111111", "width": 4}, name="free-end path",
            legendgroup="path", showlegend=first, meta=f"{r}:path"), row=1, col=r + 1)
        fig.add_trace(go.Scatter3d(
            x=[], y=[], z=[], mode="markers", marker={"size": 6, "color": "#111111", "symbol": "diamond"},
            name="free end", legendgroup="free end", showlegend=first, meta=f"{r}:free_end"), row=1, col=r + 1)
    for r, run in enumerate(runs):
        colour = RISE_COLOURS[r % len(RISE_COLOURS)]
        fig.add_trace(go.Scatter(
            x=run["times_s"], y=[1000 * v for v in run["rise_m"]], mode="lines", line={"color": colour},
            name=f"{run['label']}: free-end rise"), row=2, col=1)
        fig.add_trace(go.Scatter(
            x=run["trace_times_s"], y=[1000 * v for v in run["trace_rise_m"]], mode="markers",
            marker={"color": colour, "size": 6}, showlegend=False, name=f"{run['label']}: trace"), row=2, col=1)
        fig.add_trace(go.Scatter(
            x=run["times_s"], y=[None if v is None else 1000 * v for v in run["slab_rise_m"]], mode="lines",
            line={"color": colour, "dash": "dash"}, name=f"{run['label']}: end slab's centroid rise"), row=2, col=1)
    axis = {"showbackground": True, "backgroundcolor": "#f4f4f4", "gridcolor": "#dddddd"}
    scenes = {("scene" if r == 0 else f"scene{r + 1}"): {
        "xaxis": {**axis, "title": {"text": "x (m)"}}, "yaxis": {**axis, "title": {"text": "y (m)"}},
        "zaxis": {**axis, "title": {"text": "z (m)"}},
        "camera": {"eye": {"x": 0.9, "y": -1.9, "z": 0.9}}, "aspectmode": "data"} for r in range(cols)}
    fig.update_layout(
        **scenes, height=760, margin={"l": 10, "r": 10, "t": 40, "b": 40}, paper_bgcolor="white",
        legend={"orientation": "h", "y": 1.06, "x": 0.0}, uirevision="softcoevo",
        shapes=[{"type": "line", "xref": "x", "yref": "y domain", "x0": 0, "x1": 0, "y0": 0, "y1": 1,
                 "line": {"color": "#d62728", "width": 1, "dash": "dot"}}],
    )
    fig.update_xaxes(title_text="t (s)", row=2, col=1)
    fig.update_yaxes(title_text="rise (mm)", row=2, col=1)
    return fig


ERROR_COLLECTOR = """window.softcoevoErrors = [];
function softcoevoReport(msg) {
  window.softcoevoErrors.push(String(msg));
  document.documentElement.setAttribute("data-errors", String(window.softcoevoErrors.length));
  var el = document.getElementById("softcoevo-errors");
  if (el) { el.textContent = window.softcoevoErrors.join("\\n"); el.hidden = false; }
}
window.addEventListener("error", function (e) { softcoevoReport(e.message + " (" + e.filename + ":" + e.lineno + ")"); });
window.addEventListener("unhandledrejection", function (e) {
  softcoevoReport("unhandled rejection: " + (e.reason && e.reason.message ? e.reason.message : e.reason));
});
(function () { var orig = console.error; console.error = function () {
  softcoevoReport("console.error: " + Array.prototype.join.call(arguments, " ")); return orig.apply(console, arguments); }; })();"""

CSS = """body { font-family: system-ui, sans-serif; margin: 0.8em 1.2em; color: #222; }
h1 { font-size: 1.25em; margin: 0 0 0.2em; } p.meta { margin: 0.1em 0; font-size: 0.85em; color: #555; }
#controls { display: flex; flex-wrap: wrap; gap: 0.4em 1.2em; margin: 0.5em 0; font-size: 0.9em; }
#controls fieldset { border: 1px solid #ccc; border-radius: 4px; padding: 0.2em 0.6em; }
#controls input[type=range] { width: 7em; vertical-align: middle; } #frame { width: 16em !important; }
#softcoevo-status { font-size: 0.9em; margin: 0.2em 0; min-height: 1.2em; }
#softcoevo-errors { color: #b00; white-space: pre-wrap; }"""


def _controls(payload: dict) -> str:
    factor = payload["magnification"]
    options = sorted({1.0, 10.0, 100.0, float(factor)})
    opts = "".join(f'<option value="{v:g}"{" selected" if v == factor else ""}>×{v:g}'
                   f'{" (true scale)" if v == 1 else " (default)" if v == factor else ""}</option>' for v in options)
    slices = "".join(
        f'{a} <input type="range" id="{a}-lo" min="0" max="{n - 1}" value="0">'
        f'<input type="range" id="{a}-hi" min="0" max="{n - 1}" value="{n - 1}"> <output id="{a}-out"></output> '
        for a, n in zip("xyz", payload["dims"]))
    return (
        '<form id="controls" onsubmit="return false">'
        '<fieldset><legend>colour</legend>'
        '<label><input type="radio" name="colour" value="material" checked> material</label> '
        '<label><input type="radio" name="colour" value="phase"> phase offset of the active voxels</label></fieldset>'
        '<fieldset><legend>passive voxels</legend><select id="shell"><option value="opaque">opaque</option>'
        '<option value="translucent" selected>translucent</option><option value="hidden">hidden</option></select> '
        '<label><input type="checkbox" id="empty"> empty sites</label></fieldset>'
        f'<fieldset><legend>slices (lattice indices, from–to)</legend>{slices}</fieldset>'
        '<fieldset><legend>motion</legend><button type="button" id="play">play</button> '
        '<input type="range" id="frame" min="0" max="0" value="0"> <output id="frame-out"></output> '
        f'displacements <select id="factor">{opts}</select></fieldset>'
        '</form>'
    )


def shown(value: float | None, unit: str) -> str:
    """A reading as the page shows it: metres in mm, radians in degrees (softcoevo.stats.measure.DISPLAY)."""
    from softcoevo.stats.measure import DISPLAY

    if value is None:
        return "n/a"
    name, factor = DISPLAY[unit]
    return f"{factor * value:.4f} {name}" if name == "mm" else f"{factor * value:.3f}{name}"


def readings_line(run: dict, reading: dict) -> str:
    """One run's readings at the end of the run, the study's first, the corner beside (and rest, under a rest rule)."""
    from softcoevo.physics.readings import READINGS, UNITS

    if run["diverged"]:
        return f"[{run['label']}] diverged: no reading"
    order = [reading["name"], *(r for r in READINGS if r != reading["name"])]
    words = {"corner_rise": "free-end corner rise", "end_rise": "end slab's centroid rise (end_rise)",
             "tip_angle": "end slab's tip angle (tip_angle)"}
    parts = [f"{words[r]} {shown(run['readings'][r], UNITS[r])}" + (" (the study's reading)" if r == reading["name"] else "")
             for r in order]
    rest = {None: "", True: "; at rest when read", False: "; NOT at rest when read (a failed evaluation in the study)"}[run["at_rest"]]
    return f"[{run['label']}] at the end of the run: " + ", ".join(parts) + rest


def render_html(payload: dict) -> str:
    """The whole page: header, controls, the data block, the viewer script and the plotly figure."""
    import plotly.io as pio

    fig = build_figure(payload)
    plot = pio.to_html(fig, include_plotlyjs=True, full_html=False, div_id=PLOT_ID, default_height="760px",
                       config={"displaylogo": False, "responsive": True},
                       post_script="softcoevoView('{plot_id}');")
    script = resources.files("softcoevo.viewer").joinpath("viewer.js").read_text(encoding="utf-8")
    fitness = payload["fitness_m"]
    reading = payload["reading"]
    meta = [f"source: {payload['source']}"]
    if fitness is not None:
        meta.append(f"stored fitness {1000 * fitness:.4f} mm" if reading["paper"] else
                    f"stored fitness ({reading['name']}) {shown(fitness, reading['unit'])}")
    meta.append(f"{payload['dims'][0]}×{payload['dims'][1]}×{payload['dims'][2]} lattice of {payload['lattice_m']:g} m, "
                f"{len(payload['sites'])} voxels; displacements magnified ×{payload['magnification']:g} by default")
    numbers = [readings_line(run, reading) for run in payload["runs"]]
    notes = "".join(f'<p class="meta">{html.escape(n)}</p>' for n in [" · ".join(meta), *payload["notes"], *numbers])
    title = html.escape(f"softcoevo view: {payload['label']}")
    return (
        f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>{title}</title>\n'
        f"<script>\n{ERROR_COLLECTOR}\n</script>\n<style>\n{CSS}\n</style>\n</head>\n<body>\n"
        f"<h1>{html.escape(payload['label'])}</h1>\n{notes}\n{_controls(payload)}\n"
        '<div id="softcoevo-status"></div>\n<pre id="softcoevo-errors" hidden></pre>\n'
        f'<script type="application/json" id="{DATA_ID}">{to_script_json(payload)}</script>\n'
        f"<script>\n{script}\n</script>\n{plot}\n</body>\n</html>\n"
    )


def write_viewer(path: str | Path, view: ViewSource, motions: Sequence[Motion]) -> dict:
    """Write the page to ``path`` (atomically); return facts for the log: bytes, frames, seconds."""
    from softcoevo.runio import atomic_write_text, output_dir

    t0 = time.perf_counter()
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"--out: {str(path)!r} is a directory; name the HTML file to write")
    output_dir(path.parent if str(path.parent) else ".", option="--out's directory")
    payload = build_payload(view, motions, colours=COLOURS, magnification=magnification(motions, view.params.lattice_dim))
    text = render_html(payload)
    atomic_write_text(path, text)
    return {"bytes": len(text.encode("utf-8")), "frames": [r["frames"] for r in payload["runs"]],
            "magnification": payload["magnification"], "seconds": time.perf_counter() - t0}
