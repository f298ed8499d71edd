"""The multi-section explorer page's JavaScript (:mod:`bendmap.export.explorer_sections`).

``sectionsForward(tl, ts)`` is :func:`bendmap.statics.section_chain.theta_from_chain` for one
query, operation for operation: joints distal first, passes from the base outward; a joint of
section ``j`` takes the tensions of the pairs ``i <= j`` through the capstan factor
``exp(-mu h_i W)`` (``W`` the wrap [rad] proximal of the section's entry: the losses inside
the section are in its map, for the pattern it was calibrated with) times, inside the
section, ``exp(-mu (h_i - c) w)`` (``c`` the side of the section's pair, ``w`` the wrap inside
the section proximal of the joint), their moment and normal force give the equivalent pair
``((N + M / a_j) / 2, (N - M / a_j) / 2)``, and the section's unit map (the shared core,
:mod:`bendmap.export.explorer_core`) gives the angle at ``(min, max)`` of the pair, signed by
their difference. One pass, at the tendons' directions on the ramp from ``T_s = T_l``
(:func:`~bendmap.statics.section_chain.ramp_directions`).
``window.bendmap`` exposes it; ``#check=JSON`` drives the sliders (the browser tests).
"""

from __future__ import annotations

from bendmap.export.explorer_core import CORE
from bendmap.export.explorer_sections_inverse import SECTIONS_INVERSE

__all__ = ["SECTIONS_SCRIPT", "SECTIONS_MODEL"]

_FORWARD = r"""
(function () {
"use strict";
const D = JSON.parse(document.getElementById("bendmap-data").textContent);
const SEC = D.sections, S = SEC.length, ARM = D.arm_mm, MU = D.mu;
const E = SEC.map((s) => bendmapTables(s.tables)), BEND = D.direction_names.indexOf("bend");
const JOINTS = [];  // distal first: the section of every joint and its unit map in its tables
SEC.forEach((s, j) => {
  for (let u = 0; u < s.n_units; ++u) JOINTS.push({sec: j, m: E[j].mapIndex(s.n_units, u, BEND)});
});
const NJ = JOINTS.length;

function sectionBends(theta) {
  const b = new Array(S).fill(0.0);
  JOINTS.forEach((q, m) => { b[q.sec] += theta[m]; });
  return b;
}
// the onset rule (section_pass.first_stair): past the observed onset T_s but below the
// curve's start, the curve continued below its start: [theta, dtheta/dlo, dtheta/dhi] or null
function firstStair(q, lo, hi) {
  const e = E[q.sec], T = e.T, [j, w] = e.interval(q.m, lo), inv = 1.0 / (T.tl[j + 1] - T.tl[j]);
  const thOn = e.lerp(T.th_on, j, w), dOn = (T.th_on[j + 1] - T.th_on[j]) * inv;
  const [a, da] = e.levelTsDts(j, thOn), [b, db] = e.levelTsDts(j + 1, thOn);
  const start = a + w * (b - a), slope = da + w * (db - da);
  if (!(hi >= e.lerp(T.ts_on, j, w) && hi < start && slope > 0)) return null;
  const theta = thOn + (hi - start) / slope;
  if (!(theta > 0)) return null;
  return [theta, dOn - (slope * dOn + (b - a) * inv) / slope
          - (hi - start) * (db - da) * inv / (slope * slope), 1.0 / slope];
}
// the side of section j's pair with every pair at its entry (section_pass.section_side)
function sectionSide(tl, ts, h, j, entry) {
  let mom = 0.0;
  for (let i = 0; i <= j; ++i) {
    const f = Math.exp(-MU * h[i] * entry);
    mom += ARM[i] * (ts[i] * f - tl[i] / f);
  }
  return Math.sign(mom);
}
// one base-outward pass at fixed tendon directions h (S,); inside section j every pair is
// scaled from the calibration's pattern (side c) to its direction: exp(-mu (h_i - c) w)
function chainPass(tl, ts, h) {
  const theta = new Array(NJ).fill(0.0), units = new Array(NJ);
  let wrap = 0.0, entry = 0.0, side = 0.0;
  for (let m = NJ - 1; m >= 0; --m) {
    const j = JOINTS[m].sec;
    if (m === NJ - 1 || JOINTS[m + 1].sec !== j) { entry = wrap; side = sectionSide(tl, ts, h, j, entry); }
    const w = wrap - entry;
    let mom = 0.0, nor = 0.0;
    for (let i = 0; i <= j; ++i) {
      const f = Math.exp(-MU * h[i] * entry - MU * (h[i] - side) * w);
      const s = ts[i] * f, l = tl[i] / f;
      mom += ARM[i] * (s - l);
      nor += s + l;
    }
    const tsEq = (nor + mom / ARM[j]) / 2, tlEq = (nor - mom / ARM[j]) / 2;
    const lo = Math.min(tsEq, tlEq), hi = Math.max(tsEq, tlEq);
    const r = E[j].thetaFromTs(JOINTS[m].m, lo, hi);
    const st = r.regime === "rest" ? firstStair(JOINTS[m], lo, hi) : null;
    if (st) { r.theta_deg = st[0]; r.regime = "bending"; }
    theta[m] = Math.sign(tsEq - tlEq) * r.theta_deg;
    units[m] = {code: r.code, regime: r.regime, tl_eq_g: tlEq, ts_eq_g: tsEq};
    wrap = wrap + Math.abs(fin(theta[m]) ? theta[m] : 0.0) * DEG;
  }
  return {theta_deg: theta, units: units};
}
// every pair's direction on the ramp from T_s = T_l (ramp_directions): the sign of
// sum_{k >= i} n_k D_k, D_k the moment sum_{i' <= k} a_i' (T_s,i' - T_l,i')
function rampDirections(tl, ts) {
  const h = new Array(S), per = new Array(S);
  let d = 0.0, acc = 0.0;
  for (let j = 0; j < S; ++j) { d += ARM[j] * (ts[j] - tl[j]); per[j] = SEC[j].n_units * d; }
  for (let i = S - 1; i >= 0; --i) { acc += per[i]; h[i] = Math.sign(acc); }
  return h;
}
// every unit's angle (distal first), its regime and equivalent pair, and every section's bend
function sectionsForward(tl, ts) {
  const res = chainPass(tl, ts, rampDirections(tl, ts));
  res.section_bend_deg = sectionBends(res.theta_deg);
  res.code = res.units.reduce((c, u) => (c === OK ? u.code : c), OK);
  return res;
}
"""

_PAGE = r"""
// ----- the page ---------------------------------------------------------------------
const $ = (id) => document.getElementById(id);
const fmt = (v, d) => (fin(v) ? v.toFixed(d) : "n/a");
const state = {};
const inverseMode = () => $("mode-inverse").checked;

function slider(id, label, min, max) {
  return "<label for='" + id + "'>" + label + " = <output id='" + id + "-out'></output></label>" +
    "<input type='range' id='" + id + "' step='any' min='" + min + "' max='" + max + "'>";
}
function buildControls() {
  $("sections").innerHTML = SEC.map((s, j) => {
    const b = s.n_units * s.ranges.theta_hi_deg;
    return "<fieldset style='border-color:" + s.colour + "'><legend style='color:" + s.colour +
      "'>section " + s.name + " (" + s.n_units + " units)</legend>" +
      slider("tl-" + j, "T<sub>l</sub> [g]", s.ranges.tl_lo_g, s.ranges.tl_hi_g) +
      slider("ts-" + j, "T<sub>s</sub> [g]", 0, s.ranges.ts_hi_g) +
      slider("bend-" + j, "target bend [deg]", -b, b) + "</fieldset>";
  }).join("");
  SEC.forEach((s, j) => ["tl-" + j, "ts-" + j, "bend-" + j].forEach((id) => {
    $(id).addEventListener("input", update);
    $(id).addEventListener("change", update);
  }));
  ["mode-forward", "mode-inverse"].forEach((id) => $(id).addEventListener("change", update));
}
function update() {
  const inv = inverseMode();
  SEC.forEach((s, j) => { $("ts-" + j).disabled = inv; $("bend-" + j).disabled = !inv; });
  state.mode = inv ? "inverse" : "forward";
  state.tl_g = SEC.map((s, j) => parseFloat($("tl-" + j).value));
  state.target_deg = SEC.map((s, j) => parseFloat($("bend-" + j).value));
  state.inverse = null;
  if (inv) {
    state.inverse = sectionsInverse(state.target_deg, state.tl_g);
    state.ts_g = state.inverse.ts_g || state.inverse.closest_ts_g || state.tl_g.slice();
  } else {
    state.ts_g = SEC.map((s, j) => parseFloat($("ts-" + j).value));
  }
  state.fwd = sectionsForward(state.tl_g, state.ts_g);
  state.theta_deg = state.fwd.theta_deg;
  state.xy = state.theta_deg.every(fin) ? jointXyOf(state.theta_deg, D.unit_height_mm) : null;
  SEC.forEach((s, j) => {
    $("tl-" + j + "-out").textContent = fmt(state.tl_g[j], 1);
    $("ts-" + j + "-out").textContent = fmt(state.ts_g[j], 1);
    $("bend-" + j + "-out").textContent = fmt(state.target_deg[j], 2);
  });
  showInverse();
  showTables();
  draw();
}
function showInverse() {
  const r = state.inverse, box = $("inverse-result");
  if (!r) { box.textContent = "forward mode: the T_s sliders set the tensions"; return; }
  const list = (v) => v.map((x, j) => SEC[j].name + " " + fmt(x, 2)).join(", ");
  box.innerHTML = r.status === "ok" ?
    "T<sub>s</sub> = <b>" + list(r.ts_g) + " g</b> <span class=ok>(feasible)</span>" :
    "<span class=bad>infeasible</span>: no T<sub>s</sub> of the sections reaches these bends " +
    "on the calibrated branches" + (r.closest_ts_g ? "; drawn at the closest found, T<sub>s</sub> = " +
    list(r.closest_ts_g) + " g" : "");
}
function showTables() {
  const f = state.fwd, tip = state.theta_deg.reduce((a, b) => a + b, 0);
  $("bends").innerHTML = SEC.map((s, j) => "<tr><td style='color:" + s.colour + "'>" + s.name +
    "</td><td>" + fmt(state.tl_g[j], 1) + "</td><td>" + fmt(state.ts_g[j], 1) + "</td><td>" +
    fmt(f.section_bend_deg[j], 3) + "</td></tr>").join("") +
    "<tr><td>tip heading</td><td></td><td></td><td>" + fmt(tip, 3) + "</td></tr>";
  $("units").innerHTML = f.units.map((u, m) => "<tr><td style='color:" +
    SEC[JOINTS[m].sec].colour + "'>" + D.unit_names[m] + "</td><td>" + fmt(f.theta_deg[m], 3) +
    "</td><td>" + (u.code === OK ? u.regime : "<span class=bad>" + REASONS[u.code] +
    (u.code === TL_RANGE ? " (its equivalent pair is outside its section's levels)" :
      " (a joint's equivalent pair is outside its section's levels)") + "</span>") + "</td><td>" +
    fmt(u.tl_eq_g, 1) + "</td><td>" + fmt(u.ts_eq_g, 1) + "</td></tr>").join("");
}
function draw() {
  const svg = $("shape"), L = NJ * D.unit_height_mm;
  svg.setAttribute("viewBox", [-0.45 * L, -1.05 * L, 1.55 * L, 2.1 * L].join(" "));
  svg.innerHTML = shapeSvg(state.xy, L, (k) => SEC[JOINTS[k].sec].colour);
}

"""

_CHECK = r"""
// ----- #check=JSON: drive the sliders with given positions (browser tests) ------------
function setControls(q) {
  $(q.target_deg ? "mode-inverse" : "mode-forward").checked = true;
  SEC.forEach((s, j) => {
    $("tl-" + j).value = String(q.tl_g[j]);
    if (q.target_deg) $("bend-" + j).value = String(q.target_deg[j]);
    else $("ts-" + j).value = String(q.ts_g[j]);
  });
  update();
  return {mode: state.mode, tl_g: state.tl_g, ts_g: state.ts_g, target_deg: state.target_deg,
          inverse: state.inverse, theta_deg: state.theta_deg,
          section_bend_deg: state.fwd.section_bend_deg, code: state.fwd.code,
          regime: state.fwd.units.map((u) => u.regime), xy: state.xy,
          result_text: $("inverse-result").textContent};
}
function runCheck() {
  const m = /^#check=(.*)$/.exec(location.hash);
  if (!m) return;
  const q = JSON.parse(decodeURIComponent(m[1]));
  const raw = (r) => sectionsForward(r.tl_g, r.ts_g);
  const inverse = (r) => sectionsInverse(r.target_deg, r.tl_g);
  const out = {controls: (q.controls || []).map(setControls), raw: (q.raw || []).map(raw),
               inverse: (q.inverse || []).map(inverse)};
  $("check-results").textContent = JSON.stringify(out);
  document.body.dataset.check = "done";
}

window.addEventListener("error", () => {
  document.body.dataset.errors = String(Number(document.body.dataset.errors || 0) + 1);
});
window.bendmap = {sectionsForward, sectionsInverse, jointXyOf, state, REASONS};
buildControls();
SEC.forEach((s, j) => {  // a bent robot to start with
  $("tl-" + j).value = String(Math.round(s.ranges.tl_lo_g + 0.25 * (s.ranges.tl_hi_g -
    s.ranges.tl_lo_g)));
  $("ts-" + j).value = String(Math.round(0.3 * s.ranges.ts_hi_g));
  $("bend-" + j).value = String(Math.round(0.4 * s.n_units * s.ranges.theta_hi_deg));
});
update();
runCheck();
document.body.dataset.ready = "1";
})();
"""

#: The page's model without the page (forward and inverse, no DOM but the embedded data):
#: it opens the page's closure and leaves it open, for a JS engine to run calls inside it.
SECTIONS_MODEL = CORE + _FORWARD + SECTIONS_INVERSE
SECTIONS_SCRIPT = SECTIONS_MODEL + _PAGE + _CHECK
