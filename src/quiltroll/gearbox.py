"""Gearboxes as they are built (no MuJoCo): stages of their own kinds and efficiencies, the ratio
from the motor's rated speed, and self-locking judged on the worm stage's lead and friction angles.

Efficiencies are makers' ranges (``../shared/notes/drive-sizing-sources.md``): helical stages
97-98 % each, cycloidal 85-93 %, a worm stage by its geometry (single worm 60:1 about 65-70 %).
docs/assumptions.md ("Sizing") gives the values chosen in the ranges and why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

HELICAL_EFFICIENCY = 0.975
"""Efficiency of one helical stage [-]: the middle of makers' 97-98 %."""

HELICAL_MAX_RATIO = 6.3
"""Largest ratio [-] of one helical stage (a common limit of gear-motor stages; ASSUMPTION)."""

CYCLOIDAL_EFFICIENCY = 0.9
"""Efficiency of one cycloidal stage [-]: within makers' 85-93 %."""

CYCLOIDAL_MAX_RATIO = 87.0
"""Largest ratio [-] of one cycloidal stage (single-stage cycloidal drives 6:1 to about 87:1; ASSUMPTION)."""

WORM_MAX_RATIO = 100.0
"""Largest ratio [-] of one worm stage."""

FAMILIES = ("helical_worm", "worm_worm", "helical", "cycloidal")
"""Gearbox families: one worm stage behind helical stages; two worm stages; helical stages only;
cycloidal stages only."""


def worm_efficiency(lead_angle_rad: float, friction: float) -> float:
    """Forward efficiency [-] of a worm driving its wheel: :math:`\\tan\\gamma / \\tan(\\gamma + \\rho)`,
    lead angle :math:`\\gamma`, friction angle :math:`\\rho = \\arctan\\mu` (Niemann, Maschinenelemente
    III; Shigley, worm gearing)."""
    return math.tan(lead_angle_rad) / math.tan(lead_angle_rad + math.atan(friction))


def back_driving_efficiency(lead_angle_rad: float, friction: float) -> float:
    """Efficiency [-] of the wheel driving the worm: :math:`\\tan(\\gamma - \\rho) / \\tan\\gamma`; at
    or below 0 the wheel cannot turn the worm, the stage self-locks."""
    return math.tan(lead_angle_rad - math.atan(friction)) / math.tan(lead_angle_rad)


def self_locks(lead_angle_rad: float, friction: float) -> bool:
    """Whether a worm stage self-locks at this friction: lead angle at most the friction angle."""
    return lead_angle_rad <= math.atan(friction)


@dataclass(frozen=True)
class Stage:
    """One stage: ``kind`` (helical, worm, cycloidal), ``ratio`` [-], ``efficiency`` [-] running,
    and ``start_efficiency`` [-] from rest (None: the running one; a worm starts at its friction at
    rest, which is higher)."""

    kind: str
    ratio: float
    efficiency: float
    start_efficiency: float | None = None


@dataclass(frozen=True)
class Gearbox:
    """A gearbox of ``family`` with its ``stages``, and for a worm stage its ``lead_angle_rad`` and
    the friction at rest and sliding (``friction_static``, ``friction_dynamic``)."""

    family: str
    stages: tuple[Stage, ...]
    lead_angle_rad: float | None = None
    friction_static: float | None = None
    friction_dynamic: float | None = None

    @property
    def ratio(self) -> float:
        return math.prod(s.ratio for s in self.stages)

    @property
    def efficiency(self) -> float:
        """Running efficiency [-]: every stage at its sliding friction."""
        return math.prod(s.efficiency for s in self.stages)

    @property
    def start_efficiency(self) -> float:
        """Efficiency [-] of a start from rest: a worm stage at its friction at rest."""
        return math.prod(s.efficiency if s.start_efficiency is None else s.start_efficiency for s in self.stages)

    def input_rpm(self, motor_rpm: float) -> list[float]:
        """Each stage's input speed [r/min], from the input on, the motor at ``motor_rpm``."""
        out, n = [], motor_rpm
        for s in self.stages:
            out.append(n)
            n /= s.ratio
        return out

    def output_torques_Nm(self, output_Nm: float) -> list[float]:
        """Each stage's output torque [N m], from the input on, when the gearbox gives
        ``output_Nm`` running: a stage's output drives every later stage through its ratio and
        efficiency."""
        out, t = [], output_Nm
        for s in reversed(self.stages):
            out.append(t)
            t /= s.ratio * s.efficiency
        return out[::-1]

    @property
    def locks_static(self) -> bool:
        """Holds its load at rest without a brake: the worm's lead angle within the friction angle
        at rest (the static friction of the worm on its wheel)."""
        return self.lead_angle_rad is not None and self_locks(self.lead_angle_rad, self.friction_static)

    @property
    def locks_dynamic(self) -> bool:
        """Stops a running load that drives it back: the lead angle within the friction angle while
        sliding (smaller than at rest, so this asks a smaller lead angle)."""
        return self.lead_angle_rad is not None and self_locks(self.lead_angle_rad, self.friction_dynamic)

    def describe(self) -> str:
        parts = " + ".join(f"{s.kind} {s.ratio:.3g}" for s in self.stages)
        return f"{self.family.replace('_', '-')} {self.ratio:.4g}:1 ({parts}), efficiency {self.efficiency:.2f}"


def _split(ratio: float, max_stage: float) -> list[float]:
    """``ratio`` in the fewest equal stages of at most ``max_stage`` each."""
    n = max(1, math.ceil(math.log(ratio) / math.log(max_stage) - 1e-9)) if ratio > 1.0 else 1
    return [ratio ** (1.0 / n)] * n


def design(family: str, ratio: float, lead_angle_rad: float, friction_static: float,
           friction_dynamic: float | tuple[float, ...]) -> Gearbox:
    """A gearbox of ``family`` for ``ratio`` [-]: the fewest stages within each kind's largest
    ratio. A worm stage runs at the sliding friction ``friction_dynamic`` (one for all worm stages,
    or one each from the input on: its efficiency), and starts and holds at rest by
    ``friction_static``; helical-worm puts as much of the ratio on the worm as it takes. The
    gearbox's ``friction_dynamic`` is the least of the worm stages' (the one that locks last)."""
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {FAMILIES}; got {family!r}")
    box = _stages(family, ratio, worm_efficiency(lead_angle_rad, 0.0))
    n_worm = sum(s.kind == "worm" for s in box)
    if not n_worm:
        return Gearbox(family, tuple(box))
    mus = tuple(friction_dynamic) if isinstance(friction_dynamic, tuple) else (friction_dynamic,) * n_worm
    if len(mus) != n_worm:
        raise ValueError(f"friction_dynamic must give one friction for each of the {n_worm} worm stages; got {len(mus)}")
    it = iter(mus)
    start = worm_efficiency(lead_angle_rad, friction_static)
    stages = tuple(Stage("worm", s.ratio, worm_efficiency(lead_angle_rad, next(it)), start) if s.kind == "worm" else s
                   for s in box)
    return Gearbox(family, stages, lead_angle_rad, friction_static, min(mus))


def _stages(family: str, ratio: float, worm: float) -> list[Stage]:
    """The stages of ``family`` for ``ratio``, a worm stage at efficiency ``worm``."""
    if family == "helical":
        stages = [Stage("helical", r, HELICAL_EFFICIENCY) for r in _split(ratio, HELICAL_MAX_RATIO)]
    elif family == "cycloidal":
        stages = [Stage("cycloidal", r, CYCLOIDAL_EFFICIENCY) for r in _split(ratio, CYCLOIDAL_MAX_RATIO)]
    elif family == "worm_worm":
        stages = [Stage("worm", r, worm) for r in _split(ratio, WORM_MAX_RATIO)]
    else:
        on_worm = min(ratio, WORM_MAX_RATIO)
        rest = ratio / on_worm
        stages = ([Stage("helical", r, HELICAL_EFFICIENCY) for r in _split(rest, HELICAL_MAX_RATIO)] if rest > 1.0
                  else []) + [Stage("worm", on_worm, worm)]
    return stages


def ratio_for(motor_speed_rpm: float, output_speed_rad_s: float) -> float:
    """Reduction ratio [-] from a motor's rated speed [r/min] to the output speed [rad/s]."""
    return motor_speed_rpm * 2.0 * math.pi / 60.0 / output_speed_rad_s
