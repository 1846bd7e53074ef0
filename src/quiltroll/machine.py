"""The machine's own physics, without MuJoCo: shaft tube section and stress, motor characteristic,
synchronisation controller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class TubeSection:
    """Circular tube of outer diameter ``d_out_m`` and inner ``d_in_m`` [m] (0 = solid)."""

    d_out_m: float
    d_in_m: float = 0.0

    @property
    def area_m2(self) -> float:
        """:math:`A = \\pi (D^2 - d^2)/4` [m^2]."""
        return math.pi * (self.d_out_m**2 - self.d_in_m**2) / 4.0

    @property
    def second_moment_m4(self) -> float:
        """Bending second moment :math:`I = \\pi (D^4 - d^4)/64` [m^4]."""
        return math.pi * (self.d_out_m**4 - self.d_in_m**4) / 64.0

    @property
    def polar_moment_m4(self) -> float:
        """Torsion constant of a round tube :math:`J = \\pi (D^4 - d^4)/32 = 2 I` [m^4]."""
        return 2.0 * self.second_moment_m4

    def inertia_kgm2(self, mass_kg: float, length_m: float) -> tuple[float, float]:
        """Moments of inertia [kg m^2] of a tube of this section, ``mass_kg`` and ``length_m``
        about its centre: (about its axis, about a transverse axis),
        :math:`m (R^2 + r^2)/2` and :math:`m (3 (R^2 + r^2) + L^2)/12`."""
        r2 = 0.25 * (self.d_out_m**2 + self.d_in_m**2)
        return 0.5 * mass_kg * r2, mass_kg * (3.0 * r2 + length_m**2) / 12.0

    def von_mises_Pa(self, torsion_Nm, bending_Nm, axial_N=0.0):
        """Largest von Mises stress in the section [Pa], at the outer fibre.

        .. math:: \\sigma = \\frac{N}{A} + \\frac{M D/2}{I},\\quad \\tau = \\frac{T D/2}{J},
                  \\quad \\sigma_{vM} = \\sqrt{\\sigma^2 + 3\\tau^2}

        ``bending_Nm`` is the resultant bending moment (both axes combined).
        """
        c = 0.5 * self.d_out_m
        sigma = np.asarray(axial_N) / self.area_m2 + np.abs(bending_Nm) * c / self.second_moment_m4
        tau = np.abs(torsion_Nm) * c / self.polar_moment_m4
        return np.sqrt(sigma**2 + 3.0 * tau**2)


@dataclass(frozen=True)
class GearMotor:
    """AC gear motor with a linear slip characteristic at its output shaft.

    ``speed_rad_s`` rated (synchronous minus rated slip is ignored: the command is the no-load
    speed) [rad/s]; ``rated_torque_Nm``; ``rated_slip`` [-]; ``max_torque_Nm``.
    The torque at output speed ``w`` for a command ``w_cmd``:
    :math:`T = T_r (w_{cmd} - w) / (s_r w_{set})`, clipped to ``+-max_torque_Nm``.
    """

    speed_rad_s: float
    rated_torque_Nm: float
    rated_slip: float
    max_torque_Nm: float

    @classmethod
    def from_rating(cls, power_W: float, efficiency: float, speed_rad_s: float, slip: float,
                    breakdown: float) -> "GearMotor":
        """Rated output torque ``efficiency x power / speed``; largest torque ``breakdown x rated``."""
        rated = efficiency * power_W / speed_rad_s
        return cls(speed_rad_s=speed_rad_s, rated_torque_Nm=rated, rated_slip=slip, max_torque_Nm=breakdown * rated)

    @property
    def slope_Nms_rad(self) -> float:
        """Torque per unit speed drop :math:`T_r / (s_r w)` [N m s/rad] (the velocity gain)."""
        return self.rated_torque_Nm / (self.rated_slip * self.speed_rad_s)

    def torque_Nm(self, command_rad_s, speed_rad_s):
        return np.clip(self.slope_Nms_rad * (np.asarray(command_rad_s) - speed_rad_s),
                       -self.max_torque_Nm, self.max_torque_Nm)


@dataclass
class SyncController:
    """PI speed correction from the position deviation of the two shaft ends.

    ``deviation_m`` = (arc position of the right end) - (left end), both measured down the roof
    from the ridge: positive when the left end leads. The returned correction ``c`` (fraction of
    the set speed, limited to ``+-max_correction``) slows the leader: left command
    ``x (1 - c/2)``, right ``x (1 + c/2)``. Anti-windup: the integral stops growing while the
    output is limited. ``max_twist_rad`` > 0: while the tube's twist ``twist_rad`` (the right end's
    winding angle less the left's) is at or past it, a correction that would twist it further (a
    positive one, the right end faster, for a positive twist) is held at zero, the integral with it.
    """

    kp_per_m: float
    ki_per_m_s: float
    max_correction: float
    max_twist_rad: float = 0.0
    integral_m_s: float = field(default=0.0)

    def update(self, deviation_m: float, dt_s: float, twist_rad: float = 0.0) -> float:
        trial = self.integral_m_s + deviation_m * dt_s
        c = self.kp_per_m * deviation_m + self.ki_per_m_s * trial
        if 0.0 < self.max_twist_rad <= abs(twist_rad) and c * twist_rad > 0.0:
            return 0.0
        if abs(c) <= self.max_correction:
            self.integral_m_s = trial
            return c
        return math.copysign(self.max_correction, c)


HOUSING_MASS_FRACTION = 0.05
"""Share of ``frame.mass_kg`` that hangs on the shaft end (coupling and flange of the motor);
the rest (frame and motor body) rides on the track."""

WHEELS_PER_FRAME = 4
"""Two stations of a wheel above and a wheel below the rail."""


def frame_masses_kg(frame) -> tuple[float, float]:
    """Masses [kg] of both sides' frames (a scenario's ``frame`` section): ``(hung on the shaft
    ends, towed on the rails)``."""
    hung = HOUSING_MASS_FRACTION * frame.mass_kg
    return 2 * hung, 2 * (frame.mass_kg - hung + WHEELS_PER_FRAME * frame.wheel_mass_kg)
