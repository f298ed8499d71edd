import importlib
import os
import subprocess
import sys

import bendmap


def test_every_public_name_resolves_to_its_module():
    for name in bendmap.__all__:
        if name == "__version__":
            continue
        obj = getattr(bendmap, name)
        module = importlib.import_module(bendmap._EXPORTS[name])
        assert getattr(module, name) is obj
        assert name in getattr(module, "__all__", [name]), f"{name} missing from its module's __all__"


def test_unknown_name_raises_attribute_error():
    import pytest

    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        bendmap.nope  # noqa: B018


def test_import_is_light():
    code = "import sys, bendmap; print('matplotlib' in sys.modules, 'serial' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": os.path.dirname(bendmap.__path__[0])})
    assert out.stdout.split() == ["False", "False"]
