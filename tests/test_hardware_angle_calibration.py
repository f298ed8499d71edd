import json

import numpy as np
import pytest

from _tracker_poses import UNITS, Bench, calibrate
from bendmap.errors import DataError
from bendmap.hardware.angle_calibration import (
    AngleCalibration,
    calibration_from_frames,
    chain_below,
    load_calibration,
    save_calibration,
)
from bendmap.hardware.angles import theta_from_frame


def test_scale_corrects_a_systematic_gain():
    bench = Bench(seed=4, gain=0.9)  # the tracker sees 90 % of the true rotation
    cal = calibrate(bench)
    assert cal.units["middle"].scale == pytest.approx(1 / 0.9)
    r = theta_from_frame(bench.frame_at([10.0, 5.0, 1.0]), cal)
    np.testing.assert_allclose([r.theta_deg[u] for u in UNITS], [10.0, 5.0, 1.0], atol=1e-9)


def test_calibration_saved_and_reused(tmp_path):
    bench = Bench(seed=7)
    cal = calibrate(bench)
    p = tmp_path / "cal.json"
    save_calibration(p, cal)
    again = load_calibration(p)
    assert again == cal
    f = bench.frame_at([7, 8, 9])
    assert theta_from_frame(f, again).theta_deg == theta_from_frame(f, cal).theta_deg
    data = json.loads(p.read_text())
    data["schema"] = "other/9"
    p.write_text(json.dumps(data))
    with pytest.raises(DataError, match=r"cal.json: not a tracker calibration \(schema 'other/9'"):
        load_calibration(p)
    p.write_text("{")
    with pytest.raises(DataError, match="cal.json, line 1, column 2: not valid JSON"):
        load_calibration(p)


def test_calibration_errors():
    bench = Bench(seed=8)
    straight = [bench.frame_at([0, 0, 0])]
    with pytest.raises(DataError, match="measured only 0.00 deg; is the sensor attached"):
        calibration_from_frames(UNITS, straight, [(19.1, straight)])
    with pytest.raises(DataError, match="sensor 'middle' is missing"):
        calibration_from_frames(UNITS, [bench.frame_at([0, 0, 0], missing=("middle",))],
                                [(19.1, straight)])
    with pytest.raises(DataError, match="known bend angles must be > 0 deg"):
        calibration_from_frames(UNITS, straight, [(-3.0, straight)])
    with pytest.raises(DataError, match="no units"):
        AngleCalibration.from_dict({"schema": "bendmap.tracker_calibration/1", "units": []})


def test_each_unit_is_measured_against_the_sensor_below_it():
    assert chain_below(UNITS, ("distal", "middle", "proximal", "base")) == {
        "distal": "middle", "middle": "proximal", "proximal": "base"}
    assert chain_below(UNITS, UNITS)["proximal"] is None  # no base sensor: the tracker frame
