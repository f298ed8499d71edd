"""Device interfaces of the bench: one :class:`typing.Protocol` per kind of device.

Every device has explicit :meth:`open` / :meth:`close` (nothing talks to hardware in a
constructor) and is a context manager. Every reading is a small frozen sample of
:mod:`bendmap.hardware.samples` that carries both ``host_time_s`` (the host's monotonic clock
when the reading arrived) and the device's own frame or sequence number. Conventions
(quaternions scalar first, positions in mm, tensions in gram-force): ``docs/conventions.md``.

Kinds
-----
- :class:`Tracker`: poses of several sensors (:class:`~bendmap.hardware.samples.TrackerFrame`);
  a sensor the tracker cannot see is reported as missing (``pose.missing``), never as zeros.
- :class:`TensionSensor`: T_s [gf] from a force sensor, with its
  :class:`~bendmap.hardware.samples.ForceCalibration`.
- :class:`TendonActuator`: the linear guide that pulls the T_s tendon, by position; the
  closed loop to a target tension is :class:`bendmap.hardware.tension.TensionLoop`.
- :class:`TlSource`: sets T_l (hanging weights with an operator, or an actuator).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from types import TracebackType
from typing import Protocol, TypeVar, runtime_checkable

from bendmap.hardware.samples import ActuatorStatus, ForceCalibration, TensionSample, TrackerFrame

__all__ = [
    "Device",
    "Tracker",
    "TensionSensor",
    "TendonActuator",
    "TlSource",
    "DeviceContext",
]


D = TypeVar("D", bound="DeviceContext")


class DeviceContext(ABC):
    """Base of the drivers: abstract ``open()``/``close()`` and the context-manager protocol."""

    @abstractmethod
    def open(self) -> None:
        """Connect to the device."""

    @abstractmethod
    def close(self) -> None:
        """Leave the device safe and disconnect; safe to call twice."""

    def __enter__(self: D) -> D:
        self.open()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


@runtime_checkable
class Device(Protocol):
    """What every device offers: explicit open/close and the context-manager protocol."""

    def open(self) -> None:
        """Connect to the device (the only place that touches hardware on start-up)."""
        ...

    def close(self) -> None:
        """Leave the device in a safe state and disconnect; safe to call twice."""
        ...

    def __enter__(self) -> Device: ...

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None: ...


@runtime_checkable
class Tracker(Device, Protocol):
    """A pose tracker with several sensors (an NDI Aurora, or its simulation)."""

    @property
    def sensor_names(self) -> tuple[str, ...]:
        """The configured sensors, in the order of :attr:`TrackerFrame.poses`."""
        ...

    def read_frame(self) -> TrackerFrame:
        """The next frame; a sensor that is not seen is a missing pose, never zeros.

        Raises :class:`~bendmap.errors.DeviceError` when the tracker stops answering.
        """
        ...


@runtime_checkable
class TensionSensor(Device, Protocol):
    """A force sensor on the T_s tendon."""

    @property
    def calibration(self) -> ForceCalibration:
        """The calibration in use (counts per unit, unit, sign, tare)."""
        ...

    def read(self) -> TensionSample:
        """One reading; raises :class:`~bendmap.errors.DeviceError` when it does not answer."""
        ...

    def tare(self, n_samples: int = 10) -> ForceCalibration:
        """Zero the sensor on the present load (mean of ``n_samples`` readings)."""
        ...


@runtime_checkable
class TendonActuator(Device, Protocol):
    """The linear guide pulling the T_s tendon, position controlled [mm].

    Larger positions pull harder. Moves respect the soft limits :attr:`travel_mm` and raise
    :class:`~bendmap.errors.DeviceError` outside them, on controller errors and on alarms.
    """

    @property
    def travel_mm(self) -> tuple[float, float]:
        """Soft limits ``(min, max)`` of the pulling axis [mm]."""
        ...

    def status(self) -> ActuatorStatus:
        """The controller's present state and position."""
        ...

    def move_to(self, position_mm: float) -> ActuatorStatus:
        """Move to an absolute position [mm] and wait until the guide stands still."""
        ...

    def jog(self, delta_mm: float) -> ActuatorStatus:
        """Move by ``delta_mm`` [mm] (positive pulls) and wait until it stands still."""
        ...

    def halt(self) -> None:
        """Stop any motion at once (feed hold); the next move resumes control."""
        ...


@runtime_checkable
class TlSource(Device, Protocol):
    """Sets T_l, the fixed tension: hanging weights with an operator, or an actuator."""

    @property
    def tl_g(self) -> float:
        """The T_l [gf] presently applied (NaN before the first :meth:`set_tl`)."""
        ...

    def set_tl(self, tl_g: float) -> float:
        """Apply T_l = ``tl_g`` [gf] with the robot straight and relaxed; returns T_l.

        Raises :class:`~bendmap.errors.DeviceError` when it cannot (operator declines,
        actuator fault).
        """
        ...
