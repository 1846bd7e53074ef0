"""The loads a sizing judges designs on: each condition's figures from its simulation
(:func:`condition_row`) or from the semi-analytic roll (:func:`model_row`), the grid error of
its 1 s peak, and the rows as :class:`quiltroll.drive_design.CaseLoad`.
"""

from __future__ import annotations

import math

import numpy as np

from quiltroll import conditions, drive, drive_design, roll_model, theory, validation
from quiltroll.result import Result, smoothed
from quiltroll.scenario import Scenario


START_S = drive.RAMP_S + 1.0
"""The start-up [s]: the drive's speed ramp and a second after, whose largest 1 s mean torque the
motor's locked-rotor torque must cover (a restart elsewhere on the path: the design peak)."""


def duty_rms_Nm(t_s: np.ndarray, torque_Nm: np.ndarray) -> float:
    """The RMS torque [N m] over a stretch of records, time-weighted (trapezoid):
    :math:`\\sqrt{\\int T^2 dt / \\Delta t}`, the thermal load of a motor over it."""
    if len(t_s) < 2 or t_s[-1] <= t_s[0]:
        return float(np.sqrt(np.mean(torque_Nm ** 2)))
    sq = torque_Nm ** 2
    return float(np.sqrt(np.sum(0.5 * (sq[1:] + sq[:-1]) * np.diff(t_s)) / (t_s[-1] - t_s[0])))


def _start_Nm(t_s: np.ndarray, torque: np.ndarray) -> float:
    """The largest 1 s mean of the torque over the start-up (:data:`START_S`): a settling jolt of
    the first records is no load a motor starts against."""
    on = t_s <= START_S
    if on.sum() < 2:
        return float(torque[0])
    return float(smoothed({"t_s": t_s[on], "torque_Nm": torque[on]}, 1.0).max())


def condition_row(sc: Scenario, cond: conditions.Condition, res: Result) -> dict:
    """The figures of one condition's simulation (``sc``: the scenario under ``cond``) that the
    sizing uses (keys carry units)."""
    ch, s = res.channels, res.summary
    up = ch["phase"] == 0
    up_ch = {k: v[up] for k, v in ch.items()}
    smooth = smoothed(up_ch, 1.0) if up.any() else np.zeros(0)
    omega = math.radians(sc.drive.speed_deg_s)
    on = up & (ch["t_s"] > 1.0)
    k_fit = (validation.fit_k(ch["torque_Nm"][on], np.maximum(ch["rolled_length_m"][on], 0.0),
                              np.radians(ch["slope_deg"][on]), sc) if on.sum() > 2 else None)
    release = s.release or {}
    static = theory.theory_curve(sc.replace(theory={"rolling_resistance_k": 0.0}))
    tq = up_ch["torque_Nm"]
    return {
        "condition": cond.name,
        "operating": cond.operating,
        "areal_density_kg_m2": sc.quilt.areal_density_kg_m2,  # sc: the scenario under the condition
        "peak_Nm": s.max_torque_Nm,
        "peak_1s_Nm": float(smooth.max()) if len(smooth) else None,
        "rms_Nm": duty_rms_Nm(up_ch["t_s"], tq) if len(tq) else None,
        "mean_Nm": float(tq.mean()) if len(tq) else None,
        "start_Nm": _start_Nm(up_ch["t_s"], tq) if len(tq) else None,
        "roll_up_s": float(up_ch["t_s"][-1]) if len(tq) else None,
        # the roll's radius at that peak: the lever of the shaft's twist on the quilt's edge
        "peak_radius_m": float(up_ch["roll_radius_m"][int(np.argmax(smooth))]) if len(smooth) else None,
        "peak_power_W": float(smooth.max()) * omega if len(smooth) else None,
        "climb_s": (s.roll_model or {}).get("climb_s"),
        "theory_peak_Nm": s.max_theory_torque_Nm,
        "k_fitted": k_fit,
        "holding_Nm": release.get("holding_1s_Nm") if release.get("started") else None,
        # at rest the rolling resistance need not help the brake (it reverses with the motion): G r sin a
        "static_holding_Nm": float(static["theory_torque_Nm"].max()),
        "released": s.stop_reason == "released",
        "stop": s.stop_reason,
        # the second method on the same scenario (quiltroll.roll_model): its 1 s peak, and the run's
        # over it where the run wound the quilt (its summary's ratio)
        "model_peak_1s_Nm": (s.roll_model or {}).get("peak_1s_Nm"),
        "model_peak_1s_top_Nm": _band_top(s.roll_model or {}),
        "sim_over_model": (s.roll_model or {}).get("sim_over_model_peak_1s"),
        "turns": _turns(sc, float(up_ch["t_s"][-1])) if len(tq) else None,
    }


def _band_top(figures: dict) -> float | None:
    """The top of the semi-analytic roll's band of 1 s peaks (:func:`quiltroll.roll_model.band`),
    else its own 1 s peak (a rigid quilt has no band)."""
    band = figures.get("peak_1s_band_Nm")
    return band[1] if band else figures.get("peak_1s_Nm")


def _turns(sc: Scenario, roll_up_s: float) -> float:
    """The shaft's turns over a roll-up of ``roll_up_s`` [s] at the drive's speed."""
    return roll_up_s * sc.drive.speed_deg_s / 360.0


QUICK_STOP = "semi-analytic"
"""The ``stop`` of a quick sizing's condition (no simulation ran)."""


def model_row(sc: Scenario, cond: conditions.Condition, points_per_turn: int = roll_model.POINTS_PER_TURN
              ) -> tuple[dict, dict[str, np.ndarray]]:
    """A condition's row from the semi-analytic roll alone (``quiltroll size --quick``): the keys of
    :func:`condition_row` (no fitted k, no grid error: the model is converged by construction),
    and the model's channels (roll-up and release)."""
    from quiltroll.geometry import build_profile

    inp = roll_model.RollInputs.from_scenario(sc)
    profile = build_profile(sc.greenhouse, sc.base_dir)
    ch = roll_model.roll_up(inp, profile, release=True, points_per_turn=points_per_turn)
    m = roll_model.summarize(ch)
    if math.isfinite(inp.compression_modulus_Pa):  # a felt quilt: the band of the model's two open assumptions
        m.update(roll_model.band(inp, profile, own=(m["peak_1s_Nm"], m["mean_torque_Nm"])))
    up = ch["phase"] == 0
    static = theory.theory_curve(sc.replace(theory={"rolling_resistance_k": 0.0}))
    row = {"condition": cond.name, "operating": cond.operating, "areal_density_kg_m2": sc.quilt.areal_density_kg_m2, "peak_Nm": m["peak_Nm"],
           "peak_1s_Nm": m["peak_1s_Nm"], "rms_Nm": duty_rms_Nm(ch["t_s"][up], ch["torque_Nm"][up]), "mean_Nm": m["mean_torque_Nm"],
           "start_Nm": _start_Nm(ch["t_s"][up], ch["torque_Nm"][up]), "roll_up_s": m["t_wound_s"],
           "peak_radius_m": m["radius_at_peak_1s_m"],
           "peak_power_W": m["peak_1s_Nm"] * math.radians(sc.drive.speed_deg_s),
           "climb_s": roll_model.quasi_static(inp, ch)["climb_s"],
           "theory_peak_Nm": m["max_theory_torque_Nm"], "k_fitted": None, "holding_Nm": m["holding_Nm"],
           "static_holding_Nm": float(static["theory_torque_Nm"].max()), "released": True, "stop": QUICK_STOP,
           "model_peak_1s_Nm": m["peak_1s_Nm"], "model_peak_1s_top_Nm": _band_top(m), "sim_over_model": None,
           "turns": _turns(sc, m["t_wound_s"])}
    return with_grid_error(row, None, sc.n_rows, None), ch


def with_grid_error(row: dict, coarse_row: dict | None, rows: int, coarse_rows: int | None) -> dict:
    """A condition's row with the grid error of its 1 s peak (:mod:`quiltroll.grid_error`): the
    companion's 1 s peak on ``coarse_rows`` rows (``coarse_row``, None where it has none), the
    estimate ``grid_error_1s_Nm`` and the design torque ``design_Nm``, on which the motor's peak
    criteria, the gearbox and the shaft are judged: the larger of the 1 s peak plus that error and
    the top of the semi-analytic roll's band (``model_peak_1s_top_Nm``; issue 39: the two methods
    disagree at full scale, so neither alone sizes), ``design_from`` saying which."""
    peak, coarse = row["peak_1s_Nm"], (coarse_row or {}).get("peak_1s_Nm")
    err = abs(peak - coarse) if peak is not None and coarse is not None else None
    return dict(row, rows=rows, companion_rows=coarse_rows, companion_peak_1s_Nm=coarse, grid_error_1s_Nm=err,
                **design_torque(row, err))


def design_torque(row: dict, err: float | None) -> dict:
    """``design_Nm``, the larger of a row's 1 s peak plus its grid error ``err`` and the top of the
    semi-analytic roll's band, and ``design_from``, which of the two it is (None without a peak)."""
    peak, top = row["peak_1s_Nm"], row.get("model_peak_1s_top_Nm")
    if peak is None:
        return {"design_Nm": None, "design_from": None}
    own = peak + (err or 0.0)
    if top is not None and top > own:
        return {"design_Nm": top, "design_from": "semi-analytic band's top"}
    return {"design_Nm": own, "design_from": "1 s peak + grid error" if err is not None else "1 s peak"}


def case_loads(rows: list[dict]) -> list[drive_design.CaseLoad]:
    """The conditions' rows as loads (those that ran past the start-up); a row's ``operating``
    (its condition's) says whether it sizes the motor."""
    out = []
    for r in rows:
        if r.get("design_Nm") is None or r.get("rms_Nm") is None:
            continue
        held = [h for h in (r["holding_Nm"], r["static_holding_Nm"]) if h is not None]
        restart = max(r["start_Nm"], r["design_Nm"])  # a stop and a restart may come anywhere on the path
        turns = r.get("turns")
        out.append(drive_design.CaseLoad(r["condition"], bool(r.get("operating", True)), r["rms_Nm"], r["design_Nm"],
                                         restart, max(held) if held else 0.0, r["areal_density_kg_m2"],
                                         r.get("peak_radius_m"), r.get("climb_s"), recurs=turns is None or turns > 1.0))
    return out


def under(sc: Scenario, cond: conditions.Condition, t=None) -> Scenario:
    """``sc`` as a sizing runs it: under ``cond``, rolled up and released, on tube ``t`` (a
    :class:`quiltroll.tubes.Tube`; None or the given one: the scenario's own shaft)."""
    if t is not None and t.series != "given":
        sc = with_tube(sc, t)
    return conditions.apply(sc, cond).replace(drive={"direction": "release"})


def tube_suffix(t) -> str:
    """The suffix of a condition's run on tube ``t`` ("" on the given one): ``~gbt3091-DN80``."""
    return "" if t.series == "given" else f"~{t.series}-DN{t.dn}"


def with_tube(sc: Scenario, t) -> Scenario:
    """``sc`` on tube ``t`` (:class:`quiltroll.tubes.Tube`): its diameters, yield and mass."""
    return sc.replace(shaft={"diameter_m": t.d_out_m, "inner_diameter_m": t.d_in_m, "yield_strength_Pa": t.yield_Pa,
                             "mass_kg": t.mass_kg_m * sc.greenhouse.length_m})
