"""SerialLine: lines split across reads, deadlines, and port errors that name the device."""

import pytest

from bendmap.errors import DeviceError
from bendmap.hardware.serial_line import SerialLine


class Port:
    """A port that hands out ``chunks`` one read at a time; ``fail`` makes a call raise."""

    def __init__(self, chunks=(), fail=None):
        self.chunks, self.fail, self.written, self.closed = list(chunks), fail, b"", False

    @property
    def in_waiting(self):
        return len(self.chunks[0]) if self.chunks else 0

    def read(self, n):
        if self.fail == "read":
            raise OSError("device reports readiness to read but returned no data")
        return self.chunks.pop(0) if self.chunks else b""

    def write(self, data):
        if self.fail == "write":
            raise OSError("[Errno 5] Input/output error")
        self.written += data

    def flush(self):
        pass

    def reset_input_buffer(self):
        self.chunks.clear()

    def close(self):
        self.closed = True


def _line(port, clock=None):
    t = [0.0]

    def tick():
        t[0] += 0.05
        return t[0]

    line = SerialLine("loop://", what="GRBL", silence="the controller stopped answering",
                      baudrate=115200, timeout_s=0.3, factory=lambda url, **kw: port,
                      clock=clock or tick)
    line.open()
    return line


def test_lines_split_across_reads_come_back_whole_and_in_order():
    port = Port([b"o", b"k\r\nerr", b"or:20\r\n<Idle|", b"MPos:1,0,0>\n"])
    line = _line(port)
    assert [line.readline() for _ in range(3)] == [b"ok\r", b"error:20\r", b"<Idle|MPos:1,0,0>"]
    line.write(b"?")
    assert port.written == b"?"
    line.close()
    line.close()  # safe twice
    assert port.closed and not line.is_open


def test_silence_times_out_after_timeout_s():
    line = _line(Port([b"partial line, never ended"]))
    with pytest.raises(DeviceError, match=r"^GRBL at loop://: no reply within 0.3 s; the "
                                          r"controller stopped answering$"):
        line.readline()


def test_reset_input_drops_a_half_received_line():
    port = Port([b"old\npartial"])
    line = _line(port)
    assert line.readline() == b"old"  # "partial" is left buffered
    line.reset_input()
    port.chunks.append(b"new\n")
    assert line.readline() == b"new"  # not b"partialnew"


@pytest.mark.parametrize("fail, call, match", [
    ("write", lambda line: line.write(b"G0 X1\n"),
     r"^GRBL at loop://: write failed: \[Errno 5\] Input/output error$"),
    ("read", lambda line: line.readline(),
     r"^GRBL at loop://: read failed: device reports readiness to read but returned no data$"),
])
def test_port_errors_become_device_errors_naming_the_port(fail, call, match):
    with pytest.raises(DeviceError, match=match):
        call(_line(Port([b"x"], fail=fail)))


def test_unopened_and_unopenable_ports():
    line = SerialLine("/dev/ttyX", what="gauge", silence="s", baudrate=9600, timeout_s=1.0,
                      factory=lambda url, **kw: (_ for _ in ()).throw(OSError("no such port")))
    with pytest.raises(DeviceError, match=r"gauge at /dev/ttyX: not open; call open\(\) first"):
        line.readline()
    with pytest.raises(DeviceError, match="gauge at /dev/ttyX: cannot open port: no such port"):
        line.open()
    assert not line.is_open
