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

from bendmap.errors import DataError, DeviceError, require
from bendmap.hardware.protocols import DeviceContext, ForceCalibration, TensionSample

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
        self.baudrate = int(baudrate)
        self.timeout_s = float(timeout_s)
        self._factory = serial_factory
        self._clock = clock
        self._port: Any = None
        self._buf = b""
        self._lines = 0

    @property
    def calibration(self) -> ForceCalibration:
        """The calibration in use."""
        return self._calibration

    def open(self) -> None:
        """Open the port."""
        if self._port is not None:
            return
        factory = self._factory or require("serial", "serial").serial_for_url
        try:
            self._port = factory(self.url, baudrate=self.baudrate, timeout=0.02)
        except Exception as exc:
            raise DeviceError(f"force gauge at {self.url}: cannot open port: {exc}") from None

    def close(self) -> None:
        """Close the port."""
        port, self._port = self._port, None
        if port is not None:
            port.close()

    def _readline(self) -> bytes:
        deadline = self._clock() + self.timeout_s
        while b"\n" not in self._buf:
            if self._clock() > deadline:
                raise DeviceError(f"force gauge at {self.url}: no line within {self.timeout_s:g} s; "
                                  "the gauge stopped answering")
            self._buf += self._port.read(self._port.in_waiting or 1)
        line, _, self._buf = self._buf.partition(b"\n")
        return line

    def read_value(self) -> float:
        """One reading in the gauge's unit."""
        if self._port is None:
            raise DeviceError(f"force gauge at {self.url}: not open; call open() first")
        if self.request is not None:
            self._port.reset_input_buffer()
            self._buf = b""
            self._port.write(self.request.encode("ascii"))
            self._port.flush()
        else:
            # streaming: drop what is buffered, and the (possibly partial) line in progress
            self._port.reset_input_buffer()
            self._buf = b""
            self._readline()
        raw = self._readline()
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
