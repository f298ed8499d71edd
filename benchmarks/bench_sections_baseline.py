"""Baseline of bench_sections.py: the composed forward pass as of c56260e (every pass-through
pair's capstan factor and loads recomputed per joint), kept here to time against; with every
pair taken at its section's entry, as the composed map takes them since issue 12's fourth
pass, at the ramp's tendon directions (one pass), with the onset rule (``first_stair``) and
the in-section scaling of a pair moving against its section's side (issue 12's sixth pass), so
that both compute the same angles."""

from __future__ import annotations

import numpy as np

from bendmap.statics.section_chain import SectionChain, ramp_directions
from bendmap.statics.section_pass import first_stair

__all__ = ["old_theta_from_chain"]


def _old_pass(chain: SectionChain, tl: np.ndarray, ts: np.ndarray, h_s: np.ndarray
              ) -> np.ndarray:
    arm = np.asarray(chain.arm_mm)
    q = len(tl)
    maps = chain.joint_maps()
    theta = np.zeros((q, chain.n_joints))
    wrap = np.zeros(q)  # [rad] of the joints proximal of the present one
    entry = wrap
    for m in range(chain.n_joints - 1, -1, -1):
        j = chain.section_of_joint[m]
        if m == chain.n_joints - 1 or chain.section_of_joint[m + 1] != j:
            entry = wrap.copy()
            f = np.exp(-chain.mu * h_s[:, :j + 1] * entry[:, None])
            side = np.sign((arm[:j + 1] * (ts[:, :j + 1] * f - tl[:, :j + 1] / f)).sum(1))
        f = np.exp(-chain.mu * (h_s[:, :j + 1] * entry[:, None]
                                + (h_s[:, :j + 1] - side[:, None]) * (wrap - entry)[:, None]))
        s_t, l_t = ts[:, :j + 1] * f, tl[:, :j + 1] / f
        mom = (arm[:j + 1] * (s_t - l_t)).sum(1)
        nor = (s_t + l_t).sum(1)
        ts_eq, tl_eq = (nor + mom / arm[j]) / 2, (nor - mom / arm[j]) / 2
        lo, hi = np.minimum(ts_eq, tl_eq), np.maximum(ts_eq, tl_eq)
        th = maps[m].theta_from_ts(lo, hi, errors="nan")
        stair, th_stair, _, _ = first_stair(maps[m], lo, hi)
        theta[:, m] = np.sign(ts_eq - tl_eq) * np.where(stair & np.isfinite(th), th_stair, th)
        wrap = wrap + np.deg2rad(np.abs(np.nan_to_num(theta[:, m])))
    return theta


def old_theta_from_chain(chain: SectionChain, tl: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """``section_chain.theta_from_chain`` as of c56260e: angles (Q, J) [deg] (at the ramp's
    tendon directions, as the composed map takes them now)."""
    return _old_pass(chain, tl, ts, ramp_directions(chain, tl, ts))
