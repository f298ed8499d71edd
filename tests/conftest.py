"""Shared fixtures."""

import importlib.util

import pytest

from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from robot_doubles import double_sweeps


@pytest.fixture(scope="session")
def hmap2():
    """The hysteresis map of the 2-unit friction double's sweeps."""
    return hysteresis_map_from_sweeps(double_sweeps(2))


@pytest.fixture(scope="session")
def hmap1():
    """The hysteresis map of the 1-unit friction double's sweeps."""
    return hysteresis_map_from_sweeps(double_sweeps(1))


SECTION_LEVELS_G = (100.0, 200.0, 300.0, 500.0, 700.0, 1000.0)


def _sections_robot(n_sections):
    """Sections of three paper units, distal first; a proximal section's levels reach the loads
    of the tendons passing through it (+500 g per section, up to 1000 (j + 1) g)."""
    from bendmap.robot import RobotDescription, Section

    extra = (1500.0, 2000.0, 2500.0, 3000.0)
    return RobotDescription(tuple(
        Section(3, tl_levels_g=SECTION_LEVELS_G + extra[:2 * j],
                hole_radius_mm=8.5 if j == 0 else 8.37) for j in range(n_sections)))


_SWEEPS = {}


def _sections_sweeps(desc, step_g, record_every_g):
    """Noise-free twin sweeps of ``desc`` (mu = 0.15, no scatter), simulated once per session."""
    from bendmap.twin.noise import NOISE_FREE
    from bendmap.twin.propagation import PropagationParams
    from bendmap.twin.section_sweeps import section_sweeps_from_twin

    key = (repr(desc), step_g, record_every_g)
    if key not in _SWEEPS:
        _SWEEPS[key] = section_sweeps_from_twin(
            desc, propagation=PropagationParams(mu=0.15, mu_sd=0.0), noise=NOISE_FREE,
            step_g=step_g, record_every_g=record_every_g)
    return _SWEEPS[key]


def _sections_map(desc, step_g, record_every_g):
    """The composed map of ``desc`` from noise-free twin sweeps (mu = 0.15, no scatter)."""
    from bendmap.statics.sections import sections_map_from_sweeps

    return sections_map_from_sweeps(_sections_sweeps(desc, step_g, record_every_g),
                                    desc.hole_radius_mm)


@pytest.fixture(scope="session")
def sections2():
    """``(robot, map)``: two sections of three units and its composed map (noise-free sweeps),
    shared by the multi-section statics and validation tests."""
    desc = _sections_robot(2)
    return desc, _sections_map(desc, 2.0, 6.0)


@pytest.fixture(scope="session")
def sections2_page(sections2, tmp_path_factory):
    """The explorer page of :func:`sections2`'s map (``bendmap explore``), written once."""
    from bendmap.export.explorer import write_explorer

    return write_explorer(sections2[1], tmp_path_factory.mktemp("explore") / "explore.html")


@pytest.fixture(scope="session")
def sections2_release(sections2):
    """``(robot, SectionsRelease)``: :func:`sections2` with the releasing branches of the same
    sweeps."""
    from bendmap.statics.section_release import sections_release_from_sweeps

    desc, smap = sections2
    return desc, sections_release_from_sweeps(_sections_sweeps(desc, 2.0, 6.0), smap)


@pytest.fixture(scope="session")
def sections3():
    """``(robot, map)``: three sections of three units, a small fast map (coarse sweeps)."""
    desc = _sections_robot(3)
    return desc, _sections_map(desc, 5.0, 30.0)


@pytest.fixture(scope="session")
def sections4():
    """``(robot, map)``: four sections of three units (the 12-unit robot), a small fast map."""
    desc = _sections_robot(4)
    return desc, _sections_map(desc, 5.0, 30.0)


#: The kernels a machine can run (``BENDMAP_KERNEL``): numpy always, numba where installed.
KERNELS = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") else [])


@pytest.fixture(params=KERNELS)
def kernel(request, monkeypatch):
    """Each kernel in turn (``BENDMAP_KERNEL`` set for the test); a module that runs every test
    on both says ``pytestmark = pytest.mark.usefixtures("kernel")``."""
    monkeypatch.setenv("BENDMAP_KERNEL", request.param)
    return request.param
