import numpy as np

from bendmap.planning.sections_verify import twin_joints


def test_twin_joints_copies_share_the_verification_twins_tendon_friction(sections2_release):
    """A batch of the verification twin is that twin repeated (one friction draw), and a
    different seed draws another twin."""
    desc, _ = sections2_release
    one = twin_joints(desc, seed=3)
    many = twin_joints(desc, seed=3, batch=5)
    assert many.batch == 5 and many.mu.shape[0] == 5
    assert np.array_equal(many.mu, np.repeat(one.mu, 5, axis=0))
    assert not np.array_equal(twin_joints(desc, seed=4).mu, one.mu)
    for a, b in zip(one.jsets, many.jsets, strict=True):
        assert np.array_equal(np.tile(a.fric_mm, 5), b.fric_mm)
        assert np.array_equal(np.tile(a.rod_k, 5), b.rod_k)
