"""The kernel switch (bendmap._compiled): BENDMAP_KERNEL's values and errors, and the layering
it exists for (the hysteresis package asks it, not the twin)."""

import pytest

from bendmap import _compiled
from bendmap.errors import DataError
from test_architecture import import_graph


def test_the_backend_switch(monkeypatch):
    monkeypatch.setenv("BENDMAP_KERNEL", "numpy")
    assert _compiled.backend() == "numpy"
    monkeypatch.setenv("BENDMAP_KERNEL", " NumPy ")
    assert _compiled.backend() == "numpy"
    monkeypatch.setenv("BENDMAP_KERNEL", "fortran")
    with pytest.raises(DataError, match=r"BENDMAP_KERNEL='fortran': expected one of "
                                        r"auto, numba, numpy"):
        _compiled.backend()
    monkeypatch.setenv("BENDMAP_KERNEL", "auto")
    assert _compiled.backend() == ("numba" if _compiled._numba_installed() else "numpy")


def test_numba_when_asked_for(monkeypatch):
    pytest.importorskip("numba")
    for value in ("numba", "auto", ""):
        monkeypatch.setenv("BENDMAP_KERNEL", value)
        assert _compiled.backend() == "numba"


def test_the_numerical_packages_do_not_reach_into_the_twin_for_it():
    graph = import_graph()
    assert graph["bendmap._compiled"] == {"bendmap.errors"}
    assert "bendmap._compiled" in graph["bendmap.hysteresis.surface"]
    for mod, deps in graph.items():
        if mod.startswith(("bendmap.hysteresis", "bendmap.statics", "bendmap.sweeps")):
            assert not {d for d in deps if d.startswith("bendmap.twin")}, mod
