"""Parameters of the digital twin: a frozen, documented dataclass with JSON load/save.

Every length is in mm, every moment in N mm, angles in degrees; tensions enter the model in
gram-force (``docs/conventions.md``) and are converted with :data:`bendmap.naming.N_PER_G`.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_json

__all__ = ["POSITIONS", "TwinParams", "check_twin_params", "dict_from_params",
           "load_twin_params", "save_twin_params", "shipped_twin_params", "twin_params_from_dict"]

#: Joints that carry their own as-built factors: the lone unit, the two joints of the
#: 2-unit robot and the three of the 3-unit robot (the paper's three assemblies). Longer
#: chains use the 3-unit factors (distal, every middle joint, proximal).
POSITIONS: tuple[str, ...] = ("unit", "distal_2", "proximal_2", "distal_3", "middle_3",
                              "proximal_3")

_SCHEMA = "bendmap.twin_params/1"
_FACTORS = ("friction_scale", "rod_scale", "wedge_scale", "seat_scale")


@dataclass(frozen=True)
class TwinParams:
    """Physical parameters of one ball-socket unit and its chain.

    Attributes
    ----------
    arm_mm : float
        Tendon moment arm about the joint centre, ``r + delta`` of Eq. 2 [mm]. Fixed at the
        tendon-hole radius (D = 20 mm unit, holes 1.5 mm inside the rim): 8.5 mm.
    mu_static : float
        Static friction coefficient of the anodised ball-socket contact [-] (paper: 0.28).
    friction_radius_mm : float
        Effective friction radius: the breakaway friction moment is
        ``mu_static * friction_radius_mm * N`` with ``N = T_s + T_l`` the joint normal force
        [mm]. A point contact on the ball would give r = 7.8 mm; a spread contact less.
    kinetic_ratio : float
        Sliding over static friction, ``mu_kinetic / mu_static`` [-], in (0, 1].
    preload_nmm : float
        Tension-independent part of the friction moment (rod-hole friction, assembly
        preload) [N mm]; scales with the friction coefficient like the rest.
    clearance_deg : float
        Joint angle over which the Nitinol rods move freely in their holes (the 0.31 mm
        rod-hole clearance) [deg]; no rod moment below it.
    engage_deg : float
        Width of the gradual engagement after the clearance: the rod stiffness rises
        linearly from 0 to ``rod_k_nmm_per_deg`` over it [deg]; 0 is a hard engagement.
    rod_k_nmm_per_deg : float
        Bending stiffness of the two rods once engaged [N mm / deg].
    wedge_deg : float
        Angle beyond the end of the engagement past which the deflected rods bear on the hole
        walls near the joint and wedge [deg]: rod-hole friction then resists further bending
        (only bending: the rods spring off the walls when the joint turns back).
    wedge_k_nmm_per_deg : float
        Growth of that resisting moment with the angle past ``wedge_deg`` [N mm / deg];
        0 disables it.
    max_bend_deg : float
        Mechanical stop of the joint [deg] (paper: 19.1).
    tension_loss_per_unit : float
        Fraction of tendon tension lost per unit passed (capstan friction in the holes) [-].
    overshoot : float
        Dynamic overshoot of a slip event, 0 (lands at the kinetic equilibrium, heavily
        damped) .. 1 (undamped: kinetic energy balance, as a frictionless-wire rigid-body
        simulation would give) [-].
    seat_ratio : float
        Rod seating: how much stiffer the rods (and their wedging) are while the joint is not
        pressed home, relative to seated [-]; the rod moment is
        ``(1 + seat_ratio exp(-T_a / seat_g)) M_d(theta)`` with ``T_a = min(T_s, T_l)`` the
        antagonist tendon tension at the joint. 0 disables it.
    seat_g : float
        Antagonist tension over which the joint seats (the decay scale ``T_seat``) [gf].
    breakaway_ratio : float
        Break-loose friction: a joint still at rest where a trial started it (straight,
        before its first slip) sticks up to ``breakaway_ratio * M_f,max`` (static friction
        aged at rest); after its first slip the limit is ``M_f,max`` [-], >= 1. 1 disables
        it; the shipped twin has 1.3.
    friction_scale, rod_scale, wedge_scale, seat_scale : tuple of 6 floats
        As-built multipliers of the joint friction, of the rod stiffness, of the rod-hole
        wedging and of the rod seating per joint, in the order of :data:`POSITIONS` [-]
        (``seat_scale`` may be negative: an assembly whose rods are softer unseated).
    variant : str
        Name of the model variant these values were calibrated for (model selection).
    """

    arm_mm: float = 8.5
    mu_static: float = 0.28
    friction_radius_mm: float = 5.0
    kinetic_ratio: float = 0.8
    preload_nmm: float = 0.0
    clearance_deg: float = 2.0
    engage_deg: float = 1.0
    rod_k_nmm_per_deg: float = 8.0
    wedge_deg: float = 30.0
    wedge_k_nmm_per_deg: float = 0.0
    max_bend_deg: float = 19.1
    tension_loss_per_unit: float = 0.0
    overshoot: float = 0.0
    seat_ratio: float = 0.0
    seat_g: float = 100.0
    breakaway_ratio: float = 1.0
    friction_scale: tuple[float, ...] = (1.0,) * 6
    rod_scale: tuple[float, ...] = (1.0,) * 6
    wedge_scale: tuple[float, ...] = (1.0,) * 6
    seat_scale: tuple[float, ...] = (1.0,) * 6
    variant: str = "default"

    def __post_init__(self) -> None:
        for name in _FACTORS:
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))
        check_twin_params(self)

    def with_values(self, **changes: Any) -> TwinParams:
        """A copy with some fields changed (validated)."""
        return replace(self, **changes)


_RANGES: dict[str, tuple[float, float]] = {
    "arm_mm": (1.0, 20.0),
    "mu_static": (0.0, 1.5),
    "friction_radius_mm": (0.0, 20.0),
    "kinetic_ratio": (0.05, 1.0),
    "preload_nmm": (0.0, 200.0),
    "clearance_deg": (0.0, 10.0),
    "engage_deg": (0.0, 15.0),
    "rod_k_nmm_per_deg": (0.01, 200.0),
    "wedge_deg": (0.0, 30.0),
    "wedge_k_nmm_per_deg": (0.0, 500.0),
    "max_bend_deg": (1.0, 45.0),
    "tension_loss_per_unit": (0.0, 0.5),
    "overshoot": (0.0, 1.0),
    "seat_ratio": (0.0, 5.0),
    "seat_g": (1.0, 5000.0),
    "breakaway_ratio": (1.0, 4.0),
}

#: Fields written to files only when their mechanism is on (not at this value), so that files
#: written before the mechanism existed are written again byte for byte.
_WRITTEN_WHEN_NOT: dict[str, float] = {"breakaway_ratio": 1.0}


def check_twin_params(p: TwinParams) -> TwinParams:
    """Validate every field against its physical range; return ``p``."""
    for name, (lo, hi) in _RANGES.items():
        v = getattr(p, name)
        if not isinstance(v, (int, float)) or not lo <= float(v) <= hi:
            raise DataError(f"twin parameter {name}={v!r} is outside {lo:g}..{hi:g}")
    for name in _FACTORS:
        v = getattr(p, name)
        lo = -10.0 if name == "seat_scale" else 0.0
        if len(v) != len(POSITIONS) or not all(lo <= x <= 10.0 for x in v):
            raise DataError(f"twin parameter {name}={v!r} must be {len(POSITIONS)} factors "
                            f"in {lo:g}..10 (order: {', '.join(POSITIONS)})")
    if 1.0 + p.seat_ratio * min(p.seat_scale) <= 0.0:
        raise DataError(f"twin parameters: seat_ratio*seat_scale = "
                        f"{p.seat_ratio * min(p.seat_scale):.3g} must be above -1, or an "
                        "unseated joint's rods would have no stiffness")
    if p.mu_static * p.friction_radius_mm * max(p.friction_scale) >= p.arm_mm:
        raise DataError("twin parameters: friction moment arm mu_static*friction_radius_mm "
                        f"= {p.mu_static * p.friction_radius_mm:.3g} mm must be below the "
                        f"tendon arm {p.arm_mm:g} mm, or the joint could never bend")
    arm_b = p.breakaway_ratio * p.mu_static * p.friction_radius_mm * max(p.friction_scale)
    if p.breakaway_ratio != 1.0 and arm_b >= p.arm_mm:  # at 1: the check above
        raise DataError(f"twin parameters: break-loose friction arm breakaway_ratio*mu_static*"
                        f"friction_radius_mm*friction_scale = {arm_b:.3g} mm must be below the "
                        f"tendon arm {p.arm_mm:g} mm, or a joint at rest could never break loose")
    return p


def dict_from_params(p: TwinParams) -> dict[str, Any]:
    """The fields of ``p`` as written to files: every field, except a switched-off mechanism
    added after the file format (:data:`_WRITTEN_WHEN_NOT`)."""
    return {k: v for k, v in asdict(p).items()
            if k not in _WRITTEN_WHEN_NOT or v != _WRITTEN_WHEN_NOT[k]}


def twin_params_from_dict(d: dict[str, Any], *, source: str = "<dict>") -> TwinParams:
    """Build :class:`TwinParams` from a JSON-style dict (unknown keys are an error)."""
    names = {f.name for f in fields(TwinParams)}
    unknown = sorted(set(d) - names)
    if unknown:
        raise DataError(f"{source}: unknown twin parameter(s) {', '.join(unknown)}; "
                        f"valid: {', '.join(sorted(names))}")
    try:
        return TwinParams(**d)
    except TypeError as exc:
        raise DataError(f"{source}: bad twin parameters: {exc}") from None


def load_twin_params(path: str | os.PathLike[str]) -> TwinParams:
    """Read parameters from a JSON file written by :func:`save_twin_params`."""
    from bendmap.fileio import json_from_file

    return _params_from_doc(json_from_file(path, "twin parameters"), str(Path(path)))


def _params_from_doc(doc: Any, source: str) -> TwinParams:
    if not isinstance(doc, dict) or doc.get("schema") != _SCHEMA:
        raise DataError(f"{source}: not a twin parameter file (expected schema {_SCHEMA!r})")
    if not isinstance(doc.get("params"), dict):
        raise DataError(f"{source}: field 'params' must be an object")
    return twin_params_from_dict(doc["params"], source=source)


def save_twin_params(path: str | os.PathLike[str], p: TwinParams, *,
                     extra: dict[str, Any] | None = None) -> None:
    """Write parameters (and optional extra fields, e.g. the error table) as JSON, atomically."""
    doc: dict[str, Any] = {"schema": _SCHEMA, "params": dict_from_params(p)}
    if extra:
        doc.update(extra)
    atomic_write_json(path, doc, indent=2)


def shipped_twin_params() -> TwinParams:
    """The calibrated parameters shipped as ``bendmap/data/twin_params.json``."""
    text = resources.files("bendmap").joinpath("data/twin_params.json").read_text("utf-8")
    return _params_from_doc(json.loads(text), "bendmap/data/twin_params.json")
