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
                    shaft_mass_kg: float, shaft_radius_m: float, thickness_m: float, k: float,
                    towed_mass_kg: float = 0.0):
    """Quasi-static total drive torque, Eq. (13) [N m], plus the frames the shaft tows.

    .. math:: M = \\left[(L S \\rho g + G_0)(k\\cos\\alpha + \\sin\\alpha) + G_t \\sin\\alpha\\right]
              (r_0^2 + S\\delta/\\pi)^{1/2}

    Parameters: ``rolled_m`` S [m]; ``slope_rad`` roof slope at the roll's contact [rad];
    ``width_m`` quilt width along the shaft (the paper's greenhouse length L) [m];
    ``areal_density_kg_m2`` [kg/m^2]; ``shaft_mass_kg`` [kg]; ``shaft_radius_m`` r0 [m];
    ``thickness_m`` delta [m]; ``k`` rolling-resistance ratio d/r [-]; ``towed_mass_kg`` [kg]:
    mounting frames on wheels along the roof that the shaft pulls up (the double layout; the
    paper's theory has none): their weight's component along the slope, ``G_t`` [N], at the
    same lever (their wheels roll on rails, so no rolling resistance of the quilt).
    """
    g = roll_weight_N(rolled_m, width_m, areal_density_kg_m2, shaft_mass_kg)
    r = spiral_radius_m(rolled_m, shaft_radius_m, thickness_m)
    a = np.asarray(slope_rad)
    return r * (g * (k * np.cos(a) + np.sin(a)) + towed_mass_kg * G_M_S2 * np.sin(a))


def bending_torque_Nm(rolled_m, *, width_m: float, bending_rigidity_Nm: float, shaft_radius_m: float,
                      thickness_m: float):
    """Torque [N m] that bends the quilt onto the roll (not in the paper; docs/paper.md, item 13).

    .. math:: M_b = \\frac{D\\,L}{2 r}, \\qquad r = \\sqrt{r_0^2 + S\\delta/\\pi}

    A quilt of bending rigidity ``D`` per unit width [N m] (``quilt.bending_rigidity_Nm``) and
    width ``L`` [m], bent from flat onto radius ``r``, stores ``L D / (2 r^2)`` per metre; the roll
    takes it in at ``dS = r dtheta``, so the drive pays ``L D / (2 r)`` [N m] as it winds. ``r`` is
    Eq. 12's, as in Eq. 13. (The roof's own curvature, 1/r of a 2-3 m arc against 1/r of a 3-10 cm
    roll, leaves the quilt bent less than 1 % of this before it winds, and is neglected.)"""
    r = spiral_radius_m(rolled_m, shaft_radius_m, thickness_m)
    return width_m * bending_rigidity_Nm / (2.0 * r)


def bending_parameters(sc) -> dict:
    """Keyword arguments of :func:`bending_torque_Nm` taken from a scenario."""
    q = sc.quilt
    return dict(width_m=q.width_m, bending_rigidity_Nm=q.bending_rigidity_Nm, shaft_radius_m=sc.shaft.radius_m,
                thickness_m=q.thickness_m)


def with_bending(channels: dict[str, np.ndarray], sc) -> dict[str, np.ndarray]:
    """The channels of a run plus ``theory_bending_torque_Nm``: Eq. 13 on the simulated state
    (``theory_torque_Nm``) plus :func:`bending_torque_Nm` at the rolled length."""
    if "theory_torque_Nm" not in channels:
        return channels
    bend = bending_torque_Nm(np.maximum(channels["rolled_length_m"], 0.0), **bending_parameters(sc))
    return channels | {"theory_bending_torque_Nm": channels["theory_torque_Nm"] + bend}


def scenario_parameters(sc) -> dict:
    """Keyword arguments of :func:`drive_torque_Nm` taken from a scenario, without ``k``.

    In the double layout the motors' flanges hang on the shaft (added to ``G0``) and the
    frames on their wheels are towed (``towed_mass_kg``). A patch's mass is spread over the quilt."""
    q, sh = sc.quilt, sc.shaft
    hung, towed = 0.0, 0.0
    if sc.machine.layout == "double":
        from quiltroll.machine import frame_masses_kg

        hung, towed = frame_masses_kg(sc.frame)
    # the quilt's areal mass with its added load, and a wet or snow patch spread over the whole
    # quilt (the theory has one areal mass)
    areal = q.areal_density_kg_m2 + q.patch_mass_kg / (q.width_m * q.length_m)
    return dict(width_m=q.width_m, areal_density_kg_m2=areal, shaft_mass_kg=sh.mass_kg + hung,
                shaft_radius_m=sh.radius_m, thickness_m=q.thickness_m, towed_mass_kg=towed)


def theory_curve(sc, n: int = 400) -> dict[str, np.ndarray]:
    """The quasi-static load curve along the roll path of scenario ``sc`` (no MuJoCo).

    The roll starts at the quilt's lower end and winds ``S`` from 0 to
    ``length - stop_margin``; its contact point is ``S`` up the profile from the quilt end, so
    the slope is that of the roof there (0 on the apron). Time follows from the spiral angle,
    Eq. 11, at the drive speed (plus half the speed ramp of the engine).
    Returns channels ``t_s, rolled_length_m, roll_radius_m, spiral_angle_deg, slope_deg,
    theory_torque_Nm`` (Eq. 13) and ``theory_bending_torque_Nm`` (Eq. 13 plus the bending,
    :func:`bending_torque_Nm`).
    """
    from quiltroll.drive import RAMP_S
    from quiltroll.geometry import build_profile

    q, sh = sc.quilt, sc.shaft
    profile = build_profile(sc.greenhouse, sc.base_dir)
    s = np.linspace(0.0, q.length_m - sc.numerics.stop_margin_m, n)
    slope = profile.slope_rad(q.length_m - s)
    angle = spiral_angle_rad(s, sh.radius_m, q.thickness_m)
    t = angle / np.radians(sc.drive.speed_deg_s) + 0.5 * RAMP_S
    torque = drive_torque_Nm(s, slope, k=sc.theory.rolling_resistance_k, **scenario_parameters(sc))
    bend = bending_torque_Nm(s, **bending_parameters(sc))
    return {"t_s": t, "rolled_length_m": s, "roll_radius_m": spiral_radius_m(s, sh.radius_m, q.thickness_m),
            "spiral_angle_deg": np.degrees(angle), "slope_deg": np.degrees(slope), "theory_torque_Nm": torque,
            "theory_bending_torque_Nm": torque + bend}
