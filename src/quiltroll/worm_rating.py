"""A worm stage's friction and torque rating (no MuJoCo), after ANSI/AGMA 6034-B92 as Shigley
restates it (Mechanical Engineering Design, 9th ed., section 15-8, Eqs. 15-28 to 15-38): the
friction of a case-hardened steel worm on a bronze wheel from the sliding speed, and the wheel's
allowable tangential load from its size, ratio and sliding speed.

The standard's relations are fits in US units (in, ft/min, lbf); the functions here take and give
SI and convert inside. A gearbox size is a standard centre distance (:data:`CENTRE_DISTANCES_M`);
its worm's pitch diameter follows from the centre distance, the ratio and the lead angle
(:func:`worm_diameter_m`). docs/assumptions.md ("Sizing") gives the choices made and what they
leave out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

IN_M = 0.0254
"""One inch [m]."""

FPM_M_S = 0.00508
"""One foot a minute [m/s]."""

LBF_IN_NM = 0.112984829
"""One pound-force inch [N m]."""

CENTRE_DISTANCES_M: tuple[float, ...] = (0.040, 0.050, 0.063, 0.080, 0.100, 0.125, 0.160, 0.200, 0.250,
                                         0.315, 0.400, 0.500)
"""Worm gearbox sizes by centre distance [m]: the R10 preferred numbers of ISO 3 (DIN 323) that
worm gear centre distances follow (DIN 3976)."""

STATIC_FRICTION = 0.15
"""The worm's friction at rest [-]: AGMA 6034-B92's value at zero sliding speed (Shigley Eq. 15-38)."""

CASTINGS = ("sand", "chill", "centrifugal")
"""How the bronze wheel is cast: the materials factor's three curves (Shigley Eqs. 15-32 to 15-34)."""


def friction(sliding_m_s: float) -> float:
    """The friction coefficient [-] of a case-hardened steel worm on a bronze wheel at the sliding
    speed ``sliding_m_s`` [m/s] (AGMA 6034-B92, Shigley Eq. 15-38): 0.15 at rest, falling with the
    speed as the oil film builds (0.090 at 0.05 m/s, 0.064 at 0.3 m/s, 0.021 at 5 m/s)."""
    v = sliding_m_s / FPM_M_S
    if v <= 0.0:
        return STATIC_FRICTION
    if v <= 10.0:
        return 0.124 * math.exp(-0.074 * v ** 0.645)
    return 0.103 * math.exp(-0.110 * v ** 0.450) + 0.012


def materials_factor(centre_m: float, wheel_diameter_m: float, casting: str = "sand") -> float:
    """The materials factor :math:`C_s` [-] of the bronze wheel (Shigley Eqs. 15-31 to 15-34):
    a size rule at centre distances up to 3 in, else one of :data:`CASTINGS` by the wheel's
    diameter. (A web restatement gives 720 where Shigley has 270 in the small-size rule; the
    lower, Shigley's, is kept.)"""
    c, dg = centre_m / IN_M, wheel_diameter_m / IN_M
    if c <= 3.0:
        return 270.0 + 10.37 * c ** 3
    if casting == "sand":
        return 1000.0 if dg <= 2.5 else 1190.0 - 477.0 * math.log10(dg)
    if casting == "chill":
        return 1000.0 if dg <= 8.0 else 1412.0 - 456.0 * math.log10(dg)
    if casting == "centrifugal":
        return 1000.0 if dg <= 25.0 else 1251.0 - 180.0 * math.log10(dg)
    raise ValueError(f"casting must be one of {CASTINGS}; got {casting!r}")


def ratio_factor(ratio: float) -> float:
    """The ratio correction factor :math:`C_m` [-] (Shigley Eq. 15-35), for ratios from 3."""
    if ratio < 3.0:
        raise ValueError(f"a worm stage's ratio must be at least 3; got {ratio:g}")
    if ratio <= 20.0:
        return 0.02 * math.sqrt(-ratio ** 2 + 40.0 * ratio - 76.0) + 0.46
    if ratio <= 76.0:
        return 0.0107 * math.sqrt(-ratio ** 2 + 56.0 * ratio + 5145.0)
    return 1.1483 - 0.00658 * ratio


def velocity_factor(sliding_m_s: float) -> float:
    """The velocity factor :math:`C_v` [-] at the sliding speed [m/s] (Shigley Eq. 15-36)."""
    v = sliding_m_s / FPM_M_S
    if v < 700.0:
        return 0.659 * math.exp(-0.0011 * v)
    if v < 3000.0:
        return 13.31 * v ** -0.571
    return 65.52 * v ** -0.774


def worm_diameter_m(centre_m: float, ratio: float, lead_angle_rad: float) -> float:
    """The worm's pitch diameter [m] of a stage of centre distance ``centre_m``, ``ratio`` and lead
    angle: the wheel's diameter is ``ratio`` times the worm's times ``tan(lead)`` (the same axial
    pitch on both), and the two make twice the centre distance."""
    return 2.0 * centre_m / (1.0 + ratio * math.tan(lead_angle_rad))


def recommended_worm_diameter_m(centre_m: float) -> tuple[float, float]:
    """AGMA's range of the worm's pitch diameter [m] for a centre distance: :math:`C^{0.875}/3` to
    :math:`C^{0.875}/1.6` in inches (Shigley Eq. 15-27)."""
    c = (centre_m / IN_M) ** 0.875
    return c / 3.0 * IN_M, c / 1.6 * IN_M


@dataclass(frozen=True)
class WormStage:
    """A worm stage of one size turning at its worm's speed: ``centre_m`` [m], the pitch diameters
    ``worm_m`` and ``wheel_m`` [m], ``sliding_m_s`` [m/s], its running ``friction`` [-] and
    ``rating_Nm`` the wheel's allowable output torque [N m] (AGMA 6034's allowable tangential load
    on the wheel's pitch radius, at a service factor of 1)."""

    centre_m: float
    ratio: float
    worm_m: float
    wheel_m: float
    sliding_m_s: float
    friction: float
    rating_Nm: float

    @property
    def slender(self) -> bool:
        """The worm is thinner than AGMA's recommended range (a shaft that may bend under load)."""
        return self.worm_m < recommended_worm_diameter_m(self.centre_m)[0]


def stage(centre_m: float, ratio: float, lead_angle_rad: float, worm_rpm: float, casting: str = "sand") -> WormStage:
    """The worm stage of centre distance ``centre_m`` [m], ``ratio`` [-] and lead angle [rad], its
    worm turning at ``worm_rpm`` [r/min]. The effective face width is two thirds of the worm's
    diameter (the most that counts: Shigley Eq. 15-28)."""
    d = worm_diameter_m(centre_m, ratio, lead_angle_rad)
    dg = 2.0 * centre_m - d
    sliding = math.pi * d * worm_rpm / 60.0 / math.cos(lead_angle_rad)
    face_in = 2.0 / 3.0 * d / IN_M
    wt_lbf = (materials_factor(centre_m, dg, casting) * (dg / IN_M) ** 0.8 * face_in * ratio_factor(ratio)
              * velocity_factor(sliding))
    return WormStage(centre_m, ratio, d, dg, sliding, friction(sliding), wt_lbf * 0.5 * dg / IN_M * LBF_IN_NM)
