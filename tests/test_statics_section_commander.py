"""The history-aware multi-section commander (bendmap.statics.section_commander), on the
two-section map of noise-free twin sweeps (conftest) and on the same noise-free twin."""

from __future__ import annotations

import numpy as np
import pytest

from bendmap.errors import DataError, InfeasibleError
from bendmap.statics.section_commander import (
    SectionsState,
    bends_from_theta,
    command_from_state,
)
from bendmap.statics.section_release import theta_after_ramp

TL_G = 400.0

#: The lower target after 30, 25 deg. On the re-calibrated twin (break-loose ratio 1.3) the
#: map's s2 bend jumps from 11.2 to 16.5 deg at s1 = 20 deg, T_l = 400 g, where s2's distal
#: unit breaks loose (0 -> 4.4 deg; the noise-free twin's s2 distal unit too stays at 0 up to
#: there on a 1 g ramp), so the earlier 20, 15 deg has no T_s on the bending branches and
#: the plain inverse refuses it. 20, 16 deg is on them, with the same friction-held premise.
LOWER_DEG = (20.0, 16.0)


@pytest.fixture(scope="module")
def bent(sections2_release):
    """The command to 30, 25 deg from rest, and the release target after it."""
    _, rel = sections2_release
    return command_from_state(rel, SectionsState.relaxed(rel), [30.0, 25.0], TL_G)


def _after(rel, state, ts):
    """Section bends the map predicts after ramping from ``state`` to ``ts`` at TL_G."""
    theta = theta_after_ramp(rel, np.asarray(state.tl_g), np.asarray(state.ts_g),
                             np.asarray(state.theta_deg), np.full((1, len(ts)), TL_G),
                             np.asarray(ts, float)[None], 8)
    return bends_from_theta(rel, theta[0])


def test_from_rest_the_command_is_the_bending_branch(sections2_release, bent):
    _, rel = sections2_release
    np.testing.assert_allclose(bent.section_bend_deg, [30.0, 25.0], atol=0.25)
    np.testing.assert_allclose(bends_from_theta(rel, np.asarray(bent.theta_deg)),
                               bent.section_bend_deg, atol=1e-9)
    # the composed inverse from rest gives (nearly) the same T_s: the same branch
    ts_inv = rel.smap.ts_from_section_bend([30.0, 25.0], [TL_G, TL_G])
    np.testing.assert_allclose(bent.ts_g, ts_inv, rtol=0.05)


def test_a_lower_target_is_reached_where_the_plain_inverse_is_held_by_friction(
        sections2_release, bent):
    _, rel = sections2_release
    target = np.array(LOWER_DEG)
    ts_inv = rel.smap.ts_from_section_bend(target, [TL_G, TL_G])
    held = _after(rel, bent.state(), ts_inv)
    assert np.all(held > target + 5.0)  # the joints stay near 30 / 25 deg
    cmd = command_from_state(rel, bent.state(), target, TL_G)
    assert cmd.route in ("stay", "relax_first")
    assert np.max(np.abs(np.asarray(cmd.section_bend_deg) - target)) < 0.5
    if cmd.route == "stay":  # released on the releasing branch: a lower T_s than the inverse's
        np.testing.assert_allclose(_after(rel, bent.state(), cmd.ts_g), cmd.section_bend_deg,
                                   atol=1e-9)
        assert cmd.ts_g[0] < ts_inv[0]


def test_on_the_twin_the_commander_lands_closer_than_the_plain_inverse(sections2_release,
                                                                         bent):
    from bendmap.twin.noise import NOISE_FREE
    from bendmap.twin.propagation import PropagationParams
    from bendmap.twin.section_robot import MultiSectionTwin

    desc, rel = sections2_release
    target = np.array(LOWER_DEG)
    cmd = command_from_state(rel, bent.state(), target, TL_G)
    ts_inv = rel.smap.ts_from_section_bend(target, [TL_G, TL_G])
    errors = {}
    for name in ("commander", "inverse"):
        twin = MultiSectionTwin(desc, propagation=PropagationParams(mu=0.15, mu_sd=0.0),
                                noise=NOISE_FREE, seed=0)
        twin.apply([TL_G, TL_G], list(bent.ts_g))
        if name == "inverse":
            twin.apply([TL_G, TL_G], list(ts_inv))
        else:
            if cmd.route == "relax_first":
                twin.apply([TL_G, TL_G], [TL_G, TL_G])
            twin.apply(list(cmd.tl_g), list(cmd.ts_g))
        errors[name] = float(np.mean(np.abs(np.asarray(twin.section_bend_deg()) - target)))
    assert errors["inverse"] > 5.0
    assert errors["commander"] < 0.5 * errors["inverse"]


def test_bad_input_and_unreachable_targets(sections2_release):
    _, rel = sections2_release
    rest = SectionsState.relaxed(rel)
    with pytest.raises(DataError, match=r"section_bend_deg \[20.0\]: give 2 finite bends"):
        command_from_state(rel, rest, [20.0], TL_G)
    with pytest.raises(DataError, match=r"state of 1 sections and 6 joints; the map has 2"):
        command_from_state(rel, SectionsState((TL_G,), (TL_G,), (0.0,) * 6), [20.0, 15.0],
                           TL_G)
    with pytest.raises(DataError, match=r"tl_g \[7000.0, 7000.0\] must be in 0..6000 g"):
        command_from_state(rel, rest, [20.0, 15.0], 7000.0)
    with pytest.raises(DataError, match=r"SectionsState: 2 T_l and 1 T_s values"):
        SectionsState((TL_G, TL_G), (TL_G,), (0.0,) * 6)
    with pytest.raises(InfeasibleError, match=r"no route lands within 1 deg of section bends "
                                              r"\[59.0, 59.0\]") as info:
        command_from_state(rel, rest, [59.0, 59.0], TL_G)
    best = info.value.closest  # the best route, commandable (the validation's closest=True)
    assert len(best["ts_g"]) == 2 and best["tl_g"] == [TL_G, TL_G]
    assert best["route"] in ("stay", "relax_first") and best["max_error_deg"] > 1.0
    predicted = _after(rel, rest, best["ts_g"])  # from rest both routes start straight
    assert np.max(np.abs(predicted - 59.0)) == pytest.approx(best["max_error_deg"], abs=1e-6)
