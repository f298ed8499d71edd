"""A serial force gauge with a configurable line format.

Many digital force gauges answer a short request (for example ``?\\r``) with one line such
as ``12.34 N``, or stream such lines continuously. The line is matched by a regular expression
with a named group ``value`` and, optionally, ``unit``; when the unit is captured it must be
the calibration's unit (a gauge whose display unit was changed is a fault, not a silent
factor of 9.8). The port is a pyserial URL.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.protocols import DeviceContext
from bendmap.hardware.samples import ForceCalibration, TensionSample
from bendmap.hardware.serial_line import SerialLine

__all__ = ["SerialForceGauge", "DEFAULT_LINE_REGEX"]

#: A number, optionally followed by a unit: ``12.34 N``, ``-0.5lbf``, ``+120 g``.
DEFAULT_LINE_REGEX = r"^\s*(?P<value>[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*(?P<unit>[A-Za-z]+)?\s*$"


class SerialForceGauge(DeviceContext):
    """T_s from a serial force gauge.

    Parameters
    ----------
    url : str
        pyserial URL of the gauge's port.
    calibration : ForceCalibration
        ``unit`` is the unit the gauge reports in; ``counts_per_unit`` 1 unless it reports
        raw counts.
    request : str or None
        Sent before each reading (escape sequences already decoded); ``None`` for a gauge
        that streams lines.
    line_regex : str
        Regular expression with a named group ``value`` (and optionally ``unit``).
    baudrate : int
        Serial speed.
    timeout_s : float
        Longest wait for a line [s].
    """

    def __init__(self, url: str, *, calibration: ForceCalibration | None = None,
                 request: str | None = "?\r", line_regex: str = DEFAULT_LINE_REGEX,
                 baudrate: int = 9600, timeout_s: float = 0.5,
                 serial_factory: Callable[..., Any] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        try:
            self._regex = re.compile(line_regex)
        except re.error as exc:
            raise DataError(f"force gauge line_regex {line_regex!r} is not a regular expression: "
                            f"{exc}") from None
        if "value" not in self._regex.groupindex:
            raise DataError(f"force gauge line_regex {line_regex!r} needs a named group "
                            "(?P<value>...)")
        self.url = url
        self._calibration = calibration or ForceCalibration(unit="N")
        self.request = request
        self._clock = clock
        self._line = SerialLine(url, what="force gauge", silence="the gauge stopped answering",
                                baudrate=baudrate, timeout_s=timeout_s, factory=serial_factory,
                                clock=clock)
        self._lines = 0

    @property
    def calibration(self) -> ForceCalibration:
        """The calibration in use."""
        return self._calibration

    def open(self) -> None:
        """Open the port."""
        self._line.open()

    def close(self) -> None:
        """Close the port."""
        self._line.close()

    def read_value(self) -> float:
        """One reading in the gauge's unit."""
        self._line.reset_input()
        if self.request is not None:
            self._line.write(self.request.encode("ascii"))
        else:  # streaming: drop the (possibly partial) line in progress
            self._line.readline()
        raw = self._line.readline()
        text = raw.decode("ascii", errors="replace").strip()
        m = self._regex.match(text)
        if not m:
            raise DeviceError(f"force gauge at {self.url}: line {text!r} does not match "
                              f"{self._regex.pattern!r}")
        unit = m.groupdict().get("unit")
        if unit and unit != self._calibration.unit:
            raise DeviceError(f"force gauge at {self.url}: reports in {unit!r} but is configured "
                              f"for {self._calibration.unit!r}; set the gauge's unit or the "
                              "configuration")
        self._lines += 1
        return float(m.group("value"))

    def read(self) -> TensionSample:
        """One T_s reading [gf]; ``sequence`` counts the lines read since opening."""
        raw = self.read_value()
        return TensionSample(host_time_s=self._clock(), sequence=self._lines,
                             ts_g=self._calibration.ts_g(raw), raw=raw)

    def tare(self, n_samples: int = 10) -> ForceCalibration:
        """Software tare on the present load (mean of ``n_samples`` readings)."""
        if n_samples < 1:
            raise DataError(f"tare needs n_samples >= 1, got {n_samples}")
        vals = [self._calibration.untared_g(self.read_value()) for _ in range(n_samples)]
        self._calibration = replace(self._calibration, tare_g=sum(vals) / len(vals))
        return self._calibration
