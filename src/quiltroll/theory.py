"""The paper's quasi-static roll-up theory (Section 3, Eq. 3-13).

All inputs SI: lengths [m], areal density [kg/m^2], masses [kg], angles [rad]. The paper states
G0 "in kg" inside a force (Eq. 7, 13); here the shaft's weight ``G0 = m_shaft g`` [N] is used.
"""

from __future__ import annotations

import numpy as np

G_M_S2 = 9.81
"""Acceleration of gravity [m/s^2] (the paper's g, value not stated there)."""


def spiral_radius_m(rolled_m, shaft_radius_m: float, thickness_m: float):
    """Outer radius of the Archimedes-spiral roll, Eq. (12).

    .. math:: r = \\sqrt{r_0^2 + S \\delta / \\pi}
    """
    return np.sqrt(shaft_radius_m**2 + np.asarray(rolled_m) * thickness_m / np.pi)


def spiral_angle_rad(rolled_m, shaft_radius_m: float, thickness_m: float):
    """Spiral pole angle that winds ``S`` metres, Eq. (11).

    .. math:: \\theta = 2\\pi (\\sqrt{r_0^2 + S\\delta/\\pi} - r_0) / \\delta
    """
    return 2 * np.pi * (spiral_radius_m(rolled_m, shaft_radius_m, thickness_m) - shaft_radius_m) / thickness_m


def rolled_length_m(angle_rad, shaft_radius_m: float, thickness_m: float):
    """Quilt length wound by a shaft turned ``theta`` radians, Eq. (10).

    .. math:: S = r_0 \\theta + \\delta \\theta^2 / (4\\pi)
    """
    th = np.asarray(angle_rad)
    return shaft_radius_m * th + thickness_m * th**2 / (4 * np.pi)


def roll_weight_N(rolled_m, width_m: float, areal_density_kg_m2: float, shaft_mass_kg: float):
    """Weight of shaft plus rolled quilt, Eq. (7)-(8): :math:`G = G_0 + L S \\rho g` [N]."""
    return (shaft_mass_kg + width_m * np.asarray(rolled_m) * areal_density_kg_m2) * G_M_S2


def drive_torque_Nm(rolled_m, slope_rad, *, width_m: float, areal_density_kg_m2: float,
                    shaft_mass_kg: float, shaft_radius_m: float, thickness_m: float, k: float):
    """Quasi-static total drive torque, Eq. (13) [N m].

    .. math:: M = (L S \\rho g + G_0)\\,(r_0^2 + S\\delta/\\pi)^{1/2}\\,(k\\cos\\alpha + \\sin\\alpha)

    Parameters: ``rolled_m`` S [m]; ``slope_rad`` roof slope at the roll's contact [rad];
    ``width_m`` quilt width along the shaft (the paper's greenhouse length L) [m];
    ``areal_density_kg_m2`` [kg/m^2]; ``shaft_mass_kg`` [kg]; ``shaft_radius_m`` r0 [m];
    ``thickness_m`` delta [m]; ``k`` rolling-resistance ratio d/r [-].
    """
    g = roll_weight_N(rolled_m, width_m, areal_density_kg_m2, shaft_mass_kg)
    r = spiral_radius_m(rolled_m, shaft_radius_m, thickness_m)
    a = np.asarray(slope_rad)
    return g * r * (k * np.cos(a) + np.sin(a))
