"""Calibration sweeps of a multi-section robot on the twin: per section, and the coupling.

Two experiments, run together as one batch of simulated robots (``docs/multisection.md``):

- ``section``: the paper's procedure on section ``j`` alone, for each of its T_l levels: the
  sections proximal to it held straight (a rigid sleeve over them, as the paper's base unit
  is held in its apparatus), the tendons of the sections distal to it slack; T_s rises slowly
  from T_l until every unit of the section is at the stop (plus an overtravel), then falls back.
  These rows make the section's own statics map, the paper's three-unit maps.
- ``coupling``: the whole robot, every section at ``T_s = T_l = coupling_bias_g`` but one,
  driven the same way at each of ``coupling_tl_g``; every unit is recorded. Its rows fit the
  tension propagation of the composed map (:mod:`bendmap.statics.sections`).

Samples are taken every ``record_every_g`` of T_s travel through the twin's sensor models.
T_s moves in increments of ``step_g``; with ``refine_g`` an increment in which a joint of a
robot slips is redone for that robot in sub-increments of at most ``refine_g``, as
:func:`bendmap.twin.multisection.move_sections` does, so that its slips break within
``refine_g`` of their thresholds (``docs/multisection.md``, "The twin's increments").
"""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np

from bendmap.errors import DataError
from bendmap.naming import unit_names
from bendmap.robot import RobotDescription
from bendmap.sweeps.columns import sweeps_from_columns
from bendmap.sweeps.table import Sweeps
from bendmap.twin.generate import REFERENCE_SEED
from bendmap.twin.multisection import (
    SectionJoints,
    SectionState,
    check_refine_g,
    joints_from_description,
    move_sections,
    relaxed_state,
    step_sections,
)
from bendmap.twin.noise import DEFAULT_NOISE, NoiseModel, force_readings_g, theta_readings_deg
from bendmap.twin.params import TwinParams
from bendmap.twin.propagation import PropagationParams

__all__ = ["COUPLING_TL_G", "COUPLING_BIAS_G", "section_sweeps_from_twin"]

#: T_l levels of the driven section in the coupling experiment [gf].
COUPLING_TL_G: tuple[float, ...] = (200.0, 500.0)
#: Tension of both tendons of every other section in the coupling experiment [gf].
COUPLING_BIAS_G = 200.0


def _plan(desc: RobotDescription, coupling_tl_g: tuple[float, ...], bias_g: float,
          experiments: tuple[str, ...]) -> list[tuple[str, int, float]]:
    sims = []
    if "section" in experiments:
        sims += [("section", j, float(tl)) for j, s in enumerate(desc.sections)
                 for tl in s.tl_levels_g]
    if "coupling" in experiments and desc.n_sections > 1:
        sims += [("coupling", j, float(tl)) for j in range(desc.n_sections) for tl in coupling_tl_g]
    if not sims:
        raise DataError("section_sweeps_from_twin: nothing to simulate (experiments "
                        f"{', '.join(experiments) or 'none'}; coupling needs 2+ sections)")
    return sims


def _joints_of_rows(joints: SectionJoints, rows: np.ndarray) -> SectionJoints:
    """The joints of the robots ``rows`` of a batch (their scatter and ``mu`` kept)."""
    jsets = []
    for j, js in enumerate(joints.jsets):
        n = joints.layout.units_per_section[j]
        idx = (rows[:, None] * n + np.arange(n)).ravel()
        per_joint = {f.name: getattr(js, f.name)[idx] for f in fields(js)
                     if isinstance(getattr(js, f.name), np.ndarray)}
        jsets.append(replace(js, **per_joint))
    return SectionJoints(joints.layout, tuple(jsets), joints.mu[rows], len(rows))


def _state_of_rows(state: SectionState, rows: np.ndarray) -> SectionState:
    return SectionState(**{k: getattr(state, k)[rows] for k in _STATE_FIELDS})


def _refined_step(joints: SectionJoints, before: SectionState, after: SectionState,
                  clamp: np.ndarray, refine_g: float) -> SectionState:
    """``after`` (one increment from ``before``) with every robot in which a joint slipped
    moved again from ``before`` in sub-increments of at most ``refine_g``."""
    rows = np.flatnonzero(after.slipped.any(1))
    if not len(rows):
        return after
    sub = move_sections(_joints_of_rows(joints, rows), _state_of_rows(before, rows),
                        after.act_g[rows], step_g=refine_g, clamp=clamp[rows])
    out = {k: getattr(after, k).copy() for k in _STATE_FIELDS}
    for k in _STATE_FIELDS:
        out[k][rows] = getattr(sub, k)
    return SectionState(**out)


_STATE_FIELDS = tuple(f.name for f in fields(SectionState))


def section_sweeps_from_twin(desc: RobotDescription, params: TwinParams | None = None, *,
                             propagation: PropagationParams | None = None,
                             noise: NoiseModel = DEFAULT_NOISE, seed: int = REFERENCE_SEED,
                             experiments: tuple[str, ...] = ("section", "coupling"),
                             coupling_tl_g: tuple[float, ...] = COUPLING_TL_G,
                             coupling_bias_g: float = COUPLING_BIAS_G,
                             record_every_g: float = 6.0, step_g: float = 2.0,
                             max_ts_g: float = 12000.0, overtravel_g: float = 30.0,
                             refine_g: float | None = None) -> Sweeps:
    """Simulate both experiments and return one multi-section sweep table.

    Parameters as :func:`bendmap.twin.generate.sweeps_from_twin` (tensions [gf]); ``seed``
    fixes the trial scatter and the sensor noise (the same seed gives the same table).
    ``refine_g`` (default None: every increment of ``step_g`` as it is): an increment in which
    a joint of a robot slips is redone for that robot in sub-increments of at most
    ``refine_g`` [gf] (module docstring); the samples stay every ``record_every_g``.
    """
    if step_g <= 0 or record_every_g < step_g:
        raise DataError(f"need 0 < step_g <= record_every_g, got {step_g!r}, {record_every_g!r}")
    check_refine_g(refine_g, step_g)
    sims = _plan(desc, tuple(coupling_tl_g), float(coupling_bias_g), tuple(experiments))
    rng = np.random.default_rng(seed)
    b, n_sec = len(sims), desc.n_sections
    joints = joints_from_description(desc, params, propagation=propagation, noise=noise, rng=rng,
                                     batch=b)
    lay = joints.layout
    drive = np.array([j for _, j, _ in sims])
    tl = np.array([t for _, _, t in sims])
    coupling = np.array([e == "coupling" for e, _, _ in sims])
    act = np.where(coupling[:, None, None], float(coupling_bias_g), 0.0) * np.ones((b, n_sec, 2))
    act[np.arange(b), drive, :] = tl[:, None]
    jsec = lay.section_of_joint[None, :]
    clamp = ~coupling[:, None] & (jsec > drive[:, None])
    record_j = coupling[:, None] | (jsec == drive[:, None])
    own = jsec == drive[:, None]
    max_deg = np.array([s.unit.max_bend_deg for s in desc.sections])[lay.section_of_joint]
    state = relaxed_state(joints, act, clamp)
    names = np.concatenate([unit_names(k) for k in desc.units_per_section])
    rows: list[dict[str, np.ndarray]] = []
    sample = np.zeros(b, int)

    def record(mask: np.ndarray, direction: str, st: SectionState, travel: np.ndarray) -> None:
        if not mask.any():
            return
        ts_read = force_readings_g(noise, rng, st.act_g[:, :, 1])
        th_read = theta_readings_deg(noise, rng, st.theta_deg)
        bi, ji = np.nonzero(mask[:, None] & record_j)
        si = lay.section_of_joint[ji]
        driven = si == drive[bi]
        rows.append({"sim": bi, "unit": names[ji], "direction": np.full(len(bi), direction),
                     "section": si + 1, "tl_g": st.act_g[bi, si, 0],
                     "ts_g": np.where(driven, ts_read[bi, si], st.act_g[bi, si, 1]),
                     "theta_deg": th_read[bi, ji], "sample": sample[bi],
                     "host_time_s": travel[bi] / 10.0})
        sample[mask] += 1

    phase = np.zeros(b, int)
    past = np.full(b, -1.0)
    travel = np.zeros(b)
    every = max(1, int(round(record_every_g / step_g)))
    record(phase == 0, "bend", state, travel)
    step = 0
    while (phase < 2).any():
        step += 1
        up, down = phase == 0, phase == 1
        ts = act[np.arange(b), drive, 1]
        ts = np.where(up, ts + step_g, np.where(down, np.maximum(ts - step_g, tl), ts))
        act = act.copy()
        act[np.arange(b), drive, 1] = ts
        travel += np.where(phase < 2, step_g, 0.0)
        new = step_sections(joints, state, act, clamp)
        state = new if refine_g is None else _refined_step(joints, state, new, clamp, refine_g)
        at_stop = np.where(own, np.abs(state.theta_deg) >= max_deg - 1e-9, True).all(1)
        past = np.where(up & at_stop, np.maximum(past, 0.0) + step_g, past)
        turn = up & ((past > overtravel_g) | (ts >= max_ts_g))
        finish = down & (ts <= tl)
        tick = step % every == 0
        record(up & (tick | turn), "bend", state, travel)
        record(down & (tick | finish), "release", state, travel)
        phase = np.where(turn, 1, np.where(finish, 2, phase))
    cols = {k: np.concatenate([r[k] for r in rows]) for k in rows[0]}
    order = np.lexsort((cols["sample"], cols["sim"]))
    sim = cols["sim"][order]
    sec = cols["section"][order]
    k = np.asarray(desc.units_per_section)
    return sweeps_from_columns({
        "n_units": k[sec - 1], "unit": cols["unit"][order], "direction": cols["direction"][order],
        "tl_g": cols["tl_g"][order], "ts_g": cols["ts_g"][order],
        "theta_deg": cols["theta_deg"][order], "sweep_id": sim, "sample": cols["sample"][order],
        "host_time_s": cols["host_time_s"][order],
        "device_frame": np.floor(cols["host_time_s"][order] * 40.0).astype(np.int64) + 1000,
        "n_sections": np.full(len(sim), n_sec), "section": sec,
        "experiment": np.where(coupling[sim], "coupling", "section")}, source="twin")
