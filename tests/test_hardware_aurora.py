import sys
import types

import numpy as np
import pytest

from bendmap.errors import DeviceError, MissingDependencyError
from bendmap.hardware.aurora import AuroraTracker


class FakeNDITracker:
    """The boundary of scikit-surgerynditracker: NDITracker(settings) and its methods."""

    instances = []

    def __init__(self, settings):
        self.settings = dict(settings)
        self.calls = ["__init__"]
        self.handles = [10, 11, 12]
        self.frame = 1000
        self.missing = set()
        FakeNDITracker.instances.append(self)

    def get_tool_descriptions(self):
        self.calls.append("get_tool_descriptions")
        return list(self.handles), [0, 1, 2]

    def start_tracking(self):
        self.calls.append("start_tracking")

    def stop_tracking(self):
        self.calls.append("stop_tracking")

    def close(self):
        self.calls.append("close")

    def get_frame(self):
        self.calls.append("get_frame")
        self.frame += 1
        tracking, quality = [], []
        for k, h in enumerate(self.handles):
            if h in self.missing:
                tracking.append(np.full((1, 7), np.nan))
                quality.append(np.nan)
            else:
                tracking.append(np.array([[1.0, 0.0, 0.0, 0.0, 10.0 * k, 1.0, 2.0]]))
                quality.append(0.1 * (k + 1))
        n = len(self.handles)
        return list(self.handles), [123.0] * n, [self.frame] * n, tracking, quality


@pytest.fixture
def vendor(monkeypatch):
    FakeNDITracker.instances.clear()
    pkg = types.ModuleType("sksurgerynditracker")
    mod = types.ModuleType("sksurgerynditracker.nditracker")
    mod.NDITracker = FakeNDITracker
    pkg.nditracker = mod
    monkeypatch.setitem(sys.modules, "sksurgerynditracker", pkg)
    monkeypatch.setitem(sys.modules, "sksurgerynditracker.nditracker", mod)
    return FakeNDITracker


SENSORS = {"distal": 10, "proximal": 11, "base": 12}


def test_settings_start_frames_stop(vendor):
    with AuroraTracker(SENSORS, serial_port="/dev/ttyUSB0", clock=lambda: 7.0) as t:
        dev = vendor.instances[0]
        assert dev.settings == {"tracker type": "aurora", "serial port": "/dev/ttyUSB0",
                                "ports to probe": 20, "use quaternions": True,
                                "smoothing buffer": 1}
        f = t.read_frame()
    assert dev.calls == ["__init__", "get_tool_descriptions", "start_tracking", "get_frame",
                         "stop_tracking", "close"]
    assert f.frame_number == 1001 and f.host_time_s == 7.0
    assert f.pose("proximal").position_mm == (10.0, 1.0, 2.0)
    assert f.pose("base").quality == pytest.approx(0.3)
    assert f.missing == ()


def test_missing_tool_is_reported_missing_not_zero(vendor):
    with AuroraTracker(SENSORS) as t:
        vendor.instances[0].missing = {11}
        f = t.read_frame()
    p = f.pose("proximal")
    assert p.missing and p.quat_wxyz is None and p.position_mm is None
    assert f.missing == ("proximal",)
    assert vendor.instances[0].settings["serial port"] == -1  # probe when no port is given


def test_unconnected_sensor_fails_open_and_closes(vendor):
    t = AuroraTracker({"distal": 10, "middle": 15})
    with pytest.raises(DeviceError, match=r"not connected: middle \(port handle 15\); connected "
                                          r"port handles: 10, 11, 12"):
        t.open()
    assert vendor.instances[0].calls[-1] == "close"


def test_connect_failure_is_device_error(monkeypatch, vendor):
    def boom(settings):
        raise OSError("Could not find any NDI device")
    with pytest.raises(DeviceError, match="cannot connect: Could not find any NDI device"):
        AuroraTracker(SENSORS, vendor_factory=boom).open()


def test_missing_vendor_library_gives_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "sksurgerynditracker", None)
    monkeypatch.setitem(sys.modules, "sksurgerynditracker.nditracker", None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'bendmap\[aurora\]'"):
        AuroraTracker(SENSORS).open()


def test_constructor_does_not_touch_hardware(vendor):
    AuroraTracker(SENSORS)
    assert vendor.instances == []
    with pytest.raises(DeviceError, match="not open"):
        AuroraTracker(SENSORS).read_frame()
