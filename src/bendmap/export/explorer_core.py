"""The explorer's evaluation of a map's flat tables in JavaScript (the pages' shared core).

``bendmapTables(T)`` takes the tables of :func:`~bendmap.export.tables.c_tables_from_map` (as
JSON) and returns the C export's functions over them (:mod:`bendmap.export.c_text`), operation
for operation: the same level interval, piece selection, Horner order, blend over T_l,
feasibility codes, and the forward map by the same safeguarded Newton iteration to 1e-10 deg.
JavaScript numbers are IEEE doubles, so the page gives the C code's (and so the Python map's)
numbers up to rounding. One call per table set: a multi-section page holds one per section.
``jointXyOf`` is the planar kinematics of ``docs/conventions.md``.
"""

from __future__ import annotations

__all__ = ["CORE"]

CORE = r"""
"use strict";
const TOL_DEG = 1e-10, MAX_ITER = 60, DEG = Math.PI / 180;
const OK = 0, TL_RANGE = 3, NOT_FINITE = 4, NO_MAP = 5, NEGATIVE_TS = 6;
const REASONS = ["ok", "below_onset", "above_max", "tl_range", "not_finite", "no_map",
                 "negative_ts"];
const fin = Number.isFinite;

// the C export's functions over one set of flat tables T
function bendmapTables(T) {
const NC = T.nc;
function mapIndex(n, unit, dir) {
  for (let m = 0; m < T.map_n.length; ++m)
    if (T.map_n[m] === n && T.map_unit[m] === unit && T.map_dir[m] === dir) return m;
  return -1;
}
function interval(m, tl) {
  const l0 = T.map_l0[m], nl = T.map_nl[m];
  let k = 0;
  while (k < nl && T.tl[l0 + k] <= tl) ++k;
  k -= 1;
  if (k < 0) k = 0;
  if (k > nl - 2) k = nl - 2;
  const j = l0 + k;
  return [j, (tl - T.tl[j]) / (T.tl[j + 1] - T.tl[j])];
}
function piece(g, th) {
  const b = T.brk[g];
  return 4 * g + (th > b[0]) + (th > b[1]) + (th > b[2]);
}
function levelTs(g, th) {
  const p = piece(g, th), c = T.coef[p], u = (th - T.cen[p]) * T.scl[p];
  let r = c[NC - 1];
  for (let i = NC - 2; i >= 0; --i) r = r * u + c[i];
  return r;
}
function levelTsDts(g, th) {
  const p = piece(g, th), c = T.coef[p], dc = T.dcoef[p], u = (th - T.cen[p]) * T.scl[p];
  let r = c[NC - 1], d = dc[NC - 1];
  for (let i = NC - 2; i >= 0; --i) { r = r * u + c[i]; d = d * u + dc[i]; }
  return [r, d];
}
function blendTs(j, w, th) { const a = levelTs(j, th); return a + w * (levelTs(j + 1, th) - a); }
function lerp(v, j, w) { return v[j] + w * (v[j + 1] - v[j]); }
function codeOf(m, th, tl, j, w) {
  const l0 = T.map_l0[m], nl = T.map_nl[m];
  if (!(fin(th) && fin(tl))) return NOT_FINITE;
  if (tl < T.tl[l0] || tl > T.tl[l0 + nl - 1]) return TL_RANGE;
  if (th > lerp(T.th_max, j, w)) return 2;
  if (th < lerp(T.th_on, j, w)) return 1;
  return OK;
}
function feasibility(m, th, tl) {
  if (m < 0 || m >= T.map_n.length) return NO_MAP;
  if (!fin(tl)) return NOT_FINITE;
  const [j, w] = interval(m, tl);
  return codeOf(m, th, tl, j, w);
}
// inverse: {code, ts_g} (NaN unless ok)
function tsFromTheta(m, th, tl) {
  if (m < 0 || m >= T.map_n.length) return {code: NO_MAP, ts_g: NaN};
  if (!fin(tl) || !fin(th)) return {code: NOT_FINITE, ts_g: NaN};
  const [j, w] = interval(m, tl), code = codeOf(m, th, tl, j, w);
  return {code: code, ts_g: code === OK ? blendTs(j, w, th) : NaN};
}
function solveTheta(j, w, ts, lo, hi) {
  const fLo = blendTs(j, w, lo) - ts, fHi = blendTs(j, w, hi) - ts;
  const span = fHi > fLo ? fHi - fLo : 1.0;
  let t = -fLo / span;
  if (t < 0.0) t = 0.0;
  if (t > 1.0) t = 1.0;
  let x = lo + (hi - lo) * t, out = x;
  for (let it = 0; it < MAX_ITER; ++it) {
    const [fa, da] = levelTsDts(j, x), [fb, db] = levelTsDts(j + 1, x);
    let f = fa + w * (fb - fa);
    const df = da + w * (db - da);
    f -= ts;
    if (f < 0) lo = x; else hi = x;
    let xn = x - f / df;
    if (!((xn >= lo) && (xn <= hi))) xn = 0.5 * (lo + hi);  // also NaN
    if (f === 0) xn = x;
    out = xn;
    if (Math.abs(xn - x) <= TOL_DEG || f === 0 || hi - lo <= TOL_DEG) break;
    x = xn;
  }
  return out;
}
// forward of one unit: {code, theta_deg, regime, ts_onset_g, ts_stop_g}
function thetaFromTs(m, tl, ts) {
  const res = {code: OK, theta_deg: NaN, regime: "", ts_onset_g: NaN, ts_stop_g: NaN};
  if (m < 0 || m >= T.map_n.length) { res.code = NO_MAP; return res; }
  if (!(fin(tl) && fin(ts))) { res.code = NOT_FINITE; return res; }
  if (ts < 0) { res.code = NEGATIVE_TS; return res; }
  const l0 = T.map_l0[m], nl = T.map_nl[m];
  if (tl < T.tl[l0] || tl > T.tl[l0 + nl - 1]) { res.code = TL_RANGE; return res; }
  const [j, w] = interval(m, tl), lo = lerp(T.th_on, j, w), hi = lerp(T.th_max, j, w);
  res.ts_onset_g = blendTs(j, w, lo);
  res.ts_stop_g = blendTs(j, w, hi);
  if (ts < res.ts_onset_g) { res.theta_deg = lerp(T.th_rest, j, w); res.regime = "rest"; }
  else if (ts < res.ts_stop_g) { res.theta_deg = solveTheta(j, w, ts, lo, hi); res.regime = "bending"; }
  else { res.theta_deg = hi; res.regime = "at stop"; }
  return res;
}
// forward of every unit of an n-unit chain, distal first
function chainThetaFromTs(n, dir, tl, ts) {
  const units = [];
  let worst = OK;
  for (let u = 0; u < n; ++u) {
    const r = thetaFromTs(mapIndex(n, u, dir), tl, ts);
    if (r.code !== OK && worst === OK) worst = r.code;
    units.push(r);
  }
  return {code: worst, units: units};
}
return {T, mapIndex, interval, lerp, levelTsDts, blendTs, feasibility, tsFromTheta, thetaFromTs,
        chainThetaFromTs};
}
// planar kinematics (docs/conventions.md), unit height h [mm]: tip first, then the joint at
// each unit's base
function jointXyOf(thetaDeg, h) {
  const n = thetaDeg.length, pts = [[0.0, 0.0]];
  let head = 0.0, x = 0.0, y = 0.0;
  for (let k = n - 1; k >= 0; --k) {
    head += thetaDeg[k];
    x += h * Math.cos(head * DEG);
    y += h * Math.sin(head * DEG);
    pts.push([x, y]);
  }
  return pts.reverse();
}

// the robot's shape as SVG content (xy: jointXyOf's points, tip first; null: nothing drawn):
// the insertion channel in grey, unit k in colourOf(k), the joints, the tip in red
function shapeSvg(xy, L, colourOf) {
  const s = 0.006 * L;
  let g = "<rect x='" + (-0.45 * L) + "' y='" + (-7 * s) + "' width='" + (0.45 * L) +
    "' height='" + (14 * s) + "' fill='#ddd'/>";
  g += "<line x1='0' y1='0' x2='" + L + "' y2='0' stroke='#bbb' stroke-dasharray='" + 2 * s + "'/>";
  if (!xy) return g;
  const p = xy.map(([x, y]) => [x, -y]);  // SVG y points down
  for (let k = 0; k + 1 < p.length; ++k) {
    const a = p[k + 1], b = p[k];
    g += "<line x1='" + a[0] + "' y1='" + a[1] + "' x2='" + b[0] + "' y2='" + b[1] +
      "' stroke='" + colourOf(k) + "' stroke-width='" + 5 * s + "' stroke-linecap='round'/>";
  }
  p.slice(1).forEach(([x, y]) => {
    g += "<circle cx='" + x + "' cy='" + y + "' r='" + 2 * s + "' fill='#333'/>";
  });
  return g + "<circle cx='" + p[0][0] + "' cy='" + p[0][1] + "' r='" + 2.5 * s + "' fill='#c00'/>";
}

"""
