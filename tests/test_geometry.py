import math

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.geometry import (
    PAPER_UNIT,
    UnitGeometry,
    heading_deg_from_theta,
    insertion_sample_xy_from_theta,
    joint_s_mm_from_depth,
    joint_xy_from_theta,
    n_outside_from_depth,
    sample_xy_from_theta,
)


def scalar_chain(theta_distal_first, height, base=(0.0, 0.0)):
    """Reference: walk the chain from the proximal joint, one unit at a time."""
    x, y = base
    heading = 0.0
    joints, samples = [], []
    for theta in reversed(list(theta_distal_first)):
        heading += math.radians(theta)
        joints.append((x, y))
        samples.append([(x + f * height * math.cos(heading), y + f * height * math.sin(heading))
                        for f in (0.25, 0.5, 0.75, 1.0)])
        x += height * math.cos(heading)
        y += height * math.sin(heading)
    joints.append((x, y))
    return np.array(joints[::-1]), np.array(samples[::-1])


def test_paper_unit_defaults():
    u = UnitGeometry()
    assert (u.diameter_mm, u.height_mm, u.neck_mm, u.ball_radius_mm) == (20.0, 17.5, 2.4, 7.8)
    assert (u.max_bend_deg, u.friction, u.rod_diameter_mm, u.rod_clearance_mm) == (19.1, 0.28, 0.89, 0.31)
    assert PAPER_UNIT == u


@pytest.mark.parametrize("kwargs, match", [
    ({"height_mm": 0}, r"height_mm must be > 0"),
    ({"diameter_mm": float("nan")}, r"diameter_mm must be a finite number"),
    ({"max_bend_deg": 95}, r"max_bend_deg must be in \(0, 90\)"),
    ({"friction": -0.1}, r"friction must be in \[0, 1\]"),
    ({"rod_clearance_mm": -1}, r"rod_clearance_mm must be >= 0"),
    ({"ball_radius_mm": 10}, r"ball_radius_mm must be < diameter_mm / 2"),
    ({"rod_diameter_mm": 9.9}, r"rod_diameter_mm \+ rod_clearance_mm must be <"),
    ({"neck_mm": "2"}, r"neck_mm must be a finite number"),
])
def test_geometry_validation(kwargs, match):
    with pytest.raises(DataError, match=match):
        UnitGeometry(**kwargs)


def test_geometry_is_frozen():
    with pytest.raises(AttributeError, match="cannot assign to field 'height_mm'"):
        PAPER_UNIT.height_mm = 1.0  # type: ignore[misc]


def test_vectorised_kinematics_equals_scalar_reference():
    rng = np.random.default_rng(1)
    theta = rng.uniform(-19.1, 19.1, size=(7, 5, 3))
    joints = joint_xy_from_theta(theta, base_xy_mm=(-3.0, 1.0))
    samples = sample_xy_from_theta(theta, base_xy_mm=(-3.0, 1.0))
    assert joints.shape == (7, 5, 4, 2) and samples.shape == (7, 5, 3, 4, 2)
    for idx in np.ndindex(7, 5):
        ref_j, ref_s = scalar_chain(theta[idx], 17.5, base=(-3.0, 1.0))
        np.testing.assert_allclose(joints[idx], ref_j, atol=1e-12)
        np.testing.assert_allclose(samples[idx], ref_s, atol=1e-12)


def test_heading_sums_from_proximal():
    np.testing.assert_allclose(heading_deg_from_theta([1.0, 2.0, 4.0]), [7.0, 6.0, 4.0])


def test_straight_chain_and_quarter_turns():
    s = sample_xy_from_theta([0.0, 0.0], unit=UnitGeometry(height_mm=4.0, diameter_mm=20))
    np.testing.assert_allclose(s[1, :, 0], [1, 2, 3, 4])  # proximal unit first 4 mm
    np.testing.assert_allclose(s[0, :, 0], [5, 6, 7, 8])
    # one 90 deg joint is beyond the paper's stop, but kinematics has no stop
    tip = joint_xy_from_theta([45.0, 45.0])[0]
    np.testing.assert_allclose(tip, [17.5 / math.sqrt(2), 17.5 + 17.5 / math.sqrt(2)], atol=1e-12)


def test_insertion_depth_and_inside_joints():
    np.testing.assert_allclose(joint_s_mm_from_depth(21.875, 3), [4.375, -13.125, -30.625])
    assert [n_outside_from_depth(k * 4.375, 3) for k in (3, 4, 7, 8, 12)] == [0, 1, 1, 2, 3]
    pts = insertion_sample_xy_from_theta([10.0, 0.0, 0.0], 17.5)
    np.testing.assert_allclose(pts[2, :, 1], 0.0)  # proximal, middle inside: on the x axis
    np.testing.assert_allclose(pts[1, 3], [0.0, 0.0], atol=1e-12)  # middle top at the origin
    np.testing.assert_allclose(pts[0, 3], [17.5 * math.cos(math.radians(10)),
                                           17.5 * math.sin(math.radians(10))])
    with pytest.raises(DataError, match=r"units 1, 2 .* inside the channel and cannot bend"):
        insertion_sample_xy_from_theta([10.0, 1.0, 0.0], 17.5)


def test_theta_validation():
    with pytest.raises(DataError, match="must be finite"):
        sample_xy_from_theta([np.nan, 0.0])
    with pytest.raises(DataError, match="got a scalar"):
        sample_xy_from_theta(3.0)
