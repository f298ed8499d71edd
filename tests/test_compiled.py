"""The kernel switch (bendmap._compiled): BENDMAP_KERNEL's values and errors, and the layering
it exists for (the hysteresis package asks it, not the twin)."""

import importlib.util
import sys

import pytest

from bendmap import _compiled
from bendmap.errors import DataError, MissingDependencyError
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


@pytest.fixture
def fresh_switch():
    _compiled._numba_installed.cache_clear()
    _compiled._require_numba.cache_clear()
    yield
    _compiled._numba_installed.cache_clear()
    _compiled._require_numba.cache_clear()


def test_a_missing_numba_falls_back_or_says_how_to_install_it(monkeypatch, fresh_switch):
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba -> ModuleNotFoundError
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None)
    monkeypatch.setenv("BENDMAP_KERNEL", "auto")
    assert _compiled.backend() == "numpy"
    monkeypatch.setenv("BENDMAP_KERNEL", "numba")
    with pytest.raises(MissingDependencyError,
                       match=r"'numba' is not installed; install it with: python3 -m pip "
                             r"install 'bendmap\[fast\]'"):
        _compiled.backend()


def test_a_broken_numba_warns_and_falls_back_or_says_so(monkeypatch, tmp_path, fresh_switch):
    """Installed but not importable (here: built for another numpy): ``auto`` warns once and
    runs numpy; ``numba`` raises, saying it is broken rather than missing."""
    fake = tmp_path / "numba"
    fake.mkdir()
    (fake / "__init__.py").write_text("raise ImportError('Numba needs NumPy 2.3 or less')\n")
    for name in [m for m in sys.modules if m == "numba" or m.startswith("numba.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("BENDMAP_KERNEL", "auto")
    with pytest.warns(RuntimeWarning, match=r"numba is installed but cannot be imported "
                                            r"\(Numba needs NumPy 2.3 or less\)"):
        assert _compiled.backend() == "numpy"
    monkeypatch.setenv("BENDMAP_KERNEL", "numba")
    with pytest.raises(MissingDependencyError,
                       match=r"'numba' is installed but cannot be imported \(Numba needs NumPy "
                             r"2.3 or less\); reinstall it with: python3 -m pip install "
                             r"--upgrade 'bendmap\[fast\]'"):
        _compiled.backend()
