import pytest

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.grbl import GrblGuide, parse_status
from hw_fakes import FakeGrbl


@pytest.fixture
def grbl():
    devices = []

    def make(**kw):
        d = FakeGrbl(**kw)
        devices.append(d)
        return d

    yield make
    for d in devices:
        d.close()


def _guide(dev, timeout_s=1.0):
    return GrblGuide(dev.path, travel_mm=(0.0, 50.0), feed_mm_per_min=120.0, poll_s=0.0,
                     timeout_s=timeout_s)


def test_parse_status():
    assert parse_status("<Idle|MPos:1.500,2.000,3.000|FS:0,0>") == ("Idle", 1.5)
    assert parse_status("<Hold:0|WPos:-4.000,0,0|FS:0,0>", "Y") == ("Hold:0", 0.0)
    with pytest.raises(DeviceError, match="not a status report: 'ok'"):
        parse_status("ok")
    with pytest.raises(DeviceError, match="without MPos or WPos"):
        parse_status("<Idle|FS:0,0>")


def test_move_exchanges_exact_bytes(grbl):
    dev = grbl(position=2.0)
    with _guide(dev) as g:
        assert g.status().position_mm == 2.0
        st = g.move_to(10.0)
    assert st.idle and st.position_mm == 10.0
    # open and status(): one query each; move: a status check, the G-code line, then polls
    # until Idle (the fake reports Run once, then Idle)
    assert bytes(dev.received) == b"???" + b"G90 G1 X10.000 F120.0\n" + b"??"


def test_jog_is_relative_and_checked_against_soft_limits(grbl):
    dev = grbl(position=49.0)
    with _guide(dev) as g:
        with pytest.raises(DeviceError, match=r"target X=51.000 mm is outside the soft limits "
                                              r"0..50 mm; nothing was sent"):
            g.jog(2.0)
        sent_before = bytes(dev.received)
        st = g.jog(-1.5)
    assert st.position_mm == pytest.approx(47.5)
    assert sent_before == b"??"  # the refused jog sent only a status query
    assert bytes(dev.received)[len(sent_before):] == b"?$J=G91 X-1.500 F120.0\n??"


def test_error_reply_raises_with_meaning(grbl):
    dev = grbl()
    with _guide(dev) as g:
        with pytest.raises(DeviceError, match=r"'G0 X1' refused with error:20 \(unsupported or "
                                              r"invalid G-code command\)"):
            g.command("G0 X1")


def test_alarm_during_move_raises_and_unlock_clears(grbl):
    dev = grbl(position=5.0)
    dev.alarm_on_move = 1
    with _guide(dev) as g:
        with pytest.raises(DeviceError, match=r"ALARM:1 \(hard limit triggered"):
            g.move_to(20.0)
        with pytest.raises(DeviceError, match="controller is in Alarm state; motion is locked"):
            g.move_to(6.0)
        assert g.unlock() == ["[MSG:Caution: Unlocked]"]
        assert g.move_to(6.0).position_mm == 6.0
    assert b"$X\n" in dev.received


def test_halt_sends_feed_hold_then_soft_reset(grbl):
    dev = grbl(position=0.0)
    dev.polls_while_moving = 100
    with _guide(dev) as g:
        g.command("G90 G1 X40.000 F120.0")  # start a move without waiting for it
        assert g.status().state == "Run"
        mark = len(dev.received)
        g.halt()
        st = g.status()
    assert bytes(dev.received)[mark:] == b"!?\x18?"
    assert st.idle and 0.0 < st.position_mm < 40.0


def test_silent_controller_raises(grbl):
    dev = grbl()
    g = _guide(dev, timeout_s=0.2)
    g.open()
    dev.on_bytes = lambda data: None  # the controller stops answering
    with pytest.raises(DeviceError, match="no reply within 0.2 s; the controller stopped answering"):
        g.status()
    g.close()


def test_bad_config_and_unopened():
    with pytest.raises(DataError, match=r"GRBL travel_mm must be \(min, max\) with min < max, "
                                        r"got \(5, 1\)"):
        GrblGuide("loop://", travel_mm=(5, 1))
    with pytest.raises(DeviceError, match="not open; call open"):
        GrblGuide("loop://").status()


def test_unopenable_port():
    with pytest.raises(DeviceError, match="cannot open port"):
        GrblGuide("/nonexistent/tty0").open()


def test_open_on_a_silent_controller_fails_and_releases_the_port(grbl):
    dev = grbl()
    dev.on_bytes = lambda data: None
    g = _guide(dev, timeout_s=0.2)
    with pytest.raises(DeviceError, match="stopped answering"):
        g.open()
    assert not g._line.is_open and bytes(dev.received) == b"?"
