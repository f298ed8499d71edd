"""The multi-section explorer's inverse in JavaScript: target bend and T_l of every section ->
T_s of every section, :meth:`bendmap.statics.sections.SectionsMap.ts_from_section_bend` step
for step.

``sectionsInverse(bend, tl)`` runs, as Python does: the start of
:func:`~bendmap.statics.section_chain_scalar.start_ts_scalar` per section; the damped Newton method
of ``sections._newton`` on the exact Jacobian (a port of
:func:`~bendmap.statics.section_chain_scalar.forward_jacobian_scalar`: the loads, capstan factors and
wraps differentiated base outward, own slopes floored at 2e-3 deg/g, steps clipped to
400 g, up to 12 halvings, 40 iterations); where it stalls, ``SectionsMap._search``
(finite-difference Jacobians of 0.5 g, dead-band walk of 100 g, 2-norm condition number by a
one-sided Jacobi SVD, refused above 1e8, steps clipped to 200 g, 8 halvings) from that start
and then from each section's isolated solution (scipy's ``brentq`` ported, ``xtol`` 1e-6 g).
The tolerance on every section's bend is 1e-5 deg. It returns ``{status: "ok", ts_g}`` or
``{status: "infeasible", ts_g: null, closest_ts_g}`` (the best point Newton or the searches
stood at, by the sum of squared section-bend residuals, as the ``closest`` of Python's
:class:`~bendmap.errors.InfeasibleError`).

It runs inside the page's closure (:mod:`bendmap.export.explorer_sections_script`): its tables
``E``, sections ``SEC``, ``JOINTS``, ``sectionBends`` and ``sectionsForward``.
:data:`SECTIONS_INVERSE` holds the whole inverse: the Newton constants, the ported library
routines (:mod:`bendmap.export.explorer_numerics`: ``solveLinear``, ``cond2``, ``brentq``), the
exact Jacobian (:mod:`bendmap.export.explorer_sections_jacobian`: ``forwardJacobian``), then
the solve of this module (``newton``, ``search``, ``isolatedStarts``, ``startTs``,
``sectionsInverse``).
"""

from __future__ import annotations

from bendmap.export.explorer_numerics import NUMERICS
from bendmap.export.explorer_sections_jacobian import SECTIONS_JACOBIAN
from bendmap.statics.section_newton import MAX_ITER, MAX_STEP_G, MIN_SLOPE

__all__ = ["SECTIONS_INVERSE"]

#: The Newton constants, taken from :mod:`bendmap.statics.section_newton` so the two cannot drift.
_CONSTANTS = (f"const INV_ITER = {MAX_ITER}, MAX_STEP_G = {MAX_STEP_G!r}, "
              f"MIN_SLOPE = {MIN_SLOPE!r}, BEND_TOL_DEG = 1e-5;\n")

_HEAD = r"""
// ----- the inverse: SectionsMap.ts_from_section_bend, step for step ----------------------
"""

#: The solve on the section bends: Newton, the search, the starts, ``sectionsInverse``.
_SOLVE = r"""function residual(target, tl, ts) {
  const f = forwardJacobian(tl, ts), r = f.bends.map((b, i) => b - target[i]);
  let norm = 0;
  r.forEach((v) => { norm += v * v; });
  return {norm: norm === norm ? norm : Infinity, r: r, jac: f.jac};
}
const stepOf = (v, lim) => (v !== v ? 0.0 : Math.min(Math.max(v, -lim), lim));  // nan_to_num, clip
// damped Newton on the section bends (sections._newton): {ts, ok}
function newton(target, tl, ts, tol) {
  let {norm, r, jac} = residual(target, tl, ts);
  for (let it = 0; it < INV_ITER; ++it) {
    if (pyMax(r.map(Math.abs)) < tol) return {ts: ts, ok: true};
    const a = jac.map((row) => row.slice());
    for (let j = 0; j < S; ++j) a[j][j] = MIN_SLOPE > a[j][j] ? MIN_SLOPE : a[j][j];
    const minus = r.map((v) => -v);
    let step = solveLinear(a, minus);
    if (step === null) step = minus.map((v, j) => v / a[j][j]);
    step = step.map((v) => stepOf(v, MAX_STEP_G));
    let trial = null, t = null, k = 0;
    for (; k < 12; ++k) {
      trial = ts.map((x, i) => Math.max(x + step[i], 0.0));
      t = residual(target, tl, trial);
      if (t.norm <= norm) break;
      step = step.map((d) => 0.5 * d);
    }
    if (k === 12 || trial.every((v, i) => v === ts[i])) return {ts: ts, ok: false};
    ts = trial; norm = t.norm; r = t.r; jac = t.jac;
  }
  return {ts: ts, ok: false};
}
const bendsAt = (tl, ts) => sectionsForward(tl, ts).section_bend_deg;
// the slower, more forgiving solve (SectionsMap._search): ts or null; every iterate
// pushed onto seen
function search(target, tl, ts, tol, seen) {
  for (let it = 0; it < INV_ITER; ++it) {
    seen.push(ts);
    const b0 = bendsAt(tl, ts), r = b0.map((v, i) => v - target[i]), ar = r.map(Math.abs);
    if (r.every(fin) && npMax(ar) < tol) return ts;
    const jac = [];
    for (let i = 0; i < S; ++i) jac.push(zeros(S));
    for (let k = 0; k < S; ++k) {
      const bk = bendsAt(tl, ts.map((x, i) => x + (i === k ? 0.5 : 0.0)));
      for (let i = 0; i < S; ++i) jac[i][k] = (bk[i] - b0[i]) / 0.5;
    }
    const dead = r.map((v, i) => fin(v) && Math.abs(v) > tol && !jac[i].some((x) => x !== 0));
    if (dead.some((d) => d)) {
      ts = ts.map((x, i) => Math.max(x - 100.0 * (dead[i] ? 1 : 0) * Math.sign(r[i]), 0.0));
      continue;
    }
    if (!jac.every((row) => row.every(fin)) || cond2(jac) > 1e8) return null;
    const step = solveLinear(jac, r.map((v) => -v)).map((v) => Math.min(Math.max(v, -200.0), 200.0));
    const base = npMax(ar);
    let next = null;
    for (let c = 0; c < 8 && next === null; ++c) {
      const cand = ts.map((x, i) => Math.max(x + step[i] * 0.5 ** c, 0.0));
      const rc = npMax(bendsAt(tl, cand).map((v, i) => Math.abs(v - target[i])));
      if (fin(rc) && rc < base) next = cand;
    }
    if (next === null) return null;
    ts = next;
  }
  seen.push(ts);
  return null;
}
// the point of seen nearest the target by Newton's objective, the sum of squared residuals
// (NaN: none), the first of equals (statics.section_search.best_seen)
function bestSeen(target, tl, seen) {
  let best = 0, bestNorm = Infinity;
  seen.forEach((ts, q) => {
    const n = bendsAt(tl, ts).reduce((a, v, i) => a + (v - target[i]) ** 2, 0.0);
    if (n === n && n < bestNorm) { best = q; bestNorm = n; }
  });
  return seen[best];
}
function unitMaps(j) {
  const s = SEC[j], out = [];
  for (let u = 0; u < s.n_units; ++u) out.push(E[j].mapIndex(s.n_units, u, BEND));
  return out;
}
// each section's T_s bending it alone to its target, coupling ignored
// (statics.section_search.isolated_starts)
function isolatedStarts(target, tl) {
  return SEC.map((s, j) => {
    const e = E[j], ms = unitMaps(j), bend = target[j], tlj = tl[j];
    const miss = (x) => {
      const lo = Math.min(tlj, x), hi = Math.max(tlj, x);
      let sum = 0;
      ms.forEach((m) => { sum += e.thetaFromTs(m, lo, hi).theta_deg; });
      const v = Math.sign(x - tlj) * sum - bend;
      return fin(v) ? v : (bend >= 0 ? 1e3 : -1e3);
    };
    const lo = bend >= 0 ? tlj : e.T.tl[e.T.map_l0[ms[0]]], hi = bend >= 0 ? 20000.0 : tlj;
    return hi > lo && miss(lo) * miss(hi) <= 0 ? brentq(miss, lo, hi, 1e-6) : tlj;
  });
}
// the start of one section (start_ts_scalar): each unit at |bend| / k, averaged
function startTs(j, bend, tl) {
  const e = E[j], T = e.T, ms = unitMaps(j), per = Math.abs(bend) / ms.length;
  let x = 0;
  ms.forEach((m) => {
    const l0 = T.map_l0[m], t = Math.min(Math.max(tl, T.tl[l0]), T.tl[l0 + T.map_nl[m] - 1]);
    const [jj, w] = e.interval(m, t), lo = e.lerp(T.th_on, jj, w), hi = e.lerp(T.th_max, jj, w);
    x += e.blendTs(jj, w, Math.min(Math.max(per, lo), hi));
  });
  x /= ms.length;
  return bend >= 0 ? x : Math.max(2 * tl - x, 0.0);
}
// target bend (S,) [deg] and T_l (S,) [g] of every section -> T_s (S,) [g]
function sectionsInverse(target, tl, tol) {
  tol = tol === undefined ? BEND_TOL_DEG : tol;
  if (!(target.every(fin) && tl.every((t) => fin(t) && t >= 0)))
    return {status: "bad_input", ts_g: null, closest_ts_g: null};
  const ts0 = target.map((b, j) => startTs(j, b, tl[j]));
  const nw = newton(target, tl, ts0, tol);
  if (nw.ok) return {status: "ok", ts_g: nw.ts, closest_ts_g: null};
  const seen = [nw.ts];  // Newton's last iterate: its best (its norm never rises)
  for (const start of [ts0, isolatedStarts(target, tl)]) {
    const found = search(target, tl, start, tol, seen);
    if (found !== null) return {status: "ok", ts_g: found, closest_ts_g: null};
  }
  return {status: "infeasible", ts_g: null, closest_ts_g: bestSeen(target, tl, seen)};
}
"""

SECTIONS_INVERSE = _HEAD + _CONSTANTS + NUMERICS + SECTIONS_JACOBIAN + _SOLVE
