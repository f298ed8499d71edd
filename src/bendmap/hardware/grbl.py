"""Linear guide driven by a GRBL-style G-code controller over a serial line.

What the driver sends (GRBL 1.1 conventions), each line ended by ``\\n``:

- ``G90 G1 X<mm> F<mm/min>``: absolute move; ``$J=G91 X<mm> F<mm/min>``: jog by a distance;
- ``$X``: unlock after an alarm (only on an explicit :meth:`GrblGuide.unlock`);
- real-time bytes, no newline: ``?`` status report, ``!`` feed hold, ``0x18`` soft reset
  (used after a feed hold to flush the planner; the position is kept).

What it reads: ``ok``; ``error:N`` (the command was refused); ``ALARM:N`` (motion locked,
e.g. 1 hard limit, 2 soft limit); status reports ``<Idle|MPos:1.000,0.000,0.000|FS:0,0>``
(state, then the machine position, or ``WPos``); ``[MSG:...]`` and the ``Grbl 1.1`` banner are
informational. Soft limits are also checked on the host before anything is sent. Ports are
pyserial URLs (``/dev/ttyACM0``, ``socket://host:port``, ``loop://``), opened by
:func:`serial.serial_for_url`.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from typing import Any

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.protocols import DeviceContext
from bendmap.hardware.samples import ActuatorStatus
from bendmap.hardware.serial_line import SerialLine

__all__ = ["GrblGuide", "parse_status", "GRBL_ERRORS", "GRBL_ALARMS"]

#: Meanings of the GRBL 1.1 error codes this bench may meet.
GRBL_ERRORS: dict[int, str] = {
    1: "G-code words consist of a letter and a value; letter not found",
    2: "numeric value format is not valid or missing an expected value",
    3: "grbl '$' system command was not recognized or supported",
    8: "grbl '$' command cannot be used unless grbl is idle",
    9: "G-code locked out during alarm or jog state",
    15: "jog target exceeds machine travel",
    16: "jog command with no '=' or contains prohibited G-code",
    20: "unsupported or invalid G-code command",
    22: "feed rate has not yet been set or is undefined",
    33: "motion command has an invalid target",
}
#: Meanings of the GRBL 1.1 alarm codes.
GRBL_ALARMS: dict[int, str] = {
    1: "hard limit triggered; position lost, re-home",
    2: "soft limit: motion target exceeds machine travel",
    3: "reset while in motion; position lost, re-home",
    4: "probe fail",
    5: "probe fail",
    6: "homing fail: reset during homing",
    7: "homing fail: door opened during homing",
    8: "homing fail: pull-off failed to clear limit switch",
    9: "homing fail: could not find limit switch",
}

_STATUS = re.compile(r"^<(?P<state>[A-Za-z]+(?::\d)?)\|(?P<fields>.*)>$")
_AXES = "XYZ"


def parse_status(line: str, axis: str = "X") -> tuple[str, float]:
    """``(state, position_mm)`` from a GRBL status report line.

    The position is ``MPos`` (or ``WPos`` when the controller reports work positions) of
    ``axis``. Raises :class:`DeviceError` on a line that is not a status report.
    """
    m = _STATUS.match(line.strip())
    if not m:
        raise DeviceError(f"GRBL: not a status report: {line.strip()!r}")
    idx = _AXES.index(axis)
    for field in m.group("fields").split("|"):
        key, _, value = field.partition(":")
        if key in ("MPos", "WPos"):
            try:
                return m.group("state"), float(value.split(",")[idx])
            except (ValueError, IndexError):
                raise DeviceError(f"GRBL: bad position in status report {line.strip()!r}") from None
    raise DeviceError(f"GRBL: status report without MPos or WPos: {line.strip()!r}")


class GrblGuide(DeviceContext):
    """The T_s linear guide on a GRBL controller.

    Parameters
    ----------
    url : str
        pyserial URL of the controller's port.
    axis : str
        The pulling axis, ``X``, ``Y`` or ``Z``.
    travel_mm : (float, float)
        Soft limits of that axis [mm]; no move outside is sent.
    feed_mm_per_min : float
        Feed rate of moves and jogs [mm/min].
    baudrate : int
        Serial speed (115200 for GRBL 1.1).
    timeout_s : float
        Longest wait for a reply line [s].
    move_timeout_s : float
        Longest wait for a move to finish [s].
    poll_s : float
        Interval between status polls while moving [s].
    serial_factory : callable, optional
        ``factory(url, baudrate=..., timeout=...)`` returning a pyserial-like port; defaults to
        :func:`serial.serial_for_url` (the ``serial`` extra).
    """

    def __init__(self, url: str, *, axis: str = "X", travel_mm: tuple[float, float] = (0.0, 100.0),
                 feed_mm_per_min: float = 60.0, baudrate: int = 115200, timeout_s: float = 2.0,
                 move_timeout_s: float = 120.0, poll_s: float = 0.05,
                 serial_factory: Callable[..., Any] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if axis not in _AXES:
            raise DataError(f"GRBL axis must be one of X, Y, Z, got {axis!r}")
        lo, hi = (float(v) for v in travel_mm)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise DataError(f"GRBL travel_mm must be (min, max) with min < max, got {travel_mm!r}")
        if not feed_mm_per_min > 0:
            raise DataError(f"GRBL feed_mm_per_min must be > 0, got {feed_mm_per_min!r}")
        self.url = url
        self.axis = axis
        self._travel = (lo, hi)
        self.feed_mm_per_min = float(feed_mm_per_min)
        self.timeout_s = float(timeout_s)
        self.move_timeout_s = float(move_timeout_s)
        self.poll_s = float(poll_s)
        self._clock = clock
        self._line = SerialLine(url, what="GRBL", silence="the controller stopped answering",
                                baudrate=baudrate, timeout_s=timeout_s, factory=serial_factory,
                                clock=clock)
        self._seq = 0
        self.last_status: ActuatorStatus | None = None
        self.messages: list[str] = []
        self.last_alarm: str | None = None

    @property
    def travel_mm(self) -> tuple[float, float]:
        """Soft limits ``(min, max)`` [mm]."""
        return self._travel

    # -- connection ---------------------------------------------------------------------
    def open(self) -> None:
        """Open the port and read the controller's state (no motion, no unlock)."""
        if self._line.is_open:
            return
        self._line.open()
        try:
            self.status()
        except DeviceError:
            self.close()
            raise

    def close(self) -> None:
        """Close the port (the guide keeps its position)."""
        self._line.close()

    # -- low level ----------------------------------------------------------------------
    def _write(self, data: bytes) -> None:
        self._line.write(data)

    def _readline(self) -> str:
        return self._line.readline().decode("ascii", errors="replace").strip()

    def _alarm(self, line: str) -> DeviceError:
        code = int(line.split(":", 1)[1]) if line[6:].isdigit() else -1
        return DeviceError(f"GRBL at {self.url}: {line} ({GRBL_ALARMS.get(code, 'unknown alarm')}); "
                           "motion is locked: check the bench, then unlock ($X) or re-home")

    def command(self, line: str) -> list[str]:
        """Send one G-code/system line and wait for ``ok``; returns the informational lines.

        Raises :class:`DeviceError` on ``error:N`` and ``ALARM:N``.
        """
        self._write(line.encode("ascii") + b"\n")
        info: list[str] = []
        while True:
            reply = self._readline()
            if not reply or reply.startswith("<"):
                continue
            if reply == "ok":
                return info
            if reply.startswith("error:"):
                code = int(reply[6:]) if reply[6:].isdigit() else -1
                raise DeviceError(f"GRBL at {self.url}: {line!r} refused with {reply} "
                                  f"({GRBL_ERRORS.get(code, 'unknown error')})")
            if reply.startswith("ALARM:"):
                self.last_alarm = reply
                raise self._alarm(reply)
            info.append(reply)
            self.messages.append(reply)

    def status(self) -> ActuatorStatus:
        """Ask for a status report (``?``) and parse it."""
        self._write(b"?")
        while True:
            reply = self._readline()
            if reply.startswith("<"):
                break
            if reply.startswith("ALARM:"):
                self.last_alarm = reply
                self.messages.append(reply)
            elif reply and reply != "ok":
                self.messages.append(reply)
        state, pos = parse_status(reply, self.axis)
        self._seq += 1
        self.last_status = ActuatorStatus(host_time_s=self._clock(), state=state,
                                          position_mm=pos, sequence=self._seq)
        return self.last_status

    # -- motion -------------------------------------------------------------------------
    def _check_target(self, target_mm: float) -> None:
        lo, hi = self._travel
        if not (math.isfinite(target_mm) and lo <= target_mm <= hi):
            raise DeviceError(f"GRBL at {self.url}: target {self.axis}={target_mm:.3f} mm is outside "
                              f"the soft limits {lo:g}..{hi:g} mm; nothing was sent")

    def _ready(self) -> ActuatorStatus:
        st = self.status()
        if st.alarm:
            raise DeviceError(f"GRBL at {self.url}: controller is in {st.state} state; motion is "
                              "locked: check the bench, then unlock ($X) or re-home")
        return st

    def _wait_idle(self) -> ActuatorStatus:
        deadline = self._clock() + self.move_timeout_s
        while True:
            st = self.status()
            if st.idle:
                return st
            if st.alarm:
                err = self._alarm(self.last_alarm or "ALARM:?")
                raise DeviceError(f"{err} (during motion, {self.axis}={st.position_mm:.3f} mm)")
            if st.state.startswith("Hold") and st.state.endswith(":0"):
                raise DeviceError(f"GRBL at {self.url}: motion held (feed hold) at "
                                  f"{self.axis}={st.position_mm:.3f} mm")
            if self._clock() > deadline:
                self.halt()
                raise DeviceError(f"GRBL at {self.url}: move did not finish within "
                                  f"{self.move_timeout_s:g} s; halted")
            time.sleep(self.poll_s)

    def move_to(self, position_mm: float) -> ActuatorStatus:
        """Absolute move of the pulling axis [mm]; waits until idle."""
        self._check_target(position_mm)
        self._ready()
        self.command(f"G90 G1 {self.axis}{position_mm:.3f} F{self.feed_mm_per_min:.1f}")
        return self._wait_idle()

    def jog(self, delta_mm: float) -> ActuatorStatus:
        """Relative jog [mm] (positive pulls); waits until idle."""
        st = self._ready()
        self._check_target(st.position_mm + delta_mm)
        self.command(f"$J=G91 {self.axis}{delta_mm:.3f} F{self.feed_mm_per_min:.1f}")
        return self._wait_idle()

    def halt(self) -> None:
        """Feed hold (``!``), wait for the stop, then soft reset (0x18) to flush the planner."""
        self._write(b"!")
        deadline = self._clock() + self.timeout_s
        while True:
            st = self.status()
            if st.idle or st.alarm or st.state == "Hold:0" or self._clock() > deadline:
                break
            time.sleep(self.poll_s)
        if st.state.startswith("Hold"):
            self._write(b"\x18")
            self._read_until_banner()

    def _read_until_banner(self) -> None:
        while True:
            reply = self._readline()
            if reply.startswith("Grbl"):
                return
            if reply:
                self.messages.append(reply)

    def unlock(self) -> list[str]:
        """Clear an alarm lock (``$X``). Only call it once the cause is understood."""
        return self.command("$X")
