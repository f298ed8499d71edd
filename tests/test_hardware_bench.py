"""The bench of one robot size (``bendmap.hardware.bench``)."""

import pytest

from bendmap.errors import DataError
from bendmap.hardware.bench import Bench
from bendmap.hardware.sim_bench import sim_bench
from sim_robots import LinearRobot


def test_bench_rejects_calibration_of_another_size():
    b = sim_bench(LinearRobot(1), force_noise_g=0.0)
    with pytest.raises(DataError, match=r"calibration is for units \('unit',\), the robot has "
                                        r"\('distal', 'proximal'\)"):
        Bench(2, b.tracker, b.sensor, b.actuator, b.tl_source, b.loop, b.calibration, 0.0)


class _Logged:
    def __init__(self, name, log):
        self.name, self.log = name, log

    def open(self):
        self.log.append(("open", self.name))

    def close(self):
        self.log.append(("close", self.name))


def test_a_bench_opens_its_devices_in_order_and_closes_them_last_opened_first():
    b = sim_bench(LinearRobot(1), force_noise_g=0.0)
    log = []
    bench = Bench(1, *(_Logged(n, log) for n in ("tracker", "sensor", "actuator", "tl_source")),
                  b.loop, b.calibration, 0.0)
    bench.open()
    bench.close()
    assert log == [("open", "tracker"), ("open", "sensor"), ("open", "actuator"),
                   ("open", "tl_source"), ("close", "tl_source"), ("close", "actuator"),
                   ("close", "sensor"), ("close", "tracker")]
