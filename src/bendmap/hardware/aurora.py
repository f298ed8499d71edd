"""NDI Aurora electromagnetic tracker through scikit-surgerynditracker (``bendmap[aurora]``).

The vendor binding is :class:`sksurgerynditracker.nditracker.NDITracker`. It connects in its
constructor, so it is only built in :meth:`AuroraTracker.open`. It is configured with a
settings dict (the vendor's keys, which contain spaces, stay inside this module):
``tracker type = "aurora"``, ``serial port`` (a port name, an index, or -1/None to probe),
``ports to probe``, ``use quaternions = True`` and ``smoothing buffer = 1``. Wired Aurora
tools are found by the library itself; the bench configuration maps each sensor name to its
port handle.

``get_frame()`` returns ``(port_handles, time_stamps, frame_numbers, tracking, quality)``;
with quaternions each tracking entry is a ``1 x 7`` row ``(qw, qx, qy, qz, x, y, z)``
[mm], all NaN (quality NaN) for a tool that is missing or disabled. Such a row becomes a
missing :class:`~bendmap.hardware.samples.SensorPose`, never a pose of zeros. Frames are
time-stamped by the tracker's frame number (60 Hz), as NDI advises; ``host_time_s`` is the
host's monotonic clock.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from bendmap.errors import DataError, DeviceError, require
from bendmap.hardware.protocols import DeviceContext
from bendmap.hardware.samples import SensorPose, TrackerFrame

__all__ = ["AuroraTracker", "aurora_settings"]


def aurora_settings(serial_port: str | int | None, ports_to_probe: int = 20) -> dict[str, Any]:
    """The vendor settings dict for an Aurora on ``serial_port`` (None: probe the ports)."""
    return {
        "tracker type": "aurora",
        "serial port": -1 if serial_port is None else serial_port,
        "ports to probe": int(ports_to_probe),
        "use quaternions": True,
        "smoothing buffer": 1,
    }


class AuroraTracker(DeviceContext):
    """An NDI Aurora with several wired sensors.

    Parameters
    ----------
    sensors : mapping of str -> int
        Sensor name -> Aurora port handle, e.g. ``{"distal": 10, "proximal": 11, "base": 12}``.
    serial_port : str, int or None
        The Aurora's serial port (name or index); None probes ``ports_to_probe`` ports.
    ports_to_probe : int
        How many ports to probe when ``serial_port`` is None.
    vendor_factory : callable, optional
        Builds the vendor tracker from the settings dict; defaults to
        :class:`sksurgerynditracker.nditracker.NDITracker` (imported on :meth:`open`).
    """

    def __init__(self, sensors: Mapping[str, int], *, serial_port: str | int | None = None,
                 ports_to_probe: int = 20, vendor_factory: Callable[[dict[str, Any]], Any] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if not sensors:
            raise DataError("Aurora: at least one sensor (name -> port handle) is needed")
        handles = list(sensors.values())
        if len(set(handles)) != len(handles):
            raise DataError(f"Aurora: port handles must be distinct, got {dict(sensors)!r}")
        self._sensors = {str(k): int(v) for k, v in sensors.items()}
        self.serial_port = serial_port
        self.ports_to_probe = int(ports_to_probe)
        self._factory = vendor_factory
        self._clock = clock
        self._dev: Any = None
        self._last_frame = -1

    @property
    def sensor_names(self) -> tuple[str, ...]:
        """Configured sensor names, in frame order."""
        return tuple(self._sensors)

    def open(self) -> None:
        """Connect (the vendor library initialises the tools), check the handles, start tracking."""
        if self._dev is not None:
            return
        factory = self._factory or require("sksurgerynditracker.nditracker", "aurora").NDITracker
        try:
            dev = factory(aurora_settings(self.serial_port, self.ports_to_probe))
        except (OSError, KeyError, ValueError) as exc:
            where = "a probed port" if self.serial_port is None else self.serial_port
            raise DeviceError(f"Aurora on {where}: cannot connect: {exc}") from None
        try:
            handles, descriptions = dev.get_tool_descriptions()
            found = {int(h) for h in handles}
            absent = {k: v for k, v in self._sensors.items() if v not in found}
            if absent:
                raise DeviceError("Aurora: configured sensor(s) not connected: "
                                  + ", ".join(f"{k} (port handle {v})" for k, v in absent.items())
                                  + "; connected port handles: "
                                  + (", ".join(str(h) for h in sorted(found)) or "none"))
            dev.start_tracking()
        except DeviceError:
            dev.close()
            raise
        except (OSError, ValueError) as exc:
            dev.close()
            raise DeviceError(f"Aurora: cannot start tracking: {exc}") from None
        self._dev = dev

    def close(self) -> None:
        """Stop tracking and disconnect."""
        dev, self._dev = self._dev, None
        if dev is None:
            return
        try:
            dev.stop_tracking()
        except (OSError, ValueError):
            pass
        try:
            dev.close()
        except (OSError, ValueError):
            pass

    def read_frame(self) -> TrackerFrame:
        """One frame; a NaN row of the vendor library becomes a missing pose."""
        if self._dev is None:
            raise DeviceError("Aurora: not open; call open() first")
        try:
            handles, _times, frames, tracking, quality = self._dev.get_frame()
        except (OSError, ValueError) as exc:
            raise DeviceError(f"Aurora: reading a frame failed: {exc}") from None
        host_time = self._clock()
        index = {int(h): i for i, h in enumerate(handles)}
        poses = []
        frame_numbers = []
        for name, handle in self._sensors.items():
            i = index.get(handle)
            if i is None:
                poses.append(SensorPose.missing_pose(name))
                continue
            row = np.asarray(tracking[i], dtype=float).reshape(-1)
            if row.size != 7:
                raise DeviceError(f"Aurora: tracking row of {row.size} values for port handle "
                                  f"{handle}; expected 7 (qw, qx, qy, qz, x, y, z)")
            if frames[i] is not None and math.isfinite(float(frames[i])):
                frame_numbers.append(int(frames[i]))
            if not np.all(np.isfinite(row)):
                poses.append(SensorPose.missing_pose(name))
                continue
            q = float(quality[i])
            poses.append(SensorPose(name=name, quat_wxyz=tuple(row[:4]), position_mm=tuple(row[4:]),
                                    quality=q if math.isfinite(q) else math.nan))
        frame = max(frame_numbers) if frame_numbers else self._last_frame
        self._last_frame = frame
        return TrackerFrame(host_time_s=host_time, frame_number=frame, poses=tuple(poses))
