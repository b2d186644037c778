// softcoevo viewer: fills the plotly figure that softcoevo.viewer.page wrote from the page's data block
// (schema softcoevo/viewer/v1, softcoevo.viewer.payload) and wires the controls above it. Plotly draws;
// this file only picks the voxels to show, places a cube at each voxel's recorded position and moves
// the time cursor. State can be preset in the address: #colour=phase&shell=hidden&empty=1&x=0:9&frame=5&play=1
"use strict";

function softcoevoView(plotId) {
  const gd = document.getElementById(plotId);
  const D = JSON.parse(document.getElementById("softcoevo-data").textContent);
  const [nx, ny, nz] = D.dims;
  const L = D.lattice_m;
  const HALF = 0.45 * L; // cubes a little smaller than the lattice, so that neighbours stay apart
  const sites = D.sites;
  const ijk = sites.map((f) => [f % nx, Math.floor(f / nx) % ny, Math.floor(f / (nx * ny))]);
  const mat = sites.map((f) => D.materials[f]);
  const phase = sites.map((f) => ((D.phase_offsets[f] % 1) + 1) % 1);
  const active = new Set(D.palette.filter((p) => p.active).map((p) => p.id));
  const empties = [];
  D.materials.forEach((m, f) => {
    if (m === 0) empties.push([f % nx, Math.floor(f / nx) % ny, Math.floor(f / (nx * ny))]);
  });

  function decode(b64) {
    const bin = atob(b64);
    const view = new DataView(new ArrayBuffer(bin.length));
    for (let i = 0; i < bin.length; i++) view.setUint8(i, bin.charCodeAt(i));
    const out = new Int16Array(bin.length / 2);
    for (let i = 0; i < out.length; i++) out[i] = view.getInt16(2 * i, true); // little-endian, as written
    return out;
  }
  const runs = D.runs.map((r) => Object.assign({}, r, { disp: decode(r.displacements) }));
  // the time slider walks the frames of the longest run (one that settles first runs longer); the others
  // show their frame nearest in time, and their last one after they end
  const end = (r) => r.times_s[r.times_s.length - 1];
  const clock = runs.reduce((best, r) => (end(r) > end(best) ? r : best), runs[0]);

  const state = {
    colour: "material", shell: "translucent", empty: false,
    lo: [0, 0, 0], hi: [nx - 1, ny - 1, nz - 1], frame: 0, factor: D.magnification, timer: null,
  };
  readHash();

  // the traces of the figure, found by their meta "run:role[:material id]"
  const traces = gd.data.map((t, index) => {
    const [run, role, id] = String(t.meta || "").split(":");
    return { index, run: Number(run), role, id: id === undefined ? null : Number(id) };
  }).filter((t) => t.role);

  function frameOf(run) { // the run's frame nearest to the time of the clock's current frame
    const t = clock.times_s[state.frame];
    const times = runs[run].times_s;
    let best = 0;
    for (let j = 0; j < times.length; j++) if (Math.abs(times[j] - t) < Math.abs(times[best] - t)) best = j;
    return best;
  }
  function position(run, frame, s) { // site s (index into sites) of run at frame, magnified about rest
    const r = runs[run];
    const base = (frame * sites.length + s) * 3;
    return [0, 1, 2].map((c) => (ijk[s][c] + 0.5) * L + state.factor * r.unit_m * r.disp[base + c]);
  }
  function inSlice(p) {
    return p[0] >= state.lo[0] && p[0] <= state.hi[0] && p[1] >= state.lo[1] && p[1] <= state.hi[1] &&
      p[2] >= state.lo[2] && p[2] <= state.hi[2];
  }
  function chosen(t) { // indices into sites drawn by trace t
    const out = [];
    for (let s = 0; s < sites.length; s++) {
      if (!inSlice(ijk[s])) continue;
      const isActive = active.has(mat[s]);
      if (t.role === "phase") {
        if (state.colour === "phase" && isActive) out.push(s);
      } else if (mat[s] === t.id) {
        if (isActive && state.colour === "phase") continue;
        if (!isActive && state.shell === "hidden") continue;
        out.push(s);
      }
    }
    return out;
  }

  const CORNERS = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]];
  const FACES = [[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6], [0, 5, 1], [0, 4, 5],
    [1, 6, 2], [1, 5, 6], [2, 7, 3], [2, 6, 7], [3, 4, 0], [3, 7, 4]];

  function cubes(t, list, frame) {
    const x = [], y = [], z = [], i = [], j = [], k = [], intensity = [];
    list.forEach((s, n) => {
      const c = position(t.run, frame, s);
      for (const d of CORNERS) {
        x.push(c[0] + d[0] * HALF); y.push(c[1] + d[1] * HALF); z.push(c[2] + d[2] * HALF);
        intensity.push(phase[s]);
      }
      for (const f of FACES) { i.push(8 * n + f[0]); j.push(8 * n + f[1]); k.push(8 * n + f[2]); }
    });
    return { x, y, z, i, j, k, intensity };
  }

  function draw() {
    const materials = { ids: [], x: [], y: [], z: [], i: [], j: [], k: [], opacity: [] };
    const phases = { ids: [], x: [], y: [], z: [], i: [], j: [], k: [], intensity: [], visible: [] };
    const points = { ids: [], x: [], y: [], z: [], visible: [] };
    let drawn = 0;
    for (const t of traces) {
      const frame = frameOf(t.run);
      if (t.role === "material" || t.role === "phase") {
        const list = chosen(t);
        drawn += list.length;
        const g = cubes(t, list, frame);
        const into = t.role === "phase" ? phases : materials;
        into.ids.push(t.index);
        for (const key of ["x", "y", "z", "i", "j", "k"]) into[key].push(g[key]);
        if (t.role === "phase") {
          phases.intensity.push(g.intensity);
          phases.visible.push(state.colour === "phase"); // its colour bar only where it is used
        } else {
          materials.opacity.push(!active.has(t.id) && state.shell === "translucent" ? 0.18 : 1.0);
        }
      } else {
        let pts = [];
        let visible = true;
        if (t.role === "empty") {
          pts = empties.filter(inSlice).map((p) => p.map((v) => (v + 0.5) * L));
          visible = state.empty;
        } else { // the free end now (marker) and its path so far (line)
          const fe = runs[t.run].free_end_ijk;
          const s = sites.indexOf(fe[0] + nx * (fe[1] + ny * fe[2]));
          for (let j = t.role === "path" ? 0 : frame; j <= frame; j++) pts.push(position(t.run, j, s));
        }
        points.ids.push(t.index);
        points.x.push(pts.map((p) => p[0])); points.y.push(pts.map((p) => p[1]));
        points.z.push(pts.map((p) => p[2])); points.visible.push(visible);
      }
    }
    const restyle = (u) => { const { ids, ...update } = u; return ids.length ? Plotly.restyle(gd, update, ids) : Promise.resolve(); };
    const t = clock.times_s[state.frame];
    return restyle(materials).then(() => restyle(phases)).then(() => restyle(points))
      .then(() => Plotly.relayout(gd, { "shapes[0].x0": t, "shapes[0].x1": t }))
      .then(() => { showStatus(); document.body.dataset.drawn = String(drawn); });
  }

  let busy = null, pending = false;
  function redraw() { // one draw at a time: a play tick or a slider move during a draw asks for one more
    if (busy) { pending = true; return busy; }
    busy = draw().then(() => {
      busy = null;
      if (pending) { pending = false; return redraw(); }
      return undefined;
    });
    return busy;
  }

  const R = D.reading || { name: "corner_rise", unit: "m", paper: true };
  function shown(value, unit) { // as the page's lines show a reading: metres in mm, radians in degrees
    if (value === null || value === undefined) return "n/a";
    return unit === "rad" ? `${(value * 180 / Math.PI).toFixed(3)}°` : `${(1000 * value).toFixed(3)} mm`;
  }
  function showStatus() {
    const parts = runs.map((r, n) => {
      const j = frameOf(n);
      const corner = `${r.label}: free-end rise ${(1000 * r.rise_m[j]).toFixed(3)} mm`;
      if (R.paper) {
        return corner + (r.displacement_z_m === null ? " (diverged)" : ` (fitness, at the last trace point: ${(1000 * r.displacement_z_m).toFixed(3)} mm)`);
      }
      const slab = r.slab_rise_m && r.slab_rise_m[j] !== null ? `, end slab's centroid ${(1000 * r.slab_rise_m[j]).toFixed(3)} mm` : "";
      const rest = r.at_rest === null ? "" : (r.at_rest ? ", at rest" : ", NOT at rest");
      return corner + slab + (r.diverged ? " (diverged)" :
        ` (fitness ${R.name} at the end: ${shown(r.readings[R.name], R.unit)}${rest})`);
    });
    document.getElementById("frame-out").textContent =
      `t = ${clock.times_s[state.frame].toFixed(4)} s (frame ${state.frame} of ${clock.frames - 1})`;
    document.getElementById("softcoevo-status").textContent = parts.join(" · ");
  }

  function fitAxes() { // fixed axes over the whole motion at this magnification, so the body moves in a still box
    const update = {};
    runs.forEach((r, n) => {
      const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
      for (let j = 0; j < r.frames; j++) {
        for (let s = 0; s < sites.length; s++) {
          const p = position(n, j, s);
          for (let c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], p[c]); hi[c] = Math.max(hi[c], p[c]); }
        }
      }
      const scene = n === 0 ? "scene" : `scene${n + 1}`;
      const size = [0, 1, 2].map((c) => hi[c] - lo[c] + 2 * L);
      const big = Math.max(...size);
      ["xaxis", "yaxis", "zaxis"].forEach((a, c) => { update[`${scene}.${a}.range`] = [lo[c] - L, hi[c] + L]; });
      update[`${scene}.aspectmode`] = "manual";
      update[`${scene}.aspectratio`] = { x: size[0] / big * 2, y: size[1] / big * 2, z: size[2] / big * 2 };
    });
    return Plotly.relayout(gd, update);
  }

  function readHash() {
    const h = new URLSearchParams(window.location.hash.replace(/^#/, ""));
    if (["material", "phase"].includes(h.get("colour"))) state.colour = h.get("colour");
    if (["opaque", "translucent", "hidden"].includes(h.get("shell"))) state.shell = h.get("shell");
    if (h.get("empty") === "1") state.empty = true;
    ["x", "y", "z"].forEach((a, c) => {
      const m = /^(\d+):(\d+)$/.exec(h.get(a) || "");
      if (m) { state.lo[c] = Math.min(+m[1], D.dims[c] - 1); state.hi[c] = Math.min(+m[2], D.dims[c] - 1); }
    });
    if (/^\d+$/.test(h.get("frame") || "")) state.frame = Math.min(+h.get("frame"), clock.frames - 1);
    if (/^\d+(\.\d+)?$/.test(h.get("factor") || "") && +h.get("factor") > 0) state.factor = +h.get("factor");
    state.autoplay = h.get("play") === "1";
  }

  function wire() {
    const el = (id) => document.getElementById(id);
    document.querySelectorAll("input[name=colour]").forEach((r) => {
      r.checked = r.value === state.colour;
      r.addEventListener("change", () => { state.colour = r.value; redraw(); });
    });
    el("shell").value = state.shell;
    el("shell").addEventListener("change", () => { state.shell = el("shell").value; redraw(); });
    el("empty").checked = state.empty;
    el("empty").addEventListener("change", () => { state.empty = el("empty").checked; redraw(); });
    ["x", "y", "z"].forEach((a, c) => {
      const lo = el(`${a}-lo`), hi = el(`${a}-hi`), out = el(`${a}-out`);
      const show = () => { out.textContent = `${state.lo[c]}–${state.hi[c]}`; };
      lo.value = state.lo[c]; hi.value = state.hi[c]; show();
      const change = () => {
        state.lo[c] = Math.min(+lo.value, +hi.value); state.hi[c] = Math.max(+lo.value, +hi.value);
        show(); redraw();
      };
      lo.addEventListener("input", change); hi.addEventListener("input", change);
    });
    const frame = el("frame");
    frame.max = clock.frames - 1; frame.value = state.frame;
    frame.addEventListener("input", () => { state.frame = +frame.value; redraw(); });
    const factor = el("factor");
    if (![...factor.options].some((o) => +o.value === state.factor)) factor.add(new Option(`×${state.factor}`, state.factor));
    factor.value = String(state.factor);
    factor.addEventListener("change", () => { state.factor = +factor.value; fitAxes().then(redraw); });
    el("play").addEventListener("click", () => {
      if (state.timer !== null) { clearInterval(state.timer); state.timer = null; el("play").textContent = "play"; return; }
      el("play").textContent = "pause";
      state.timer = setInterval(() => {
        state.frame = (state.frame + 1) % clock.frames; frame.value = state.frame; redraw();
      }, 150);
    });
    let syncing = false; // one camera for every scene, so that side-by-side runs are seen alike
    gd.on("plotly_relayout", (ev) => {
      if (syncing || runs.length < 2) return;
      const key = Object.keys(ev).find((k) => /^scene\d*\.camera$/.test(k));
      if (!key) return;
      const update = {};
      runs.forEach((r, n) => { const s = n === 0 ? "scene" : `scene${n + 1}`; if (`${s}.camera` !== key) update[`${s}.camera`] = ev[key]; });
      syncing = true;
      Plotly.relayout(gd, update).then(() => { syncing = false; });
    });
  }

  wire();
  return fitAxes().then(redraw).then(() => {
    document.body.dataset.viewer = "ready";
    if (state.autoplay) document.getElementById("play").click();
  });
}
