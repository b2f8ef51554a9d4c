"""One self-contained HTML replay of configuration-control runs (no network: inline JS, CSS and data).

    write_replay(path, robot, runs, title)

`runs`: a Run (runtime.avoidance) or a dict {variant: Run}. The page animates the arm's primitives and
the obstacles (with their SOI, translucent) over time from world placements precomputed here (at most
MAX_FRAMES frames per run, the instant of the minimum gap always among them), with a time slider,
play/pause, a variant selector and orbiting by mouse drag (wheel: zoom). It draws on a <canvas> by
orthographic projection in painter's order (far shapes first): a sphere is a disc, a capsule a
round-capped stroke, a cylinder its two end ellipses joined by their tangent band (exact silhouettes
under orthographic projection); a long one is sorted and drawn in pieces of about 12 cm, so that it
passes in front of and behind the links it crosses. The closest pair of each frame is joined by a red line. When it has
drawn a frame the page sets `document.body.dataset.drawn` to the number of arm primitives and
obstacles drawn (and `dataset.soi` to the number of SOIs), which tests/test_replay.py reads; the
address may name the first view, `replay.html#run=1&frame=40`.
"""
from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np

from rdm.build import write_atomic

from .views import ARM, BASE, CLOSE, OBSTACLE, ends, kind_of, shape_named

MAX_FRAMES = 400
KINDS = {"sphere": 0, "capsule": 1, "cylinder": 2}


def frame_indices(run, most: int = MAX_FRAMES) -> np.ndarray:
    """At most `most` evenly spread step indices, first, last and the minimum-gap step included."""
    nk = len(run.t)
    idx = np.unique(np.linspace(0, nk - 1, min(nk, most - 1)).round().astype(int))
    return np.unique(np.append(idx, int(np.argmin(run.log["gap_min"]))))


def _run_data(name, run, robot, place) -> dict:
    from .geometry import closest
    idx = frame_indices(run)
    shapes, frames, close, info = [], [], [], []
    for j, i in enumerate(idx):
        arm = place(robot, run.log["q"][i])
        obs = [(ob, ob.at(run.t[i])) for ob in run.obstacles]
        if j == 0:
            shapes = ([{"name": n, "kind": KINDS[kind_of(s)], "r": s.radius,
                        "group": "base" if n.startswith("base") else "arm"} for n, s in arm]
                      + [{"name": ob.name, "kind": KINDS[ob.kind], "r": ob.radius, "soi": ob.soi,
                          "group": "obstacle"} for ob, _ in obs])
        row = [x for _, s in arm for p in ends(s) for x in p]
        row += [x for _, (p0, p1, *_r) in obs for x in (*p0, *p1)]
        frames.append(np.round(row, 4).tolist())
        k = int(run.log["pair_min"][i])
        pair = run.pairs[k] if 0 <= k < len(run.pairs) else None
        sa, sb = (shape_named(n, arm, obs, run.t[i]) for n in pair) if pair else (None, None)
        close.append(np.round(np.concatenate(closest(sa, sb)[1:]), 4).tolist() if sa and sb else None)
        info.append(f"gap min {1000 * run.log['gap_min'][i]:.1f} mm"
                    + (f" ({pair[0]} - {pair[1]})" if pair else "")
                    + f", {int(run.log['n_active'][i])} active rows, {int(run.log['n_overlap'][i])} overlapping")
    path = np.round(run.log["Pd"][idx], 4).tolist()
    return {"name": name, "t": np.round(run.t[idx], 4).tolist(), "shapes": shapes, "frames": frames,
            "close": close, "info": info, "path": path}


def write_replay(path: Path, robot, runs, title: str, place=None) -> Path:
    """Write the replay page of `runs` (a Run or {variant: Run}) to `path`; `place(robot, q)` gives the
    world-placed arm primitives [(name, shape)] (default runtime.avoidance.place_primitives)."""
    if place is None:
        from .avoidance import place_primitives as place
    if not isinstance(runs, dict):
        runs = {"run": runs}
    data = {"title": title, "colours": {"arm": ARM, "base": BASE, "obstacle": OBSTACLE, "close": CLOSE},
            "runs": [_run_data(name, run, robot, place) for name, run in runs.items()]}
    blob = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    page = PAGE.replace("@TITLE@", html.escape(title)).replace("@DATA@", blob)
    return write_atomic(Path(path), lambda f: f.write(page.encode()))


PAGE = r"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>@TITLE@</title>
<style>
html,body{margin:0;height:100%;background:#fbfbf8;font:13px system-ui,sans-serif;color:#222;overflow:hidden}
#bar{position:absolute;left:0;right:0;top:0;padding:6px 10px;background:rgba(255,255,255,.9);
 border-bottom:1px solid #ddd;display:flex;gap:10px;align-items:center;flex-wrap:wrap}
#bar b{margin-right:8px}#slider{flex:1;min-width:160px}#info{position:absolute;left:10px;bottom:8px;color:#444}
canvas{display:block;cursor:grab}
</style></head><body>
<div id="bar"><b>@TITLE@</b><select id="variant"></select><button id="play">play</button>
<input id="slider" type="range" min="0" value="0"><span id="time"></span></div>
<canvas id="view"></canvas><div id="info"></div>
<script id="data" type="application/json">@DATA@</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const cv = document.getElementById("view"), cx = cv.getContext("2d");
const sel = document.getElementById("variant"), slider = document.getElementById("slider");
const btn = document.getElementById("play"), tlab = document.getElementById("time");
const infoEl = document.getElementById("info");
let run = 0, frame = 0, az = -1.0, el = 0.38, zoom = 1, playing = false, t0 = 0, f0 = 0;
D.runs.forEach((r, i) => { const o = document.createElement("option"); o.value = i; o.textContent = r.name; sel.appendChild(o); });
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const PIECE = 0.12, MAX_PIECES = 16;      // m: long primitives are sorted and drawn in pieces of about this
function bounds() {
  let lo = [1e9, 1e9, 1e9], hi = [-1e9, -1e9, -1e9];
  for (const r of D.runs) for (const f of r.frames) for (let k = 0; k < f.length; k += 3)
    for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], f[k + a]); hi[a] = Math.max(hi[a], f[k + a]); }
  lo[2] = Math.min(lo[2], 0);
  return {c: [0, 1, 2].map(a => (lo[a] + hi[a]) / 2), h: Math.max(...[0, 1, 2].map(a => hi[a] - lo[a])) / 2 + 0.2};
}
const B = bounds();
function camera() {
  const d = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
  const r = [-Math.sin(az), Math.cos(az), 0];
  const u = [d[1] * r[2] - d[2] * r[1], d[2] * r[0] - d[0] * r[2], d[0] * r[1] - d[1] * r[0]];
  const s = zoom * 0.45 * Math.min(cv.width, cv.height - 40) / B.h;
  return {d, r, u, s, ox: cv.width / 2, oy: cv.height / 2 + 20};
}
function proj(C, p) {
  const q = [p[0] - B.c[0], p[1] - B.c[1], p[2] - B.c[2]];
  return [C.ox + C.s * dot(q, C.r), C.oy - C.s * dot(q, C.u), dot(q, C.d)];
}
function shade(hex, f) {
  const n = parseInt(hex.slice(1), 16), c = [n >> 16, (n >> 8) & 255, n & 255];
  return "rgb(" + c.map(v => Math.round(f > 1 ? v + (255 - v) * (f - 1) : v * f)).join(",") + ")";
}
function drawShape(C, it) {
  // one piece of a primitive: a sphere; a capsule or cylinder between a and b (screen), with the real
  // ends' caps where capA / capB (long primitives are drawn in pieces so that painter's order holds)
  const {sh, R, col, ghost, capA, capB} = it;
  const w = R * C.s, edge = shade(col, 0.55);
  cx.globalAlpha = ghost ? 0.13 : 1;
  cx.lineWidth = 1.2;
  cx.fillStyle = col; cx.strokeStyle = ghost ? col : edge;
  const dx = it.b[0] - it.a[0], dy = it.b[1] - it.a[1], L = Math.hypot(dx, dy);
  // pieces overlap by a pixel at the joints they share, so that anti-aliasing leaves no seam
  const lap = (p, sgn) => L > 1e-9 ? [p[0] + sgn * dx / L, p[1] + sgn * dy / L, p[2]] : p;
  const a = capA ? it.a : lap(it.a, -1), b = capB ? it.b : lap(it.b, 1);
  const disc = (p, r) => { cx.beginPath(); cx.arc(p[0], p[1], r, 0, 2 * Math.PI); };
  if (sh.kind === 0 || (sh.kind === 1 && L < 1e-9)) {
    disc(a, w); cx.fill(); cx.stroke();
    if (!ghost) { cx.fillStyle = shade(col, 1.35); disc([a[0] - w / 3, a[1] - w / 3], w / 4); cx.fill(); }
  } else if (sh.kind === 1) {
    const band = (width, colour) => {
      cx.lineCap = "butt"; cx.strokeStyle = colour; cx.lineWidth = width;
      cx.beginPath(); cx.moveTo(a[0], a[1]); cx.lineTo(b[0], b[1]); cx.stroke();
    };
    const ends = [capA ? a : null, capB ? b : null].filter(p => p);
    if (!ghost) { cx.fillStyle = edge; ends.forEach(p => { disc(p, w + 1.2); cx.fill(); }); band(2 * w + 2.4, edge); }
    cx.fillStyle = col; ends.forEach(p => { disc(p, w); cx.fill(); }); band(2 * w, col);
  } else {
    const ux = L > 1e-9 ? dx / L : 1, uy = L > 1e-9 ? dy / L : 0, nx = -uy * w, ny = ux * w;
    const facing = dot(sh.axis, C.d), rot = Math.atan2(uy, ux);
    const ell = (p) => { cx.beginPath(); cx.ellipse(p[0], p[1], Math.max(w * Math.abs(facing), 0.01), w, rot, 0, 2 * Math.PI); };
    // the cap at a faces -axis, at b +axis: a cap facing away is part of the silhouette, drawn first
    const caps = [[capA, a, -facing], [capB, b, facing]].filter(c => c[0]);
    caps.filter(c => c[2] <= 0).forEach(c => { ell(c[1]); cx.fill(); if (!ghost) cx.stroke(); });
    cx.beginPath(); cx.moveTo(a[0] + nx, a[1] + ny); cx.lineTo(b[0] + nx, b[1] + ny);
    cx.lineTo(b[0] - nx, b[1] - ny); cx.lineTo(a[0] - nx, a[1] - ny); cx.closePath(); cx.fill();
    if (!ghost) {
      cx.beginPath(); cx.moveTo(a[0] + nx, a[1] + ny); cx.lineTo(b[0] + nx, b[1] + ny);
      cx.moveTo(a[0] - nx, a[1] - ny); cx.lineTo(b[0] - nx, b[1] - ny); cx.stroke();
    }
    cx.fillStyle = ghost ? col : shade(col, 1.25);
    caps.filter(c => c[2] > 0).forEach(c => { ell(c[1]); cx.fill(); if (!ghost) cx.stroke(); });
  }
  cx.globalAlpha = 1;
}
function grid(C) {
  cx.strokeStyle = "#e2e2dc"; cx.lineWidth = 1;
  const g = Math.ceil(B.h * 2) / 2, step = 0.25;
  for (let v = -g; v <= g + 1e-9; v += step) {
    for (const [p, q] of [[[B.c[0] + v, B.c[1] - g, 0], [B.c[0] + v, B.c[1] + g, 0]], [[B.c[0] - g, B.c[1] + v, 0], [B.c[0] + g, B.c[1] + v, 0]]]) {
      const a = proj(C, p), b = proj(C, q); cx.beginPath(); cx.moveTo(a[0], a[1]); cx.lineTo(b[0], b[1]); cx.stroke();
    }
  }
  const o = proj(C, [0, 0, 0]);
  ["#c33", "#3a3", "#33c"].forEach((c, k) => {
    const e = [0, 0, 0]; e[k] = 0.3; const p = proj(C, e);
    cx.strokeStyle = c; cx.lineWidth = 2; cx.beginPath(); cx.moveTo(o[0], o[1]); cx.lineTo(p[0], p[1]); cx.stroke();
  });
}
function draw() {
  const R = D.runs[run], f = R.frames[frame], C = camera();
  cx.clearRect(0, 0, cv.width, cv.height);
  grid(C);
  cx.setLineDash([4, 4]); cx.strokeStyle = "#999"; cx.lineWidth = 1; cx.beginPath();
  R.path.forEach((p, k) => { const s = proj(C, p); k ? cx.lineTo(s[0], s[1]) : cx.moveTo(s[0], s[1]); }); cx.stroke();
  cx.setLineDash([]);
  const items = [];
  R.shapes.forEach((sh, k) => {
    const p0 = f.slice(6 * k, 6 * k + 3), p1 = f.slice(6 * k + 3, 6 * k + 6);
    const e = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]], n = Math.hypot(...e);
    const s = Object.assign({}, sh, {axis: e.map(v => v / (n || 1))});
    const col = D.colours[sh.group];
    const pieces = sh.kind === 0 ? 1 : Math.min(MAX_PIECES, Math.max(1, Math.ceil(n / PIECE)));
    for (let j = 0; j < pieces; j++) {
      const at = (u) => proj(C, [0, 1, 2].map(i => p0[i] + u * e[i]));
      const a = at(j / pieces), b = at((j + 1) / pieces);
      items.push({sh: s, k, a, b, R: sh.r, col, ghost: false, capA: j === 0, capB: j === pieces - 1,
                  depth: (a[2] + b[2]) / 2});
    }
    if (sh.soi && sh.soi > sh.r) {           // the SOI in one piece (overlapping translucent pieces would band)
      const a = proj(C, p0), b = proj(C, p1);
      items.push({sh: s, k, a, b, R: sh.soi, col: D.colours.obstacle, ghost: true, capA: true, capB: true,
                  depth: (a[2] + b[2]) / 2 + 1e-6});
    }
  });
  items.sort((x, y) => x.depth - y.depth);
  const drawn = new Set(), soi = new Set();
  for (const it of items) { drawShape(C, it); (it.ghost ? soi : drawn).add(it.k); }
  const cl = R.close[frame];
  if (cl) {
    const a = proj(C, cl.slice(0, 3)), b = proj(C, cl.slice(3, 6));
    cx.strokeStyle = D.colours.close; cx.lineWidth = 2.5;
    cx.beginPath(); cx.moveTo(a[0], a[1]); cx.lineTo(b[0], b[1]); cx.stroke();
  }
  tlab.textContent = "t = " + R.t[frame].toFixed(2) + " s";
  infoEl.textContent = R.name + ": " + R.info[frame] + "   (drag: orbit, wheel: zoom)";
  document.body.dataset.drawn = drawn.size; document.body.dataset.soi = soi.size;
  document.body.dataset.frame = frame; document.body.dataset.variant = R.name;
}
function resize() { cv.width = window.innerWidth; cv.height = window.innerHeight; draw(); }
function setRun(i) {
  run = i; const R = D.runs[run];
  slider.max = R.frames.length - 1; frame = Math.min(frame, R.frames.length - 1); slider.value = frame; draw();
}
function tick(now) {
  if (!playing) return;
  const R = D.runs[run], t = R.t[f0] + (now - t0) / 1000;
  while (frame < R.t.length - 1 && R.t[frame + 1] <= t) frame++;
  slider.value = frame; draw();
  if (frame >= R.t.length - 1) { playing = false; btn.textContent = "play"; return; }
  requestAnimationFrame(tick);
}
btn.onclick = () => {
  playing = !playing; btn.textContent = playing ? "pause" : "play";
  if (playing) { if (frame >= D.runs[run].t.length - 1) frame = 0; t0 = performance.now(); f0 = frame; requestAnimationFrame(tick); }
};
slider.oninput = () => { frame = +slider.value; playing = false; btn.textContent = "play"; draw(); };
sel.onchange = () => setRun(+sel.value);
let drag = null;
cv.onmousedown = (e) => { drag = [e.clientX, e.clientY]; cv.style.cursor = "grabbing"; };
window.onmouseup = () => { drag = null; cv.style.cursor = "grab"; };
window.onmousemove = (e) => {
  if (!drag) return;
  az -= (e.clientX - drag[0]) * 0.01; el = Math.max(-1.5, Math.min(1.5, el + (e.clientY - drag[1]) * 0.01));
  drag = [e.clientX, e.clientY]; draw();
};
cv.onwheel = (e) => { e.preventDefault(); zoom *= Math.exp(-e.deltaY * 0.001); draw(); };
window.onresize = resize;
const H = new URLSearchParams(location.hash.slice(1));      // e.g. replay.html#run=1&frame=40
frame = Math.max(0, +H.get("frame") || 0);
sel.value = Math.min(Math.max(0, +H.get("run") || 0), D.runs.length - 1);
setRun(+sel.value); resize();
</script></body></html>
"""
