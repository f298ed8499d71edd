"""T_l sources: the operator's weights and a second tendon held by a tension loop."""

import pytest

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.samples import ActuatorStatus, TensionSample
from bendmap.hardware.tension import TensionLoop
from bendmap.hardware.tl_source import ActuatorTlSource, HangingWeights


class Guide:
    """A guide pulling a tendon of stiffness ``k`` [gf/mm]; its sensor reads ``k * x``."""

    travel_mm = (0.0, 20.0)

    def __init__(self, k=100.0):
        self.k, self.x, self.n, self.log = k, 0.0, 0, []

    def open(self):
        self.log.append(("open", "Guide"))

    def close(self):
        self.log.append(("close", "Guide"))

    def status(self):
        return ActuatorStatus(0.0, "Idle", self.x, self.n)

    def jog(self, step_mm):
        self.x += step_mm

    def read(self):
        self.n += 1
        return TensionSample(float(self.n), self.n, self.k * self.x, self.x)


class Sensor:
    def __init__(self, guide):
        self.guide = guide

    def open(self):
        self.guide.log.append(("open", "Sensor"))

    def close(self):
        self.guide.log.append(("close", "Sensor"))

    def read(self):
        return self.guide.read()


def test_actuator_source_pulls_to_the_target_and_reports_the_measured_tl():
    guide = Guide(k=100.0)
    loop = TensionLoop(guide, Sensor(guide), gain_mm_per_g=0.008, tolerance_g=1.0)
    src = ActuatorTlSource(loop)
    with src:
        got = src.set_tl(400.0)
        assert abs(got - 400.0) <= 1.0 and src.tl_g == got
        assert got == pytest.approx(100.0 * guide.x)  # the reading, not the target
    # sensor first, then the guide; closed the other way round
    assert guide.log == [("open", "Sensor"), ("open", "Guide"), ("close", "Guide"),
                         ("close", "Sensor")]
    with pytest.raises(DataError, match=r"T_l must be a number > 0 g, got -5"):
        src.set_tl(-5)


def test_weights_confirm_on_enter_and_give_up_after_max_asks():
    answers = iter(["", "what?", "hm", "eh"])
    w = HangingWeights(lambda msg: next(answers), max_asks=3)
    assert w.set_tl(300.0) == 300.0 and w.tl_g == 300.0  # Enter confirms
    with pytest.raises(DeviceError, match="no confirmation of T_l = 700 g after 3 questions"):
        w.set_tl(700.0)
    assert w.tl_g == 300.0  # unchanged: the 700 g was never confirmed
    with pytest.raises(DataError, match=r"T_l must be a number > 0 g, got nan"):
        w.set_tl(float("nan"))
