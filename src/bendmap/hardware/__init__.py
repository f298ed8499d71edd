"""Acquisition: device interfaces, drivers, bending angles from poses, simulated devices, the
experiment runner and its crash-safe recorder.

Importing this package touches no hardware and imports no optional extra; each driver imports
its vendor library (``bendmap[aurora]``, ``bendmap[serial]``) only when it is opened.
See ``docs/acquisition.md``.
"""

from __future__ import annotations

from bendmap.hardware.protocols import (
    ActuatorStatus,
    ForceCalibration,
    SensorPose,
    TendonActuator,
    TensionSample,
    TensionSensor,
    TlSource,
    Tracker,
    TrackerFrame,
)

__all__ = [
    "ActuatorStatus",
    "ForceCalibration",
    "SensorPose",
    "TendonActuator",
    "TensionSample",
    "TensionSensor",
    "TlSource",
    "Tracker",
    "TrackerFrame",
]
