"""The next tension path of the closed loop, chosen on the particles' predicted landings.

T_s alone at the target's T_l lands the joint on a lattice of angles; a detour through another
T_l moves the breakaway to another normal force, so it lands between the lattice's points
(:mod:`bendmap.control.particles`). :func:`candidate_paths` lists single T_s set-points at the
target's T_l and two-point detours ``(T_l', T_s') -> (T_l, T_s'')``: small offsets of both
tensions, or (``dips``) T_l dipped toward 0 with T_s released toward it, then a re-bend at the
target's T_l, which lands between the points even where the T_s steps are 3 deg wide (T_l =
800 g). :func:`best_path` picks the one most likely to land within the tolerance, a detour only
when it is worth its extra command, and none the particles do not trust to land closer.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from bendmap.control.particles import ParticleChain, Path
from bendmap.sweeps.table import TENSION_RANGE_G

__all__ = ["candidate_paths", "best_path", "scored_feed_forward", "feed_forward_candidates"]

#: Offsets of the candidates, as fractions of the present normal force ``T_s + T_l`` (the
#: stick band and the steps grow with it).
_SINGLE = (-0.5, -0.38, -0.28, -0.2, -0.14, -0.09, -0.055, -0.03, -0.012,
           0.012, 0.03, 0.055, 0.09, 0.14, 0.2, 0.28, 0.38, 0.5)
#: Dip detours (``dips=True``): T_l' dips to these fractions of the target's T_l, T_s' goes to
#: ``T_l' + g (T_s - T_l')`` (g = 0: released onto T_l'), and the return to ``T_s + d (T_s + T_l)``
#: at the target's T_l. A deep release at a low T_l and a re-bend lands where the breakaway's
#: normal force puts it: between the lattice's points even where its steps are 3 deg wide.
_DIP_TL = (0.0, 0.4, 0.8)
_DIP_TS = (0.0, 0.25, 0.6)
_DIP_BACK_TS = (-0.2, -0.1, -0.04, 0.0, 0.04, 0.1)
#: Offset detours (``dips=False``): ``(T_l + a s, T_s + b s) -> (T_l, T_s + c s)``, s = T_s + T_l.
_DETOUR_TL = (-0.25, -0.15, -0.075, 0.075, 0.15, 0.25)
_DETOUR_TS = (-0.3, -0.2, -0.12, -0.06, 0.0, 0.075, 0.15)
_BACK_TS = (-0.05, 0.0, 0.05, 0.1, 0.16)


def _detour_points(tl_g: float, ts_now_g: float, dips: bool) -> list[tuple[float, float, float]]:
    """``(T_l', T_s', T_s'')`` of every detour before clipping (module constants)."""
    scale = ts_now_g + tl_g
    if dips:
        return [(f * tl_g, f * tl_g + g * (ts_now_g - f * tl_g), ts_now_g + d * scale)
                for f in _DIP_TL for g in _DIP_TS for d in _DIP_BACK_TS]
    return [(tl_g + a * scale, ts_now_g + b * scale, ts_now_g + c * scale)
            for a in _DETOUR_TL for b in _DETOUR_TS for c in _BACK_TS]


def candidate_paths(tl_g: float, ts_now_g: float, ts_cap_g: float, *, detours: bool = True,
                    dips: bool = False) -> list[Path]:
    """Tension paths from ``(tl_g, ts_now_g)`` that end at ``tl_g`` with ``T_l <= T_s <= cap``.

    Detours: offsets of both tensions scaled with ``T_s + T_l``, or (``dips``) T_l dipped
    toward 0 with T_s released toward it, then back. Detour T_l stays inside the tension
    range; every T_s is clipped into ``[T_l, cap]``.
    """
    lo, hi = TENSION_RANGE_G
    scale = ts_now_g + tl_g

    def ts(v: float, tl: float) -> float:
        return float(min(max(v, tl), ts_cap_g))

    out: list[Path] = []
    seen: set[tuple[tuple[float, float], ...]] = set()
    for d in _SINGLE:
        p: tuple[tuple[float, float], ...] = ((float(tl_g), ts(ts_now_g + d * scale, tl_g)),)
        if p[0][1] != ts_now_g and p not in seen:
            seen.add(p)
            out.append(p)
    if not detours:
        return out
    for tl1, ts1, ts2 in _detour_points(float(tl_g), float(ts_now_g), dips):
        if not lo <= tl1 <= min(hi, ts_cap_g):
            continue
        p = ((float(tl1), ts(ts1, tl1)), (float(tl_g), ts(ts2, tl_g)))
        if p not in seen:
            seen.add(p)
            out.append(p)
    return out


def _refined(paths: Sequence[Path], scale: float, ts_cap_g: float) -> list[Path]:
    """Paths around each given one: every set-point's tensions moved by a finer step."""
    lo, hi = TENSION_RANGE_G
    h = 0.02 * scale
    out: list[Path] = []
    for p in paths:
        tl_end = p[-1][0]
        for a in (-h, 0.0, h):
            for b in (-h, 0.0, h):
                if len(p) == 1:
                    ts = min(max(p[0][1] + a + b / 3, tl_end), ts_cap_g)
                    out.append(((tl_end, ts),))
                    continue
                tl1 = min(max(p[0][0] + a, lo), hi)
                for c in (-h / 2, 0.0, h / 2):
                    out.append(((tl1, min(max(p[0][1] + b, tl1), ts_cap_g)),
                                (tl_end, min(max(p[1][1] + c, tl_end), ts_cap_g))))
    return out


def _scores(pc: ParticleChain, paths: Sequence[Path], unit_index: int, theta_deg: float,
            tolerance_deg: float, error_now_deg: float, detour_cost: float, n_sample: int,
            cross_cost: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    idx, w = pc.sample(n_sample)
    signed = pc.predict(paths, idx)[:, :, unit_index] - theta_deg  # (K, S)
    err = np.abs(signed)
    hit = (err <= tolerance_deg) @ w
    score = hit - detour_cost * np.array([len(p) - 1 for p in paths])
    closer = (err < abs(error_now_deg) - 0.5 * tolerance_deg) @ w
    if cross_cost > 0 and error_now_deg < 0:
        # from above: a landing below the target (a joint that may lock there) costs more
        below = signed < -tolerance_deg
        score = score - cross_cost * (below @ w)
        err = err * np.where(below, 1.0 + cross_cost, 1.0)
    return score, hit, err @ w, closer


def _joined(a: tuple[np.ndarray, ...], b: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    return tuple(np.concatenate(v) for v in zip(a, b, strict=True))


def best_path(pc: ParticleChain, paths: Sequence[Path], unit_index: int, theta_deg: float,
              tolerance_deg: float, error_now_deg: float, *, detour_cost: float = 0.15,
              max_points: int = 2, ts_cap_g: float = math.inf, n_sample: int = 24,
              sure: float | Callable[[int], float] = 0.8, cross_cost: float = 0.0
              ) -> Path | None:
    """The path most likely to land ``unit_index`` within ``tolerance_deg`` of ``theta_deg``.

    Score: probability of a hit (particle weights) minus ``detour_cost`` per extra set-point;
    detours are predicted only where no single set-point scores ``1 - detour_cost`` (none
    could win), and the best few paths are refined once on a finer grid. Only paths that
    land closer than the present |error| ``error_now_deg`` (by half the tolerance) for at
    least ``sure`` of the weight are taken: a correction must not make things worse. ``sure``
    may depend on the path's number of set-points (a callable of it): the budget it leaves
    (:meth:`bendmap.control.settings.ControlSettings.sure_from_left`). Where none is likely to
    hit (< 0.2), the one of smallest expected |error|, if that beats the present |error| by
    half the tolerance; else None. ``cross_cost`` (0: off): from above the target
    (``error_now_deg < 0``) the probability of landing below it by more than the tolerance
    is taken off the score times ``cross_cost``, and such a landing's |error| counts
    ``1 + cross_cost`` times in the expected |error|: a released joint that lands low may
    lock there, one that stays high can be released further.
    """
    singles = [p for p in paths if len(p) == 1]
    detours = [p for p in paths if 1 < len(p) <= max_points]
    if not singles:
        singles, detours = detours, []
    if not singles:
        return None
    args = (unit_index, theta_deg, tolerance_deg, error_now_deg, detour_cost, n_sample,
            cross_cost)
    scored = [singles]
    cols: tuple[np.ndarray, ...] = _scores(pc, singles, *args)
    if detours and cols[0].max() < 1.0 - detour_cost:
        scored.append(detours)
        cols = _joined(cols, _scores(pc, detours, *args))
    every = [p for group in scored for p in group]
    score, _, mean_err, _ = cols
    top = np.unique(np.concatenate([np.argsort(-score)[:2], np.argsort(mean_err)[:2]]))
    fine = [p for p in _refined([every[i] for i in top], sum(pc.tensions_g), ts_cap_g)
            if len(p) <= max_points]
    every += fine
    score, hit, mean_err, closer = _joined(cols, _scores(pc, fine, *args))
    need = np.array([sure(len(p)) if callable(sure) else sure for p in every])
    trusted = closer >= need
    score = np.where(trusted, score, -np.inf)
    k = int(np.argmax(score))
    if hit[k] >= 0.2 and trusted[k]:
        return every[k]
    k = int(np.argmin(np.where(trusted, mean_err, np.inf)))
    ok = bool(trusted[k]) and mean_err[k] < abs(error_now_deg) - 0.5 * tolerance_deg
    return every[k] if ok else None


#: Single T_s set-points around the feed-forward's (``feed_forward_candidates``), as fractions
#: of the normal force ``T_s + T_l`` at the feed-forward's end.
_AROUND_FF = (-0.14, -0.09, -0.055, -0.03, -0.012, 0.012, 0.03, 0.055, 0.09, 0.14)


def feed_forward_candidates(ff: Path, tl_g: float, ts_now_g: float, ts_cap_g: float, *,
                            detours: bool = True) -> list[Path]:
    """The alternatives :func:`scored_feed_forward` weighs against the feed-forward ``ff``:
    :func:`candidate_paths` from the present state (``ts_now_g`` at ``tl_g``) and single T_s
    set-points around the feed-forward's last one (inside ``[T_l, cap]``)."""
    ts_ff = float(ff[-1][1])
    scale = ts_ff + tl_g
    out = candidate_paths(tl_g, ts_now_g, ts_cap_g, detours=detours)
    seen = set(out)
    for d in _AROUND_FF:
        p: Path = ((float(tl_g), float(min(max(ts_ff + d * scale, tl_g), ts_cap_g))),)
        if p not in seen and p[0][1] != ts_now_g:
            seen.add(p)
            out.append(p)
    return out


def scored_feed_forward(pc: ParticleChain, ff: Path, paths: Sequence[Path], unit_index: int,
                        theta_deg: float, tolerance_deg: float, error_now_deg: float, *,
                        margin: float = 0.1, detour_cost: float = 0.15,
                        ts_cap_g: float = math.inf, n_sample: int = 24,
                        sure: float | Callable[[int], float] = 0.8, cross_cost: float = 0.0
                        ) -> Path:
    """The feed-forward ``ff`` (a tension path from the present state), or the path the
    particles prefer to it.

    :func:`best_path` chooses among ``ff`` and ``paths``; its choice replaces ``ff`` only
    where, on one sample of the particles, it is more likely to land within ``tolerance_deg``
    by ``margin`` (the score of :func:`best_path`: probability of a hit minus ``detour_cost``
    per extra set-point), or, where neither is likely to hit (< 0.2), its expected |error| is
    lower by ``tolerance_deg`` (``cross_cost``: as in :func:`best_path`). The map's
    feed-forward stands unless the readings so far say it lands worse.
    """
    ff = tuple((float(tl), float(ts)) for tl, ts in ff)
    best = best_path(pc, [ff, *paths], unit_index, theta_deg, tolerance_deg, error_now_deg,
                     detour_cost=detour_cost, ts_cap_g=ts_cap_g, n_sample=n_sample, sure=sure,
                     cross_cost=cross_cost)
    if best is None or tuple(best) == ff:
        return ff
    score, hit, mean_err, _ = _scores(pc, [ff, best], unit_index, theta_deg, tolerance_deg,
                                      error_now_deg, detour_cost, n_sample, cross_cost)
    likelier = score[1] >= score[0] + margin
    nearer = hit.max() < 0.2 and mean_err[1] < mean_err[0] - tolerance_deg
    return best if likelier or nearer else ff


def chain_cost(theta_deg: np.ndarray, target_deg: np.ndarray) -> np.ndarray:
    """Sum of squared errors of the cumulative angles (proximal to each unit) [deg^2].

    ``theta_deg`` (..., n) distal first, like ``target_deg`` (n,): a unit's direction is the sum
    of the angles from the proximal end to it, so an error of a proximal unit counts for
    every unit distal to it (as the positions it moves do).
    """
    err = np.asarray(theta_deg, float) - np.asarray(target_deg, float)
    cum = np.cumsum(err[..., ::-1], axis=-1)
    return np.sum(cum * cum, axis=-1)


def best_chain_path(pc: ParticleChain, paths: Sequence[Path], target_deg: np.ndarray,
                    cost_now: float, *, detour_cost: float = 0.02, n_sample: int = 24,
                    gain: float = 0.5, confidence: float = 0.7) -> Path | None:
    """The path of least expected :func:`chain_cost` toward every unit's target (``target_deg``,
    distal first), or None unless it is below ``gain`` times the present cost ``cost_now`` and
    lowers the cost for at least ``confidence`` of the particles' weight.

    ``detour_cost`` [deg^2] per extra set-point keeps single T_s commands unless a detour
    is worth it.
    """
    if not paths:
        return None
    idx, w = pc.sample(n_sample)
    each = chain_cost(pc.predict(paths, idx), target_deg)  # (K, S)
    cost = each @ w + detour_cost * np.array([len(p) - 1 for p in paths])
    k = int(np.argmin(cost))
    sure = float((each[k] < cost_now) @ w)
    return paths[k] if cost[k] < gain * cost_now and sure >= confidence else None
