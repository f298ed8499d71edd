"""The single-section explorer page's JavaScript (:mod:`bendmap.export.explorer_page` puts it
in the page), over the shared evaluation core (:mod:`bendmap.export.explorer_core`).

``window.bendmap`` exposes the functions; a URL fragment ``#check=JSON`` drives the
controls with given positions and writes the results into ``<pre id="check-results">`` (the
browser tests use it).
"""

from __future__ import annotations

from bendmap.export.explorer_core import CORE

__all__ = ["SCRIPT"]

SCRIPT = CORE + r"""
(function () {
"use strict";
const D = JSON.parse(document.getElementById("bendmap-data").textContent);
const T = D.tables;
const {mapIndex, interval, lerp, feasibility, tsFromTheta, thetaFromTs, chainThetaFromTs} =
  bendmapTables(T);
const jointXy = (thetaDeg) => jointXyOf(thetaDeg, D.unit_height_mm);
// ----- the page ---------------------------------------------------------------------
const $ = (id) => document.getElementById(id);
const fmt = (v, d) => (fin(v) ? v.toFixed(d) : "n/a");
const state = {};

function fillSelect(sel, items) {
  sel.innerHTML = "";
  items.forEach(([value, text]) => {
    const o = document.createElement("option");
    o.value = String(value); o.textContent = text; sel.appendChild(o);
  });
}
function setRange(el, lo, hi) { el.min = String(lo); el.max = String(hi); }
function onSize() {
  const n = Number($("n").value), dirs = D.directions[n];
  const keep = $("dir").value;
  fillSelect($("dir"), dirs.map((d) => [d, d]));
  if (dirs.includes(keep)) $("dir").value = keep;
  const keepUnit = $("unit").value;
  fillSelect($("unit"), D.units[n].map((u, i) => [i, u]));
  $("unit").value = keepUnit !== "" && Number(keepUnit) < n ? keepUnit : "0";
  onRanges();
}
function onRanges() {
  const r = D.ranges[$("n").value][$("dir").value];
  setRange($("tl"), r.tl_lo_g, r.tl_hi_g);
  setRange($("ts"), 0, r.ts_hi_g);
  setRange($("theta"), r.theta_lo_deg, r.theta_hi_deg);
  update();
}
function readControls() {
  state.mode = $("mode-inverse").checked ? "inverse" : "forward";
  state.n = Number($("n").value);
  state.dir = $("dir").value;
  state.dirIndex = D.direction_names.indexOf(state.dir);
  state.unit = Number($("unit").value);
  state.tl_g = parseFloat($("tl").value);
  state.theta_target_deg = parseFloat($("theta").value);
  state.ts_g = parseFloat($("ts").value);
}
function update() {
  readControls();
  $("inverse-box").disabled = state.mode !== "inverse";
  $("ts").disabled = state.mode === "inverse";
  state.inverse = null;
  if (state.mode === "inverse") {
    const m = mapIndex(state.n, state.unit, state.dirIndex);
    state.inverse = tsFromTheta(m, state.theta_target_deg, state.tl_g);
    if (state.inverse.code === OK) { state.ts_g = state.inverse.ts_g; $("ts").value = String(state.ts_g); }
    showInverse(m);
  }
  state.chain = chainThetaFromTs(state.n, state.dirIndex, state.tl_g, state.ts_g);
  state.theta_deg = state.chain.units.map((u) => u.theta_deg);
  state.xy = state.theta_deg.every(fin) ? jointXy(state.theta_deg) : null;
  $("tl-out").textContent = fmt(state.tl_g, 1);
  $("ts-out").textContent = fmt(state.ts_g, 1);
  $("theta-out").textContent = fmt(state.theta_target_deg, 2);
  showTable();
  draw();
}
function showInverse(m) {
  const r = state.inverse, box = $("inverse-result");
  if (r.code === OK) {
    box.innerHTML = "T<sub>s</sub> = <b>" + fmt(r.ts_g, 2) + " g</b> <span class=ok>(feasible)</span>";
    return;
  }
  let why = REASONS[r.code];
  if (r.code === 1 || r.code === 2) {
    const [j, w] = interval(m, state.tl_g);
    why += ": feasible &theta; at this T<sub>l</sub>: [" + fmt(lerp(T.th_on, j, w), 2) + ", " +
      fmt(lerp(T.th_max, j, w), 2) + "] deg";
  }
  box.innerHTML = "<span class=bad>infeasible (" + why + ")</span>";
}
function showTable() {
  const rows = state.chain.units.map((u, k) => "<tr><td>" + D.units[state.n][k] + "</td><td>" +
    fmt(u.theta_deg, 3) + "</td><td>" + (u.code === OK ? u.regime : "<span class=bad>" +
    REASONS[u.code] + "</span>") + "</td><td>" + fmt(u.ts_onset_g, 1) + "</td><td>" +
    fmt(u.ts_stop_g, 1) + "</td></tr>");
  const total = state.theta_deg.reduce((a, b) => a + b, 0);
  $("units").innerHTML = rows.join("") + "<tr><td>tip heading</td><td>" + fmt(total, 3) +
    "</td><td></td><td></td><td></td></tr>";
}
function draw() {
  const svg = $("shape"), n = state.n, L = n * D.unit_height_mm;
  svg.setAttribute("viewBox", [-0.45 * L, -1.05 * L, 1.55 * L, 1.25 * L].join(" "));
  svg.innerHTML = shapeSvg(state.xy, L, (k) => D.unit_colours[n][k]);
}

// ----- #check=JSON: drive the controls with given positions (browser tests) -----------
function setControls(q) {
  $("mode-" + q.mode).checked = true;
  $("n").value = String(q.n); onSize();
  $("dir").value = q.dir; onRanges();
  if (q.unit !== undefined) $("unit").value = String(D.units[q.n].indexOf(q.unit));
  $("tl").value = String(q.tl_g);
  if (q.ts_g !== undefined) $("ts").value = String(q.ts_g);
  if (q.theta_deg !== undefined) $("theta").value = String(q.theta_deg);
  update();
  return {mode: state.mode, tl_g: state.tl_g, ts_g: state.ts_g, theta_deg: state.theta_deg,
          theta_target_deg: state.theta_target_deg,
          regime: state.chain.units.map((u) => u.regime), code: state.chain.code,
          inverse: state.inverse, xy: state.xy};
}
function runCheck() {
  const m = /^#check=(.*)$/.exec(location.hash);
  if (!m) return;
  const q = JSON.parse(decodeURIComponent(m[1]));
  const raw = (r) => {
    const dir = D.direction_names.indexOf(r.dir);
    if (r.kind !== "inverse") return chainThetaFromTs(r.n, dir, r.tl_g, r.ts_g);
    return tsFromTheta(mapIndex(r.n, D.units[r.n].indexOf(r.unit), dir), r.theta_deg, r.tl_g);
  };
  const out = {controls: (q.controls || []).map(setControls), raw: (q.raw || []).map(raw)};
  $("check-results").textContent = JSON.stringify(out);
  document.body.dataset.check = "done";
}

window.addEventListener("error", () => {
  document.body.dataset.errors = String(Number(document.body.dataset.errors || 0) + 1);
});
window.bendmap = {mapIndex, feasibility, tsFromTheta, thetaFromTs, chainThetaFromTs, jointXy,
                  state, REASONS};
fillSelect($("n"), D.sizes.map((n) => [n, n + (n === 1 ? " unit" : " units")]));
$("n").value = String(D.sizes[D.sizes.length - 1]);
$("n").addEventListener("change", onSize);
$("dir").addEventListener("change", onRanges);
["unit", "tl", "ts", "theta", "mode-forward", "mode-inverse"].forEach((id) => {
  $(id).addEventListener("input", update);
  $(id).addEventListener("change", update);
});
onSize();
(function start() {  // a bent robot to start with
  const r = D.ranges[$("n").value][$("dir").value];
  $("tl").value = String(Math.round(0.5 * (r.tl_lo_g + r.tl_hi_g)));
  $("ts").value = String(Math.round(0.4 * r.ts_hi_g));
  $("theta").value = String(Math.round(0.5 * (r.theta_lo_deg + r.theta_hi_deg)));
  update();
})();
runCheck();
document.body.dataset.ready = "1";
})();
"""
