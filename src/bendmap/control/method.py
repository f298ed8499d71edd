"""``method closed-loop``: the validation protocol's method that closes the loop on the tracker.

:class:`ClosedLoopMethod` hands out a :class:`ClosedLoopCommander` per robot size. It is a
:class:`bendmap.hysteresis.methods.MethodCommander` (``command`` gives the feed-forward, as
bendmap's commander would) and it also has :meth:`ClosedLoopCommander.reach`, which
:func:`bendmap.validation.protocol.run_validation` calls instead of applying one command: it
drives the robot until the target is reached or the budget is spent
(:class:`bendmap.control.target.ClosedLoopController`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from bendmap.control.result import TargetResult
from bendmap.control.settings import ControlSettings
from bendmap.control.target import ClosedLoopController
from bendmap.hysteresis.branchmap import HysteresisMap
from bendmap.hysteresis.commander import ChainState, Command
from bendmap.hysteresis.recentre import RecentreGains
from bendmap.robot import Robot

__all__ = ["ClosedLoopMethod", "ClosedLoopCommander"]


@dataclass
class ClosedLoopCommander:
    """A commander whose :meth:`reach` runs the closed loop on a robot."""

    controller: ClosedLoopController

    @property
    def state(self) -> ChainState:
        """The chain's state as last measured."""
        return self.controller.commander.state

    @state.setter
    def state(self, value: ChainState) -> None:
        self.controller.commander.state = value

    def reset(self, tl_g: float) -> None:
        """Declare the relaxed start state at ``tl_g`` [gf]."""
        self.controller.reset(tl_g)

    def command(self, unit: str, theta_deg: float, tl_g: float) -> Command:
        """The feed-forward command (bendmap's commander over the same map)."""
        return self.controller.commander.command(unit, theta_deg, tl_g)

    def commit(self, command: Command,
               measured_theta_deg: Mapping[str, float] | None = None) -> ChainState:
        """Record an applied command."""
        return self.controller.commander.commit(command, measured_theta_deg)

    def reach(self, robot: Robot, unit: str, theta_deg: float, tl_g: float, *,
              measure: Callable[[], Mapping[str, float]] | None = None) -> TargetResult:
        """Closed-loop control of one target (:meth:`ClosedLoopController.reach`)."""
        return self.controller.reach(robot, unit, theta_deg, tl_g, measure=measure)


@dataclass(frozen=True)
class ClosedLoopMethod:
    """Closed-loop control over a hysteresis map (feed-forward) and measured angles."""

    hmap: HysteresisMap
    settings: ControlSettings = field(default_factory=ControlSettings)
    recentre: RecentreGains | None = None
    name: str = "closed-loop"

    def commander(self, n_units: int) -> ClosedLoopCommander:
        """A fresh closed-loop commander for an ``n_units`` robot."""
        return ClosedLoopCommander(ClosedLoopController(self.hmap, n_units, self.settings,
                                                        self.recentre))
