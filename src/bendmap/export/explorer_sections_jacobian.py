"""The multi-section explorer's forward map with its Jacobian in JavaScript: one query's joint
angles, section bends and d(bend)/d(T_s), a port of
:func:`~bendmap.statics.section_chain_scalar.forward_jacobian_scalar`.

``forwardJacobian(tl, ts)`` returns ``{theta, bends, jac}`` (``jac`` of shape (S, S)):
``passScalar`` is one pass from the base outward at the tendons' ramp directions
(``_pass_scalar``: the loads, capstan factors and wraps differentiated along the chain), and
``unitScalar`` one unit at its load pair with the angle's derivatives by both loads
(``_unit_scalar``; own slopes floored as Python floors them).

It runs inside the page's closure (:mod:`bendmap.export.explorer_sections_script`): its
tables ``E``, sections ``SEC``, ``JOINTS``, ``ARM``, ``MU``, ``sectionSide``,
``rampDirections``, ``firstStair`` and ``sectionBends``, and ``zeros`` of
:mod:`bendmap.export.explorer_numerics`. The inverse
(:mod:`bendmap.export.explorer_sections_inverse`) steps on it.
"""

from __future__ import annotations

__all__ = ["SECTIONS_JACOBIAN"]

SECTIONS_JACOBIAN = ("// one unit at the pair (lo, hi): [theta, dtheta/dlo, dtheta/dhi] "
                     "(section_chain_scalar._unit_scalar)\n" + r"""function unitScalar(q, lo, hi) {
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
""")
