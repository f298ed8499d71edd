import pytest
import serial

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.force_gauge import SerialForceGauge
from bendmap.hardware.samples import ForceCalibration
from hw_fakes import FakeGauge


@pytest.fixture
def gauge():
    devices = []

    def make(*a, **kw):
        d = FakeGauge(*a, **kw)
        devices.append(d)
        return d

    yield make
    for d in devices:
        d.close()


def test_request_reply_exact_bytes_and_scaling(gauge):
    dev = gauge([b"1.000 N\r\n", b"+0.500N\r\n"])
    with SerialForceGauge(dev.path, calibration=ForceCalibration(unit="N")) as g:
        a = g.read()
        b = g.read()
    assert bytes(dev.received) == b"?\r?\r"
    assert a.ts_g == pytest.approx(1000 / 9.80665)
    assert (a.sequence, b.sequence) == (1, 2)
    assert b.raw == 0.5


def test_custom_line_format(gauge):
    dev = gauge([b"ST,GS,+00123.4,g\r\n"], request=b"Q\r\n")
    with SerialForceGauge(dev.path, request="Q\r\n",
                          line_regex=r"ST,GS,(?P<value>[-+]\d+\.\d),(?P<unit>g)",
                          calibration=ForceCalibration(unit="g")) as g:
        assert g.read().ts_g == pytest.approx(123.4)
    assert bytes(dev.received) == b"Q\r\n"


def test_unit_mismatch_is_a_fault(gauge):
    dev = gauge([b"2.2 lbf\r\n"])
    with SerialForceGauge(dev.path, calibration=ForceCalibration(unit="N")) as g:
        with pytest.raises(DeviceError, match="reports in 'lbf' but is configured for 'N'"):
            g.read()


def test_garbled_line_and_silence(gauge):
    dev = gauge([b"ERR\r\n"])
    with SerialForceGauge(dev.path, timeout_s=0.1) as g:
        with pytest.raises(DeviceError, match="line 'ERR' does not match"):
            g.read()
        with pytest.raises(DeviceError, match="no reply within 0.1 s; the gauge stopped answering"):
            g.read()


def test_streaming_gauge_on_loop_url():
    port = serial.serial_for_url("loop://", timeout=0.02)
    g = SerialForceGauge("loop://", request=None, calibration=ForceCalibration(unit="g"),
                         serial_factory=lambda url, **kw: port)
    with g:
        real_reset = port.reset_input_buffer

        def reset_then_stream():
            real_reset()
            port.write(b"5 g\r\n7 g\r\n")  # a line in progress, then a fresh line
        port.reset_input_buffer = reset_then_stream
        assert g.read().ts_g == 7.0


def test_tare(gauge):
    dev = gauge([b"10 g\r\n", b"12 g\r\n", b"111 g\r\n"])
    with SerialForceGauge(dev.path, calibration=ForceCalibration(unit="g")) as g:
        assert g.tare(2).tare_g == pytest.approx(11.0)
        assert g.read().ts_g == pytest.approx(100.0)


def test_bad_regex():
    with pytest.raises(DataError, match=r"needs a named group \(\?P<value>"):
        SerialForceGauge("loop://", line_regex=r"(\d+)")
    with pytest.raises(DataError, match="is not a regular expression"):
        SerialForceGauge("loop://", line_regex=r"(")
