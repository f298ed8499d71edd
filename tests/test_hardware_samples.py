"""Tests of the device readings and the force calibration (``bendmap.hardware.samples``)."""

import math

import pytest

from bendmap.errors import DataError
from bendmap.hardware.samples import (
    GF_PER_UNIT,
    ActuatorStatus,
    ForceCalibration,
    SensorPose,
    TrackerFrame,
)


def test_a_present_pose_is_normalised_and_a_missing_one_carries_no_values():
    p = SensorPose("distal", (1.0005, 0.0, 0.0, 0.0), (1, 2, 3))
    assert p.quat_wxyz == (1.0, 0.0, 0.0, 0.0)
    assert p.position_mm == (1.0, 2.0, 3.0) and not p.missing
    m = SensorPose.missing_pose("base")
    assert m.missing and m.position_mm is None and math.isnan(m.quality)


@pytest.mark.parametrize(("quat", "pos", "match"), [
    ((1.0, 0.0, 0.0, 0.0), None, "must both be given or both be missing"),
    ((1.0, 0.0, 0.0), (0.0, 0.0, 0.0), "quaternion needs 4 values and position 3, got 3 and 3"),
    ((1.0, 0.0, 0.0, 0.0), (0.0, math.nan, 0.0), "a present pose must be finite"),
    ((0.9, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), "quaternion norm 0.900000 is not 1"),
])
def test_bad_poses_are_refused(quat, pos, match):
    with pytest.raises(DataError, match=match):
        SensorPose("distal", quat, pos)


def test_a_frame_finds_its_poses_by_name_and_lists_the_missing():
    f = TrackerFrame(host_time_s=1.0, frame_number=7, poses=(
        SensorPose("base", (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), SensorPose.missing_pose("distal")))
    assert f.pose("base").position_mm == (0.0, 0.0, 0.0)
    assert f.missing == ("distal",)
    with pytest.raises(DataError, match="no sensor 'tip' in tracker frame; sensors: base, distal"):
        f.pose("tip")


def test_actuator_states():
    assert ActuatorStatus(0.0, "Idle", 1.0, 0).idle
    st = ActuatorStatus(0.0, "Alarm:1", 1.0, 0)
    assert st.alarm and not st.idle


def test_force_calibration_scales_signs_and_tares():
    cal = ForceCalibration(counts_per_unit=2.0, unit="kgf", sign=-1.0, tare_g=100.0)
    assert cal.untared_g(-1.0) == pytest.approx(500.0)
    assert cal.ts_g(-1.0) == pytest.approx(400.0)
    assert GF_PER_UNIT["N"] == pytest.approx(101.97, abs=0.01)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"counts_per_unit": 0.0}, "counts_per_unit must be a positive number, got 0.0"),
    ({"unit": "oz"}, "unknown force unit 'oz'; valid: gf, g, kgf, N, lbf"),
    ({"sign": 2.0}, "sign must be \\+1 or -1, got 2.0"),
    ({"tare_g": math.inf}, "tare_g must be finite, got inf"),
])
def test_bad_force_calibrations_are_refused(kwargs, match):
    with pytest.raises(DataError, match=match):
        ForceCalibration(**kwargs)
