"""T_l sources: hanging weights set by an operator, or a second tendon actuator.

:class:`HangingWeights` asks the operator (through an injectable ``prompt`` function, by
default :func:`input`) to hang the weight and straighten the robot, and waits for a
confirmation; declining stops the run with a :class:`~bendmap.errors.DeviceError`.
:class:`ActuatorTlSource` holds T_l with a closed tension loop on a second guide and sensor.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.protocols import DeviceContext
from bendmap.hardware.tension import TensionLoop

__all__ = ["HangingWeights", "ActuatorTlSource", "CONFIRM", "DECLINE"]

CONFIRM = ("", "y", "yes", "ok")
DECLINE = ("n", "no", "q", "quit", "abort")


def _check_tl(tl_g: float) -> float:
    if not (math.isfinite(tl_g) and tl_g > 0):
        raise DataError(f"T_l must be a number > 0 g, got {tl_g!r}")
    return float(tl_g)


class HangingWeights(DeviceContext):
    """Weights on the T_l tendon, changed by an operator who confirms each change.

    Parameters
    ----------
    prompt : callable
        ``prompt(message) -> answer``; an empty answer or ``y``/``yes``/``ok`` confirms,
        ``n``/``no``/``q``/``abort`` declines, anything else asks again (up to ``max_asks``).
    """

    def __init__(self, prompt: Callable[[str], str] = input, *, max_asks: int = 3) -> None:
        self.prompt = prompt
        self.max_asks = int(max_asks)
        self._tl = math.nan

    def open(self) -> None:
        """Nothing to connect."""

    def close(self) -> None:
        """Nothing to disconnect."""

    @property
    def tl_g(self) -> float:
        """The confirmed T_l [gf] (NaN before the first confirmation)."""
        return self._tl

    def set_tl(self, tl_g: float) -> float:
        """Ask the operator to hang ``tl_g`` and straighten the robot; wait for the answer."""
        tl = _check_tl(tl_g)
        message = (f"Hang {tl:g} g on the T_l tendon, check the robot is straight and the T_s "
                   "tendon is taut, then press Enter (n to stop): ")
        for _ in range(self.max_asks):
            answer = self.prompt(message).strip().lower()
            if answer in CONFIRM:
                self._tl = tl
                return tl
            if answer in DECLINE:
                raise DeviceError(f"operator declined to set T_l = {tl:g} g")
            message = f"Please answer Enter/y to confirm {tl:g} g on the T_l tendon, or n to stop: "
        raise DeviceError(f"no confirmation of T_l = {tl:g} g after {self.max_asks} questions")


class ActuatorTlSource(DeviceContext):
    """T_l held by a second guide and force sensor (a :class:`TensionLoop`)."""

    def __init__(self, loop: TensionLoop) -> None:
        self.loop = loop
        self._tl = math.nan

    def open(self) -> None:
        """Open the guide and the sensor of the T_l tendon."""
        self.loop.sensor.open()
        self.loop.actuator.open()

    def close(self) -> None:
        """Close them."""
        self.loop.actuator.close()
        self.loop.sensor.close()

    @property
    def tl_g(self) -> float:
        """The T_l [gf] last reached."""
        return self._tl

    def set_tl(self, tl_g: float) -> float:
        """Pull the T_l tendon to ``tl_g``; returns the measured T_l."""
        self._tl = self.loop.pull_to(_check_tl(tl_g)).ts_g
        return self._tl
