"""Machine sizing arithmetic (no MuJoCo): the standard motor for a torque, the gearbox, a worm
gear's self-locking, the brake's holding torque, the shaft tube. ``quiltroll size``
(:mod:`quiltroll.sizing_study`) feeds it the simulated torques of each condition and layout.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from quiltroll.machine import TubeSection

IEC_RATED_POWER_W: tuple[float, ...] = (
    60.0, 90.0, 120.0, 180.0, 250.0, 370.0, 550.0, 750.0, 1100.0, 1500.0, 2200.0, 3000.0, 4000.0,
    5500.0, 7500.0, 11000.0, 15000.0, 18500.0, 22000.0, 30000.0, 37000.0, 45000.0, 55000.0, 75000.0,
)
"""Standard rated outputs of induction motors [W]: the IEC 60072-1 series (the 0.37-7.5 kW steps
of issue 13 and its neighbours); 120 W is the paper's 1:5 motor (Section 4.4), a common small
gear-motor rating outside the IEC list, kept so the 1:5 model sizes to what it used."""

SERVICE_FACTOR = 1.5
"""Default service factor on the smoothed peak torque [-]: AGMA / ISO 6336-style application
factor for a uniformly driven machine with moderate shocks (the roll climbs a step once per
turn). ASSUMPTION: docs/assumptions.md; the user sets it."""


@dataclass(frozen=True)
class MotorChoice:
    """The smallest standard motor that covers a torque: ``power_W`` rated output [W],
    ``rated_torque_Nm`` its rated torque at the drive's output shaft [N m], ``required_Nm`` the
    torque it must cover (peak x service factor), ``margin`` rated / required [-]."""

    power_W: float
    rated_torque_Nm: float
    required_Nm: float

    @property
    def margin(self) -> float:
        return self.rated_torque_Nm / self.required_Nm


def rated_output_torque_Nm(power_W: float, output_speed_rad_s: float, efficiency: float) -> float:
    """Rated torque [N m] at the gearbox output turning at ``output_speed_rad_s`` [rad/s]: the motor's
    rated power through the gearbox's ``efficiency`` [-], :math:`T = \\eta P / \\omega_{out}`
    (the gear ratio cancels: :math:`T = \\eta i P / \\omega_m`, :math:`\\omega_{out} = \\omega_m / i`)."""
    return efficiency * power_W / output_speed_rad_s


def select_motor(torque_Nm: float, output_speed_rad_s: float, efficiency: float,
                 service_factor: float = SERVICE_FACTOR, series_W=IEC_RATED_POWER_W) -> MotorChoice | None:
    """The smallest rating of ``series_W`` whose rated output torque covers ``service_factor x
    torque_Nm`` at ``output_speed_rad_s``; None if even the largest does not."""
    required = service_factor * torque_Nm
    for power in sorted(series_W):
        rated = rated_output_torque_Nm(power, output_speed_rad_s, efficiency)
        if rated >= required:
            return MotorChoice(power, rated, required)
    return None


def gear_ratio(motor_speed_rpm: float, output_speed_rad_s: float) -> float:
    """Reduction ratio [-] from a motor's rated speed [r/min] to the drive's output speed [rad/s]."""
    return motor_speed_rpm * 2.0 * math.pi / 60.0 / output_speed_rad_s


def worm_efficiency(lead_angle_rad: float, friction: float) -> float:
    """Forward efficiency [-] of a worm driving its wheel: :math:`\\tan\\gamma / \\tan(\\gamma + \\rho)`,
    lead angle :math:`\\gamma`, friction angle :math:`\\rho = \\arctan\\mu` (Niemann, Maschinenelemente
    III; Shigley, worm gearing)."""
    return math.tan(lead_angle_rad) / math.tan(lead_angle_rad + math.atan(friction))


def back_driving_efficiency(forward_efficiency: float) -> float:
    """Efficiency [-] of the wheel driving the worm, from the forward efficiency alone:
    :math:`\\eta' = 2 - 1/\\eta` (exact for small lead and friction angles, where
    :math:`\\eta \\approx \\gamma/(\\gamma + \\rho)` and :math:`\\eta' \\approx (\\gamma - \\rho)/\\gamma`).
    At or below 0 the gear does not run backwards: it self-locks."""
    return 2.0 - 1.0 / forward_efficiency


def self_locks(forward_efficiency: float) -> bool:
    """Whether a worm gear of this forward efficiency holds its load without a brake (statically):
    back-driving efficiency at or below 0, i.e. a forward efficiency at or below 50 %.

    The textbook rule. The exact limit (lead angle = friction angle) lies at
    :math:`(1 - \\tan^2\\rho)/2`, 49.5 % for mu = 0.1, so the rule is optimistic in that band; and it is
    static: vibration can back-drive a gear that holds at rest, which is why the sizing also names
    a brake torque."""
    return back_driving_efficiency(forward_efficiency) <= 0.0


def brake_torque_Nm(holding_torque_Nm: float, service_factor: float = SERVICE_FACTOR) -> float:
    """Holding torque [N m] a brake (or a self-locking gear) must supply at the shaft: the largest
    torque that held the roll during the release, times the service factor."""
    return service_factor * max(holding_torque_Nm, 0.0)


LAYOUTS = ("one_end", "middle", "two_ends")
"""Where the drive torque enters the shaft: one motor at one end, one motor in the middle, a motor
at both ends (the paper's machine)."""


@dataclass(frozen=True)
class ShaftLoad:
    """A drive layout's shaft under a quilt torque spread evenly along it: ``motor_torque_Nm``
    each motor supplies, ``max_torsion_Nm`` the largest torsion in the tube, ``twist_rad`` the
    largest twist between a drive point and the shaft, ``shear_Pa`` the largest shear stress,
    ``safety_factor`` yield over the von Mises stress of that shear (torsion only)."""

    layout: str
    motor_torque_Nm: float
    max_torsion_Nm: float
    twist_rad: float
    shear_Pa: float
    safety_factor: float


def shaft_load(layout: str, torque_Nm: float, length_m: float, shear_modulus_Pa: float, polar_moment_m4: float,
               outer_radius_m: float, yield_Pa: float) -> ShaftLoad:
    """Quasi-static torsion of the shaft when the quilt's torque ``torque_Nm`` is spread evenly over
    ``length_m`` (a uniform quilt) and enters at the layout's drive points.

    From a drive point the torsion falls linearly to zero where the load it carries ends: one end,
    ``T`` over ``L`` (twist ``T L / (2 G J)``); the middle or both ends, ``T/2`` over ``L/2``
    (twist ``T L / (8 G J)``), four times less.
    """
    if layout not in LAYOUTS:
        raise ValueError(f"layout must be one of {LAYOUTS}; got {layout!r}")
    span, carried = (length_m, torque_Nm) if layout == "one_end" else (0.5 * length_m, 0.5 * torque_Nm)
    motor = torque_Nm if layout != "two_ends" else 0.5 * torque_Nm
    twist = carried * span / (2.0 * shear_modulus_Pa * polar_moment_m4)
    shear = carried * outer_radius_m / polar_moment_m4
    vm = math.sqrt(3.0) * shear
    return ShaftLoad(layout, motor, carried, twist, shear, yield_Pa / vm if vm > 0 else math.inf)


STEEL_DENSITY_KG_M3 = 7850.0
"""Density of structural steel [kg/m^3] (EN 10025), for a suggested tube's mass."""

EN10255_MEDIUM_M: tuple[tuple[float, float], ...] = (
    (0.0483, 0.0032), (0.0603, 0.0036), (0.0761, 0.0036), (0.0889, 0.0040), (0.1143, 0.0045),
    (0.1397, 0.0050), (0.1651, 0.0050),
)
"""Standard steel tubes for the shaft, (outer diameter, wall) [m]: EN 10255 (ISO 65) medium
series, DN40 to DN150 (the welded pipe that rolling machines are built from; GB/T 3091 lists
the same outer diameters)."""


@dataclass(frozen=True)
class TubeChoice:
    """The lightest standard tube whose torsion keeps a safety factor: ``d_out_m``, ``wall_m``
    [m], ``load`` its :class:`ShaftLoad`, ``mass_kg_m`` its mass per length [kg/m]."""

    d_out_m: float
    wall_m: float
    load: ShaftLoad
    mass_kg_m: float


def select_tube(layout: str, torque_Nm: float, length_m: float, shear_modulus_Pa: float, yield_Pa: float,
                min_safety_factor: float, series_m=EN10255_MEDIUM_M) -> TubeChoice | None:
    """The smallest tube of ``series_m`` (outer diameter, wall) whose :func:`shaft_load` under
    ``torque_Nm`` in ``layout`` has a safety factor of at least ``min_safety_factor``; None if
    none has. The quilt's torque is taken as given: a heavier tube adds its own weight's share
    (rerun with the tube to confirm)."""
    for d_out, wall in sorted(series_m):
        tube = TubeSection(d_out, d_out - 2.0 * wall)
        load = shaft_load(layout, torque_Nm, length_m, shear_modulus_Pa, tube.polar_moment_m4, 0.5 * d_out, yield_Pa)
        if load.safety_factor >= min_safety_factor:
            return TubeChoice(d_out, wall, load, STEEL_DENSITY_KG_M3 * tube.area_m2)
    return None
