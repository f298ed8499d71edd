"""Acquisition: device interfaces (:mod:`.protocols`) and the readings they return
(:mod:`.samples`), drivers, bending angles from poses (:mod:`.angles`) and their calibration
(:mod:`.angle_calibration`), simulated devices, the benches built from
a configuration (real: :mod:`.lab`; simulated, the plan and the device listing: :mod:`.build`),
the experiment runner, its crash-safe recorder and resuming an interrupted file (:mod:`.resume`).

Importing this package touches no hardware and imports no optional extra; each driver imports
its vendor library (``bendmap[aurora]``, ``bendmap[serial]``) only when it is opened. The
drivers live in their modules: :mod:`~bendmap.hardware.aurora`, :mod:`~bendmap.hardware.netft`,
:mod:`~bendmap.hardware.force_gauge`, :mod:`~bendmap.hardware.grbl`; the simulated devices in
:mod:`~bendmap.hardware.sim`, the simulated bench of them in :mod:`~bendmap.hardware.sim_bench`.
See ``docs/acquisition.md``.
"""

from __future__ import annotations

from bendmap.hardware.angle_calibration import (
    AngleCalibration,
    calibration_from_frames,
    load_calibration,
    save_calibration,
)
from bendmap.hardware.angles import AngleReading, theta_from_frame
from bendmap.hardware.bench import Bench
from bendmap.hardware.config import BenchConfig, load_config
from bendmap.hardware.protocols import TendonActuator, TensionSensor, TlSource, Tracker
from bendmap.hardware.recorder import AcquisitionPlan, PlannedSweep, SweepRecorder
from bendmap.hardware.resume import resume_state
from bendmap.hardware.runner import ExperimentRunner, ProgressEvent, RunReport
from bendmap.hardware.safety import AcquisitionFault, FaultReport, RunSettings
from bendmap.hardware.samples import (
    ActuatorStatus,
    ForceCalibration,
    SensorPose,
    TensionSample,
    TrackerFrame,
)
from bendmap.hardware.tension import TensionLoop

__all__ = [
    "AcquisitionFault",
    "ActuatorStatus",
    "AngleCalibration",
    "AngleReading",
    "Bench",
    "BenchConfig",
    "ExperimentRunner",
    "FaultReport",
    "ForceCalibration",
    "AcquisitionPlan",
    "PlannedSweep",
    "ProgressEvent",
    "RunReport",
    "RunSettings",
    "SensorPose",
    "SweepRecorder",
    "TendonActuator",
    "TensionLoop",
    "TensionSample",
    "TensionSensor",
    "TlSource",
    "Tracker",
    "TrackerFrame",
    "calibration_from_frames",
    "load_calibration",
    "load_config",
    "resume_state",
    "save_calibration",
    "theta_from_frame",
]
