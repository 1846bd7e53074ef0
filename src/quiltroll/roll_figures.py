"""The semi-analytic roll's figures from its channels (:func:`quiltroll.roll_model.roll_up`): the
peaks, means and holding torques a run reports, whether the quasi-static limit holds, and the
simulation's figures over the model's.
"""

from __future__ import annotations

import math

import numpy as np

from quiltroll import theory
from quiltroll.result import PEAK_WINDOW_S, smoothed
from quiltroll.roll_support import support

G = theory.G_M_S2


def _peak_1s(ch: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], int, float]:
    """The roll-up's channels, the index of its 1 s peak and that peak [N m]."""
    up = ch["phase"] == 0
    cu = {k: v[up] for k, v in ch.items()}
    one = smoothed(cu, PEAK_WINDOW_S)
    j = int(np.argmax(one))
    return cu, j, float(one[j])


def summarize(ch: dict[str, np.ndarray]) -> dict:
    """The figures a run reports, from the model's channels: ``peak_Nm`` and ``peak_1s_Nm`` (with
    its time, slope and the roll's radius there), ``mean_torque_Nm``, ``rms_torque_Nm`` over the
    roll-up; with a release, ``holding_Nm`` (the largest 1 s mean while releasing) and
    ``holding_at_rest_Nm`` (the conservative torque alone, no rolling resistance)."""
    up = ch["phase"] == 0
    cu, j, peak = _peak_1s(ch)
    tq = cu["torque_Nm"]
    out = {"peak_Nm": float(tq.max()), "peak_1s_Nm": peak, "t_at_peak_1s_s": float(cu["t_s"][j]),
           "slope_at_peak_1s_deg": float(cu["slope_deg"][j]), "radius_at_peak_1s_m": float(cu["roll_radius_m"][j]),
           "mean_torque_Nm": float(tq.mean()),
           "rms_torque_Nm": float(np.sqrt(np.mean(tq**2))), "max_theory_torque_Nm": float(cu["theory_torque_Nm"].max()),
           "mean_ratio_to_theory": float(tq.mean() / cu["theory_torque_Nm"].mean()),
           "t_wound_s": float(cu["t_s"][-1])}
    down = ~up
    if down.any():
        cd = {k: v[down] for k, v in ch.items()}
        out["holding_Nm"] = float(smoothed(cd, PEAK_WINDOW_S).max())
        out["holding_at_rest_Nm"] = float((cd["torque_Nm"] - cd["torque_rolling_Nm"]).max())
    return out


def quasi_static(inp, ch: dict[str, np.ndarray]) -> dict:
    """Whether the quasi-static model holds at the drive's speed ``omega`` for inputs ``inp``
    (:class:`quiltroll.roll_model.RollInputs`) and the model's channels ``ch``.

    ``climb_s``: how long the climb of a step lasts at the roll-up's 1 s peak, ``(2 b + L) / (omega R)``
    (``b`` the patch's half-width, ``L`` the draping length; a rigid quilt: the longer of ``L / R``
    and the pivot's ``acos(R / (R + h))``, over ``omega``). ``inertia_over_weight``: the largest
    inertial force of the climb over the weight's part normal to the roof. The support's offset
    ``x_c`` is the axis's rise per radian, ``dY/dtheta``, so the axis accelerates normal to the
    roof by ``omega^2 dx_c/dtheta``; the quasi-static limit holds while that is a small fraction of
    ``g cos(a)``. ``bounce_s``: the period of the roll bouncing on the felt bed, ``2 pi sqrt(m / k)``
    (``k = dN / d(sinkage)``; None for a rigid quilt), which a climb must outlast. The roll has no
    pendulum of its own to compare with: its centre of mass sits above its contact, so rocking on
    the contact is neutral on a flat roof, and on the step's corner an inverted pendulum that the
    drive carries over."""
    cu, j, _ = _peak_1s(ch)
    r, s, a = float(cu["roll_radius_m"][j]), float(cu["rolled_length_m"][j]), math.radians(cu["slope_deg"][j])
    h = inp.thickness_m
    half, drape = float(cu["contact_half_width_m"][j]), float(cu["drape_m"][j])
    wind = np.radians(cu["winding_angle_deg"])
    accel = inp.speed_rad_s**2 * np.abs(np.gradient(cu["support_offset_m"], wind)) if len(wind) > 1 else np.zeros(1)
    inertia = float(np.max(accel / (G * np.cos(np.radians(cu["slope_deg"])))))
    if math.isfinite(inp.compression_modulus_Pa):
        climb = (2 * half + drape) / (inp.speed_rad_s * r)
        mass = inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * s
        load = mass * G * math.cos(a) / inp.width_m
        e = [float(support(r, 0.0, 1.0, 0.0, -1.0, 0.0, q, 2 * h, inp.compression_modulus_Pa,
                           inp.compression_exponent, points=1001)["sinkage_m"]) for q in (0.9 * load, 1.1 * load)]
        bounce = 2 * math.pi * math.sqrt(mass / (0.2 * load * inp.width_m / (e[1] - e[0])))
    else:
        climb = max(drape / r, math.acos(r / (r + h))) / inp.speed_rad_s
        bounce = None
    return {"climb_s": climb, "inertia_over_weight": inertia, "bounce_s": bounce}


def compared(model: dict, run) -> dict:
    """The model's :func:`figures` with the simulation's (``run``, a
    :class:`quiltroll.summary.RunSummary`) over its own (``sim_over_model_peak_1s``,
    ``sim_over_model_mean``) where the run wound the quilt (``stop_reason`` "wound" or "released");
    a run that ended early covers only part of the roll-up, and its ratios are None."""
    done = run.stop_reason in ("wound", "released") and run.peak_1s_Nm is not None
    return dict(model, sim_over_model_peak_1s=run.peak_1s_Nm / model["peak_1s_Nm"] if done else None,
                sim_over_model_mean=run.mean_torque_Nm / model["mean_torque_Nm"] if done else None)
