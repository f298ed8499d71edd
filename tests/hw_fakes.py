"""Fake devices for the hardware tests: pseudo-terminal serial devices (a GRBL controller,
a force gauge) that record every byte they receive. Not a test module."""

from __future__ import annotations

import os
import re
import select
import threading
import tty


class PtyDevice:
    """A device on the far end of a pseudo-terminal; ``path`` is what the driver opens."""

    def __init__(self):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.path = os.ttyname(self.slave)
        self.received = bytearray()
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def send(self, data: bytes) -> None:
        os.write(self.master, data)

    def _run(self):
        while not self._stop.is_set():
            r, _, _ = select.select([self.master], [], [], 0.01)
            if not r:
                continue
            try:
                data = os.read(self.master, 1024)
            except OSError:
                return
            with self.lock:
                self.received.extend(data)
            self.on_bytes(data)

    def on_bytes(self, data: bytes) -> None:  # overridden
        pass

    def close(self):
        self._stop.set()
        self._thread.join()
        os.close(self.master)
        os.close(self.slave)


class FakeGrbl(PtyDevice):
    """A GRBL 1.1 controller with one moving axis (X)."""

    def __init__(self, position=0.0, state="Idle"):
        self.pos = position
        self.state = state
        self.target = None
        self.alarm_on_move = None  # e.g. 1: the next move raises ALARM:1
        self.polls_while_moving = 1
        self._moving_polls = 0
        self._line = b""
        super().__init__()

    def status_line(self):
        return f"<{self.state}|MPos:{self.pos:.3f},0.000,0.000|FS:0,0>\r\n".encode()

    def on_bytes(self, data):
        for b in data:
            c = bytes([b])
            if c == b"?":
                if self.state in ("Run", "Jog"):
                    if self._moving_polls > 0:
                        self._moving_polls -= 1
                        self.pos = (self.pos + self.target) / 2
                    else:
                        self.pos, self.state, self.target = self.target, "Idle", None
                self.send(self.status_line())
            elif c == b"!":
                if self.state in ("Run", "Jog"):
                    self.state = "Hold:0"
            elif c == b"\x18":
                if self.state.startswith("Hold"):
                    self.state, self.target = "Idle", None
                self.send(b"\r\nGrbl 1.1h ['$' for help]\r\n")
            elif c == b"\n":
                line, self._line = self._line.decode().strip(), b""
                self.on_line(line)
            else:
                self._line += c

    def on_line(self, line):
        if line == "$X":
            if self.state == "Alarm":
                self.state = "Idle"
            self.send(b"[MSG:Caution: Unlocked]\r\nok\r\n")
            return
        if self.state == "Alarm":
            self.send(b"error:9\r\n")
            return
        m = re.fullmatch(r"G90 G1 X(-?\d+\.\d+) F(\d+\.\d)", line)
        j = re.fullmatch(r"\$J=G91 X(-?\d+\.\d+) F(\d+\.\d)", line)
        if not (m or j):
            self.send(b"error:20\r\n")
            return
        self.send(b"ok\r\n")
        if self.alarm_on_move is not None:
            self.state = "Alarm"
            self.send(f"ALARM:{self.alarm_on_move}\r\n".encode())
            self.alarm_on_move = None
            return
        self.target = float(m.group(1)) if m else self.pos + float(j.group(1))
        self.state = "Run" if m else "Jog"
        self._moving_polls = self.polls_while_moving


class FakeGauge(PtyDevice):
    """A force gauge that answers a request with one reading line (or streams when told)."""

    def __init__(self, replies, request=b"?\r"):
        self.replies = list(replies)
        self.request = request
        self._pending = b""
        super().__init__()

    def on_bytes(self, data):
        self._pending += data
        while self.request in self._pending:
            _, _, self._pending = self._pending.partition(self.request)
            if self.replies:
                self.send(self.replies.pop(0))


class VendorTracker:
    """The boundary of scikit-surgerynditracker's NDITracker; subclasses set ``handles``
    (sensor name -> port handle) and implement ``poses()`` -> {name: (qw, qx, qy, qz) or None}."""

    handles: dict = {}

    def __init__(self, settings):
        self.settings = dict(settings)
        self.frames = 0

    def get_tool_descriptions(self):
        return list(self.handles.values()), list(self.handles)

    def start_tracking(self):
        pass

    def stop_tracking(self):
        pass

    def close(self):
        pass

    def get_frame(self):
        import numpy as np

        self.frames += 1
        poses = self.poses()
        rows = [np.full((1, 7), np.nan) if poses[n] is None else np.array([[*poses[n], 0, 0, 0]])
                for n in self.handles]
        quality = [np.nan if poses[n] is None else 0.05 for n in self.handles]
        k = len(self.handles)
        return list(self.handles.values()), [0.0] * k, [self.frames] * k, rows, quality


def install_vendor(monkeypatch, cls):
    """Make ``import sksurgerynditracker.nditracker`` give a module whose NDITracker is ``cls``."""
    import sys
    import types

    mod = types.ModuleType("sksurgerynditracker.nditracker")
    mod.NDITracker = cls
    monkeypatch.setitem(sys.modules, "sksurgerynditracker", types.ModuleType("sksurgerynditracker"))
    monkeypatch.setitem(sys.modules, "sksurgerynditracker.nditracker", mod)
