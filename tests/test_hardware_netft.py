import socket
import struct
import threading
import time

import pytest

from bendmap.errors import DeviceError
from bendmap.hardware.netft import NetFTSensor, rdt_record_from_bytes, rdt_request
from bendmap.hardware.samples import ForceCalibration


class FakeNetFT:
    """A UDP server on loopback that answers RDT requests like a Net F/T."""

    def __init__(self, fz_counts=(0,), status=0, answer=True):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.received = []
        self.fz = list(fz_counts)
        self.status = status
        self.answer = answer
        self.rdt_seq = 100
        self.ft_seq = 5000
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def record(self, fz):
        self.rdt_seq += 1
        self.ft_seq += 7
        return struct.pack(">III6i", self.rdt_seq, self.ft_seq, self.status, 11, -22, fz, 1, 2, 3)

    def _run(self):
        while not self.stop.is_set():
            try:
                data, addr = self.sock.recvfrom(64)
            except TimeoutError:
                continue
            self.received.append(data)
            if data[2:4] == b"\x00\x02" and self.answer:
                fz = self.fz.pop(0) if len(self.fz) > 1 else self.fz[0]
                self.sock.sendto(self.record(fz), addr)

    def wait_for(self, n, timeout_s=2.0):
        end = time.monotonic() + timeout_s
        while len(self.received) < n and time.monotonic() < end:
            time.sleep(0.002)
        return list(self.received)

    def close(self):
        self.stop.set()
        self.thread.join()
        self.sock.close()


@pytest.fixture
def fake():
    servers = []

    def make(**kw):
        s = FakeNetFT(**kw)
        servers.append(s)
        return s

    yield make
    for s in servers:
        s.close()


def test_request_bytes_are_the_documented_rdt_layout():
    assert rdt_request(0x0002, 1) == b"\x12\x34\x00\x02\x00\x00\x00\x01"
    assert rdt_request(0x0000, 0) == b"\x12\x34\x00\x00\x00\x00\x00\x00"
    assert rdt_request(0x0042, 0) == b"\x12\x34\x00\x42\x00\x00\x00\x00"


def test_record_parsing_big_endian():
    data = bytes.fromhex("00000001" "00000002" "00000000" "0000000a" "fffffff6" "00000064"
                         "00000000" "00000000" "00000001")
    r = rdt_record_from_bytes(data)
    assert (r.rdt_sequence, r.ft_sequence, r.status) == (1, 2, 0)
    assert r.counts == (10, -10, 100, 0, 0, 1)
    assert r.axis("Fz") == 100
    with pytest.raises(DeviceError, match="RDT record of 35 bytes, expected 36"):
        rdt_record_from_bytes(data[:-1])


def test_read_exchanges_exact_bytes_and_scales(fake):
    srv = fake(fz_counts=(2_000_000,))
    cal = ForceCalibration(counts_per_unit=1_000_000, unit="N")
    with NetFTSensor("127.0.0.1", srv.port, calibration=cal, clock=lambda: 12.5) as s:
        sample = s.read()
    assert srv.wait_for(2) == [b"\x12\x34\x00\x02\x00\x00\x00\x01",
                               b"\x12\x34\x00\x00\x00\x00\x00\x00"]
    # 2 N = 2000 / 9.80665 gf
    assert sample.ts_g == pytest.approx(2000 / 9.80665)
    assert sample.raw == 2_000_000
    assert sample.sequence == 5007  # the sensor's ft_sequence, not the rdt_sequence
    assert sample.host_time_s == 12.5


def test_tare_and_sign(fake):
    srv = fake(fz_counts=(-500, -500, -500, -1500))
    cal = ForceCalibration(counts_per_unit=1.0, unit="gf", sign=-1.0)
    with NetFTSensor("127.0.0.1", srv.port, calibration=cal) as s:
        new = s.tare(n_samples=3)
        assert new.tare_g == pytest.approx(500.0)
        assert s.read().ts_g == pytest.approx(1000.0)


def test_bias_sends_0x0042(fake):
    srv = fake()
    with NetFTSensor("127.0.0.1", srv.port) as s:
        s.bias()
        s.read()
    assert srv.received[0] == b"\x12\x34\x00\x42\x00\x00\x00\x00"


def test_sensor_that_stops_answering_raises(fake):
    srv = fake(answer=False)
    with NetFTSensor("127.0.0.1", srv.port, timeout_s=0.05, retries=1) as s:
        with pytest.raises(DeviceError, match=r"no RDT record within 0.05 s after 2 request\(s\); "
                                              "the sensor stopped answering"):
            s.read()
    assert srv.received.count(b"\x12\x34\x00\x02\x00\x00\x00\x01") == 2


def test_status_fault_raises(fake):
    srv = fake(status=0x80000000)
    with NetFTSensor("127.0.0.1", srv.port) as s:
        with pytest.raises(DeviceError, match="status word 0x80000000 reports a fault"):
            s.read()


def test_late_record_is_drained_not_read(fake):
    srv = fake(fz_counts=(1000,))
    with NetFTSensor("127.0.0.1", srv.port, calibration=ForceCalibration(1.0, "gf")) as s:
        assert s.read().ts_g == 1000.0
        # a late duplicate of an earlier reply lands in the socket before the next request
        srv.sock.sendto(struct.pack(">III6i", 1, 1, 0, 0, 0, -999999, 0, 0, 0),
                        s._sock.getsockname())
        time.sleep(0.05)
        assert s.read().ts_g == 1000.0


def test_read_before_open_raises():
    with pytest.raises(DeviceError, match="not open; call open"):
        NetFTSensor("127.0.0.1", 1).read()
