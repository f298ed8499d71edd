"""A serial port read line by line, with deadlines and errors that name the device.

Shared by the serial drivers (GRBL guide, force gauge). The port is opened by
:func:`serial.serial_for_url` (the ``serial`` extra) or an injected factory, so tests can use
``loop://``, ``socket://`` or a pseudo-terminal.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from bendmap.errors import DeviceError, require

__all__ = ["SerialLine"]


class SerialLine:
    """One serial port, read as ``\\n``-terminated lines.

    Parameters
    ----------
    url : str
        pyserial URL.
    what : str
        How messages name the device, e.g. ``"GRBL"``.
    silence : str
        What a timeout means, e.g. ``"the controller stopped answering"``.
    baudrate : int
    timeout_s : float
        Longest wait for a line [s].
    factory : callable, optional
        ``factory(url, baudrate=..., timeout=...)``; default :func:`serial.serial_for_url`.
    """

    def __init__(self, url: str, *, what: str, silence: str, baudrate: int, timeout_s: float,
                 factory: Callable[..., Any] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.url = url
        self.what = what
        self.silence = silence
        self.baudrate = int(baudrate)
        self.timeout_s = float(timeout_s)
        self._factory = factory
        self._clock = clock
        self._port: Any = None
        self._buf = b""

    @property
    def is_open(self) -> bool:
        """True between :meth:`open` and :meth:`close`."""
        return self._port is not None

    def open(self) -> None:
        """Open the port (no-op when open)."""
        if self._port is not None:
            return
        factory = self._factory or require("serial", "serial").serial_for_url
        try:
            self._port = factory(self.url, baudrate=self.baudrate, timeout=0.02)
        except Exception as exc:  # pyserial raises SerialException/OSError/ValueError
            raise DeviceError(f"{self.what} at {self.url}: cannot open port: {exc}") from None
        self._buf = b""

    def close(self) -> None:
        """Close the port (safe to call twice)."""
        port, self._port = self._port, None
        if port is not None:
            port.close()

    def _require(self) -> Any:
        if self._port is None:
            raise DeviceError(f"{self.what} at {self.url}: not open; call open() first")
        return self._port

    def write(self, data: bytes) -> None:
        """Write and flush ``data``."""
        port = self._require()
        try:
            port.write(data)
            port.flush()
        except Exception as exc:
            raise DeviceError(f"{self.what} at {self.url}: write failed: {exc}") from None

    def reset_input(self) -> None:
        """Drop everything received and not yet read."""
        self._require().reset_input_buffer()
        self._buf = b""

    def readline(self) -> bytes:
        """The next line without its ``\\n``; :class:`DeviceError` after ``timeout_s``."""
        port = self._require()
        deadline = self._clock() + self.timeout_s
        while b"\n" not in self._buf:
            if self._clock() > deadline:
                raise DeviceError(f"{self.what} at {self.url}: no reply within "
                                  f"{self.timeout_s:g} s; {self.silence}")
            try:
                self._buf += port.read(port.in_waiting or 1)
            except Exception as exc:
                raise DeviceError(f"{self.what} at {self.url}: read failed: {exc}") from None
        line, _, self._buf = self._buf.partition(b"\n")
        return line
