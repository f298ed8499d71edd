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
"""

from __future__ import annotations

from bendmap.statics.section_newton import MAX_ITER, MAX_STEP_G, MIN_SLOPE

__all__ = ["SECTIONS_INVERSE"]

#: The Newton constants, taken from :mod:`bendmap.statics.section_newton` so the two cannot drift.
_CONSTANTS = (f"const INV_ITER = {MAX_ITER}, MAX_STEP_G = {MAX_STEP_G!r}, "
              f"MIN_SLOPE = {MIN_SLOPE!r}, BEND_TOL_DEG = 1e-5;\n")

SECTIONS_INVERSE = r"""
// ----- the inverse: SectionsMap.ts_from_section_bend, step for step ----------------------
""" + _CONSTANTS + r"""const EPS = 2.220446049250313e-16;
const pyMax = (v) => v.reduce((m, x) => (x > m ? x : m));  // Python's max(): NaN-order rules
const npMax = (v) => (v.some((x) => x !== x) ? NaN : Math.max(...v));  // numpy's max
const zeros = (n) => new Array(n).fill(0.0);

// one unit at the pair (lo, hi): [theta, dtheta/dlo, dtheta/dhi] (section_chain_scalar._unit_scalar)
function unitScalar(q, lo, hi) {
  const e = E[q.sec], T = e.T, m = q.m, l0 = T.map_l0[m], nl = T.map_nl[m];
  if (!(lo >= T.tl[l0] && lo <= T.tl[l0 + nl - 1]) || hi !== hi) return [NaN, 0.0, 0.0];
  const [j, w] = e.interval(m, lo), inv = 1.0 / (T.tl[j + 1] - T.tl[j]);
  const r = e.thetaFromTs(m, lo, hi);
  if (r.regime === "rest") {
    const st = firstStair(q, lo, hi);
    return st || [r.theta_deg, (T.th_rest[j + 1] - T.th_rest[j]) * inv, 0.0];
  }
  if (r.regime === "at stop") return [r.theta_deg, (T.th_max[j + 1] - T.th_max[j]) * inv, 0.0];
  const x = r.theta_deg, [a, da] = e.levelTsDts(j, x), [b, db] = e.levelTsDts(j + 1, x);
  const slope = da + w * (db - da);  // dT_s/dtheta [g/deg]
  if (!(slope > 0)) return [x, 0.0, 0.0];
  return [x, -(b - a) * inv / slope, 1.0 / slope];
}
// one base-outward pass at directions h: angles (J,) and dtheta/dts (J, S) (_pass_scalar)
function passScalar(tl, ts, h) {
  const theta = zeros(NJ), dtheta = [];
  for (let m = 0; m < NJ; ++m) dtheta.push(zeros(S));
  let wrap = 0.0, dwrap = zeros(S), entry = wrap, dentry = dwrap, side = 0.0;
  for (let m = NJ - 1; m >= 0; --m) {
    const j = JOINTS[m].sec;
    if (m === NJ - 1 || JOINTS[m + 1].sec !== j) {
      entry = wrap; dentry = dwrap.slice(); side = sectionSide(tl, ts, h, j, entry);
    }
    const w = wrap - entry;
    let tsEq = 0.0, tlEq = 0.0, ceS = 0.0, ceL = 0.0, cwS = 0.0, cwL = 0.0;
    const dTs = zeros(S), dTl = zeros(S);
    for (let i = 0; i <= j; ++i) {
      // every pair at the section's entry, inside it from the calibration's pattern to h
      const f = Math.exp(-MU * h[i] * entry - MU * (h[i] - side) * w);
      const s = ts[i] * f, lt = tl[i] / f, r = ARM[i] / ARM[j];
      tsEq += 0.5 * ((1 + r) * s + (1 - r) * lt);
      tlEq += 0.5 * ((1 - r) * s + (1 + r) * lt);
      dTs[i] += 0.5 * (1 + r) * f;
      dTl[i] += 0.5 * (1 - r) * f;
      const gs = 0.5 * ((1 + r) * s - (1 - r) * lt), gl = 0.5 * ((1 - r) * s - (1 + r) * lt);
      ceS -= MU * h[i] * gs; ceL -= MU * h[i] * gl;
      cwS -= MU * (h[i] - side) * gs; cwL -= MU * (h[i] - side) * gl;
    }
    for (let k = 0; k < S; ++k) {
      const dw = dwrap[k] - dentry[k];
      dTs[k] += ceS * dentry[k] + cwS * dw;
      dTl[k] += ceL * dentry[k] + cwL * dw;
    }
    let u, sgn, dLo, dHi;
    if (tsEq >= tlEq) {
      u = unitScalar(JOINTS[m], tlEq, tsEq);
      sgn = tsEq > tlEq ? 1.0 : 0.0; dLo = dTl; dHi = dTs;
    } else {
      u = unitScalar(JOINTS[m], tsEq, tlEq);
      sgn = -1.0; dLo = dTs; dHi = dTl;
    }
    theta[m] = sgn * u[0];
    const dth = dTs.map((_, k) => sgn * (u[1] * dLo[k] + u[2] * dHi[k]));
    dtheta[m] = dth;
    if (u[0] === u[0]) {
      const a = theta[m] > 0 ? 1.0 : (theta[m] < 0 ? -1.0 : 0.0);
      wrap += Math.abs(theta[m]) * DEG;
      dwrap = dwrap.map((v, k) => v + a * DEG * dth[k]);
    }
  }
  return [theta, dtheta];
}
// angles, section bends and dbend/dts (S, S) of one query (forward_jacobian_scalar)
function forwardJacobian(tl, ts) {
  const [theta, dtheta] = passScalar(tl, ts, rampDirections(tl, ts));
  const jac = [];
  for (let i = 0; i < S; ++i) jac.push(zeros(S));
  JOINTS.forEach((q, m) => { for (let k = 0; k < S; ++k) jac[q.sec][k] += dtheta[m][k]; });
  return {theta: theta, bends: sectionBends(theta), jac: jac};
}
function residual(target, tl, ts) {
  const f = forwardJacobian(tl, ts), r = f.bends.map((b, i) => b - target[i]);
  let norm = 0;
  r.forEach((v) => { norm += v * v; });
  return {norm: norm === norm ? norm : Infinity, r: r, jac: f.jac};
}
// A x = b by Gaussian elimination with partial pivoting (LAPACK getrf/getrs); null: singular
function solveLinear(A, b) {
  const n = b.length, a = A.map((row) => row.slice()), x = b.slice();
  for (let c = 0; c < n; ++c) {
    let p = c;
    for (let i = c + 1; i < n; ++i) if (Math.abs(a[i][c]) > Math.abs(a[p][c])) p = i;
    if (a[p][c] === 0) return null;
    [a[c], a[p]] = [a[p], a[c]];
    [x[c], x[p]] = [x[p], x[c]];
    for (let i = c + 1; i < n; ++i) {
      const f = a[i][c] / a[c][c];
      for (let k = c + 1; k < n; ++k) a[i][k] -= f * a[c][k];
      x[i] -= f * x[c];
    }
  }
  for (let i = n - 1; i >= 0; --i) {
    let s = x[i];
    for (let k = i + 1; k < n; ++k) s -= a[i][k] * x[k];
    x[i] = s / a[i][i];
  }
  return x;
}
// 2-norm condition number (numpy.linalg.cond) by a one-sided Jacobi SVD
function cond2(A) {
  const n = A.length, a = A.map((row) => row.slice());
  for (let sweep = 0; sweep < 60; ++sweep) {
    let rotated = false;
    for (let p = 0; p < n - 1; ++p) for (let q = p + 1; q < n; ++q) {
      let al = 0, be = 0, ga = 0;
      for (let i = 0; i < n; ++i) {
        al += a[i][p] * a[i][p]; be += a[i][q] * a[i][q]; ga += a[i][p] * a[i][q];
      }
      if (ga === 0 || Math.abs(ga) <= EPS * Math.sqrt(al * be)) continue;
      rotated = true;
      const z = (be - al) / (2 * ga), t = (z >= 0 ? 1 : -1) / (Math.abs(z) + Math.sqrt(1 + z * z));
      const c = 1 / Math.sqrt(1 + t * t), s = c * t;
      for (let i = 0; i < n; ++i) {
        const u = a[i][p], v = a[i][q];
        [a[i][p], a[i][q]] = [c * u - s * v, s * u + c * v];
      }
    }
    if (!rotated) break;
  }
  const sv = [];
  for (let k = 0; k < n; ++k) {
    let s = 0;
    for (let i = 0; i < n; ++i) s += a[i][k] * a[i][k];
    sv.push(Math.sqrt(s));
  }
  return Math.max(...sv) / Math.min(...sv);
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
// (NaN: none), the first of equals (SectionsMap._best_seen)
function bestSeen(target, tl, seen) {
  let best = 0, bestNorm = Infinity;
  seen.forEach((ts, q) => {
    const n = bendsAt(tl, ts).reduce((a, v, i) => a + (v - target[i]) ** 2, 0.0);
    if (n === n && n < bestNorm) { best = q; bestNorm = n; }
  });
  return seen[best];
}
const signbit = (x) => x < 0 || Object.is(x, -0);
// scipy.optimize.brentq (its C code), rtol 4 eps, 100 iterations
function brentq(f, xa, xb, xtol) {
  const rtol = 4 * EPS;
  let xpre = xa, xcur = xb, xblk = 0.0, fblk = 0.0, spre = 0.0, scur = 0.0;
  let fpre = f(xpre), fcur = f(xcur);
  if (fpre === 0) return xpre;
  if (fcur === 0) return xcur;
  for (let i = 0; i < 100; ++i) {
    if (fpre !== 0 && fcur !== 0 && signbit(fpre) !== signbit(fcur)) {
      xblk = xpre; fblk = fpre; spre = scur = xcur - xpre;
    }
    if (Math.abs(fblk) < Math.abs(fcur)) {
      xpre = xcur; xcur = xblk; xblk = xpre;
      fpre = fcur; fcur = fblk; fblk = fpre;
    }
    const delta = (xtol + rtol * Math.abs(xcur)) / 2, sbis = (xblk - xcur) / 2;
    if (fcur === 0 || Math.abs(sbis) < delta) return xcur;
    if (Math.abs(spre) > delta && Math.abs(fcur) < Math.abs(fpre)) {
      let stry;
      if (xpre === xblk) stry = -fcur * (xcur - xpre) / (fcur - fpre);
      else {
        const dpre = (fpre - fcur) / (xpre - xcur), dblk = (fblk - fcur) / (xblk - xcur);
        stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre));
      }
      if (2 * Math.abs(stry) < Math.min(Math.abs(spre), 3 * Math.abs(sbis) - delta)) {
        spre = scur; scur = stry;  // good short step
      } else { spre = sbis; scur = sbis; }
    } else { spre = sbis; scur = sbis; }
    xpre = xcur; fpre = fcur;
    xcur += Math.abs(scur) > delta ? scur : (sbis > 0 ? delta : -delta);
    fcur = f(xcur);
  }
  return xcur;
}
function unitMaps(j) {
  const s = SEC[j], out = [];
  for (let u = 0; u < s.n_units; ++u) out.push(E[j].mapIndex(s.n_units, u, BEND));
  return out;
}
// each section's T_s bending it alone to its target, coupling ignored (_isolated_starts)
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
