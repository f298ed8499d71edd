"""ATI Net F/T force/torque sensor over UDP, by its Raw Data Transfer (RDT) protocol.

The protocol (ATI's Net F/T manual, "RDT"), all fields big endian:

- request, 8 bytes: ``uint16 command_header = 0x1234``, ``uint16 command``,
  ``uint32 sample_count`` (0 = stream until stopped). Commands used here:
  ``0x0000`` stop streaming, ``0x0002`` start real-time streaming (``sample_count = 1`` asks
  for exactly one record), ``0x0042`` set the sensor's software bias (its own tare).
- response record, 36 bytes: ``uint32 rdt_sequence`` (one per UDP packet sent),
  ``uint32 ft_sequence`` (the sensor's internal sample counter), ``uint32 status``
  (0 = healthy; any bit set is a fault), then ``int32 Fx, Fy, Fz, Tx, Ty, Tz`` in counts.
  Force = counts / counts-per-force (a value from the sensor's configuration page).

:class:`NetFTSensor` polls one record per :meth:`~NetFTSensor.read`; the sample's
``sequence`` is the sensor's ``ft_sequence``. It uses only the standard library.
"""

from __future__ import annotations

import math
import socket
import struct
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.protocols import DeviceContext
from bendmap.hardware.samples import ForceCalibration, TensionSample

__all__ = [
    "RDT_HEADER",
    "CMD_STOP",
    "CMD_START_REALTIME",
    "CMD_SET_BIAS",
    "RDT_PORT",
    "AXES",
    "RdtRecord",
    "rdt_request",
    "rdt_record_from_bytes",
    "NetFTSensor",
]

RDT_HEADER = 0x1234
CMD_STOP = 0x0000
CMD_START_REALTIME = 0x0002
CMD_SET_BIAS = 0x0042
#: The UDP port a Net F/T listens on for RDT requests.
RDT_PORT = 49152
AXES: tuple[str, ...] = ("Fx", "Fy", "Fz", "Tx", "Ty", "Tz")
_REQUEST = struct.Struct(">HHI")
_RECORD = struct.Struct(">III6i")


@dataclass(frozen=True)
class RdtRecord:
    """One RDT response record (counts, unscaled)."""

    rdt_sequence: int
    ft_sequence: int
    status: int
    counts: tuple[int, int, int, int, int, int]

    def axis(self, name: str) -> int:
        """Counts of one axis (``Fx`` .. ``Tz``)."""
        return self.counts[AXES.index(name)]


def rdt_request(command: int, sample_count: int = 0) -> bytes:
    """The 8 request bytes for an RDT ``command`` and ``sample_count``."""
    return _REQUEST.pack(RDT_HEADER, command, sample_count)


def rdt_record_from_bytes(data: bytes) -> RdtRecord:
    """Parse a 36-byte RDT response; raises :class:`DeviceError` on a wrong length."""
    if len(data) != _RECORD.size:
        raise DeviceError(f"Net F/T: RDT record of {len(data)} bytes, expected {_RECORD.size}")
    rdt_seq, ft_seq, status, *counts = _RECORD.unpack(data)
    return RdtRecord(rdt_seq, ft_seq, status, tuple(counts))  # type: ignore[arg-type]


class NetFTSensor(DeviceContext):
    """T_s from one force axis of an ATI Net F/T (UDP RDT).

    Parameters
    ----------
    host : str
        The sensor's IP address or host name.
    port : int
        Its RDT UDP port (49152 on a real sensor).
    calibration : ForceCalibration
        ``counts_per_unit`` is the sensor's counts per force, ``unit`` its force unit
        (``N`` or ``lbf``), ``sign`` so that pulling reads positive.
    axis : str
        The force axis along the tendon, one of ``Fx``, ``Fy``, ``Fz``.
    timeout_s : float
        How long to wait for a record before the sensor counts as not answering [s].
    retries : int
        Requests re-sent after a timeout before :meth:`read` raises.
    clock : callable
        Host monotonic clock [s] (injectable for tests).
    """

    def __init__(self, host: str, port: int = RDT_PORT, *,
                 calibration: ForceCalibration | None = None, axis: str = "Fz",
                 timeout_s: float = 0.25, retries: int = 2,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if axis not in AXES[:3]:
            raise DataError(f"Net F/T axis must be one of Fx, Fy, Fz, got {axis!r}")
        if not (timeout_s > 0 and math.isfinite(timeout_s)):
            raise DataError(f"Net F/T timeout_s must be > 0, got {timeout_s!r}")
        if retries < 0:
            raise DataError(f"Net F/T retries must be >= 0, got {retries!r}")
        self.host = host
        self.port = int(port)
        self.axis = axis
        self.timeout_s = float(timeout_s)
        self.retries = int(retries)
        self._calibration = calibration or ForceCalibration(counts_per_unit=1_000_000, unit="N")
        self._clock = clock
        self._sock: socket.socket | None = None
        self.last_record: RdtRecord | None = None

    @property
    def calibration(self) -> ForceCalibration:
        """The calibration in use."""
        return self._calibration

    def _where(self) -> str:
        return f"Net F/T at {self.host}:{self.port}"

    def open(self) -> None:
        """Create the UDP socket (no packet is sent until :meth:`read`)."""
        if self._sock is not None:
            return
        try:
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            sock.connect((self.host, self.port))
        except OSError as exc:
            raise DeviceError(f"{self._where()}: cannot open UDP socket: {exc}") from None
        sock.settimeout(self.timeout_s)
        self._sock = sock

    def close(self) -> None:
        """Ask the sensor to stop streaming and close the socket."""
        sock, self._sock = self._sock, None
        if sock is None:
            return
        try:
            sock.send(rdt_request(CMD_STOP, 0))
        except OSError:
            pass
        sock.close()

    def _require_open(self) -> socket.socket:
        if self._sock is None:
            raise DeviceError(f"{self._where()}: not open; call open() first")
        return self._sock

    def _drain(self, sock: socket.socket) -> None:
        """Discard late records of earlier requests so a reply is never mistaken for another."""
        sock.setblocking(False)
        try:
            while True:
                sock.recv(64)
        except (BlockingIOError, InterruptedError):
            pass
        except OSError:
            pass
        finally:
            sock.settimeout(self.timeout_s)

    def read_record(self) -> RdtRecord:
        """Request one record and return it (raises :class:`DeviceError` if none comes)."""
        sock = self._require_open()
        self._drain(sock)
        for _attempt in range(self.retries + 1):
            try:
                sock.send(rdt_request(CMD_START_REALTIME, 1))
                data = sock.recv(64)
            except TimeoutError:
                continue
            except OSError as exc:
                raise DeviceError(f"{self._where()}: {exc}") from None
            record = rdt_record_from_bytes(data)
            if record.status != 0:
                raise DeviceError(f"{self._where()}: status word 0x{record.status:08x} reports a "
                                  "fault (see the sensor's diagnostics page)")
            self.last_record = record
            return record
        raise DeviceError(f"{self._where()}: no RDT record within {self.timeout_s:g} s after "
                          f"{self.retries + 1} request(s); the sensor stopped answering")

    def read(self) -> TensionSample:
        """One T_s reading [gf]."""
        record = self.read_record()
        raw = float(record.axis(self.axis))
        return TensionSample(host_time_s=self._clock(), sequence=record.ft_sequence,
                             ts_g=self._calibration.ts_g(raw), raw=raw)

    def bias(self) -> None:
        """Ask the sensor to zero itself in firmware (RDT command 0x0042; no reply is sent)."""
        sock = self._require_open()
        try:
            sock.send(rdt_request(CMD_SET_BIAS, 0))
        except OSError as exc:
            raise DeviceError(f"{self._where()}: {exc}") from None

    def tare(self, n_samples: int = 10) -> ForceCalibration:
        """Software tare: the mean untared reading of ``n_samples`` records becomes zero."""
        if n_samples < 1:
            raise DataError(f"tare needs n_samples >= 1, got {n_samples}")
        vals = [self._calibration.untared_g(float(self.read_record().axis(self.axis)))
                for _ in range(n_samples)]
        self._calibration = replace(self._calibration, tare_g=sum(vals) / len(vals))
        return self._calibration
