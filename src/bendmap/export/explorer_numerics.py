"""The numerical library routines the explorer's JavaScript needs, ported from what Python
calls, so that the page takes the steps Python takes.

- ``pyMax(v)``, ``npMax(v)``: Python's ``max()`` and numpy's ``max`` (their NaN rules differ);
  ``zeros(n)``: a list of ``n`` zeros;
- ``solveLinear(A, b)``: ``numpy.linalg.solve`` (LAPACK getrf/getrs: Gaussian elimination
  with partial pivoting); ``null`` where ``A`` is singular;
- ``cond2(A)``: the 2-norm condition number (``numpy.linalg.cond``) by a one-sided Jacobi SVD;
- ``brentq(f, xa, xb, xtol)``: ``scipy.optimize.brentq`` (its C code), ``rtol`` 4 eps,
  100 iterations.

The multi-section explorer's inverse (:mod:`bendmap.export.explorer_sections_inverse`) runs
them inside the page's closure.
"""

from __future__ import annotations

__all__ = ["NUMERICS"]

NUMERICS = r"""const EPS = 2.220446049250313e-16;
const pyMax = (v) => v.reduce((m, x) => (x > m ? x : m));  // Python's max(): NaN-order rules
const npMax = (v) => (v.some((x) => x !== x) ? NaN : Math.max(...v));  // numpy's max
const zeros = (n) => new Array(n).fill(0.0);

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
"""
