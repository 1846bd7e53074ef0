"""The two methods compared on the staircase, climb by climb (issue 37 item 4).

For each run folder given (a finished ``quiltroll run``), the climbs of its records and of the
semi-analytic roll of its scenario, measured alike (:func:`quiltroll.staircase.climbs`): the
axis's rise above the roof (the run's ``roll_radius_m + h / 2``, the model's ``axis_height_m``),
the ramp's width (10-90 % of the rise, in the drive's degrees) and the climb's extra torque over
its plateaus (1 s windowed, as the 1 s peak), beside ``N x_c``: the support's normal force
``W cos a`` times the height's steepest rise per radian (the support's offset ahead of the axis
in the quasi-static balance; the model's: its own support offset), what that staircase alone
makes the climb cost. The k-th climb of one is set beside the k-th of the
other: each method passes its steps where its own layers end. The model's four band cases are
measured too (``--band``).

    quiltroll run --out runs/default --no-grid-error
    python bench/staircase.py runs/default [more run folders] [--band]
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from quiltroll import roll_model, scenario_io, staircase
from quiltroll.geometry import build_profile


def _normal_N(sc, ch, drive_deg):
    """The roll's weight normal to the roof [N] at drive angle ``drive_deg``, from the channels."""
    inp = roll_model.RollInputs.from_scenario(sc)
    s = np.interp(drive_deg, ch["shaft_angle_deg"], ch["rolled_length_m"])
    a = np.radians(np.interp(drive_deg, ch["shaft_angle_deg"], ch["slope_deg"]))
    return (inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * s) * roll_model.G * np.cos(a)


def _with_normal(sc, ch, rows):
    for c in rows:
        c["n_xc_Nm"] = float(_normal_N(sc, ch, c["drive_deg"]) * c["rate_m_rad"])
    return rows


def _model_climbs(sc, window_deg, **over):
    inp = replace(roll_model.RollInputs.from_scenario(sc), **over)
    ch = roll_model.roll_up(inp, build_profile(sc.greenhouse, sc.base_dir))
    rows = staircase.climbs(ch["shaft_angle_deg"], ch["axis_height_m"], ch["torque_Nm"],
                            thickness_m=sc.quilt.thickness_m, window_deg=window_deg, slope_deg=ch["slope_deg"])
    # the model's own support offset: its height steps where a turn ends and the next layer's
    # thickness takes over (by a fraction of a millimetre), which a rate of the height would count
    for c in rows:
        near = np.abs(ch["shaft_angle_deg"] - c["drive_deg"]) < 180.0
        c["n_xc_Nm"] = float(np.max(_normal_N(sc, ch, ch["shaft_angle_deg"][near]) * ch["support_offset_m"][near]))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--band", action="store_true", help="also the model's band cases")
    args = ap.parse_args()
    for run in args.runs:
        sc = scenario_io.load(run / "scenario.toml")
        ts = pd.read_csv(run / "timeseries.csv")
        ts = ts[ts["phase"] == 0]
        h = sc.quilt.thickness_m
        window = sc.drive.speed_deg_s * 1.0
        ch = {k: ts[k].to_numpy() for k in ("shaft_angle_deg", "rolled_length_m", "slope_deg")}
        sim = _with_normal(sc, ch, staircase.climbs(ts["shaft_angle_deg"].to_numpy(),
                                                    ts["roll_radius_m"].to_numpy() + 0.5 * h, ts["torque_Nm"].to_numpy(),
                                                    thickness_m=h, window_deg=window, slope_deg=ch["slope_deg"]))
        cases = {"model": _model_climbs(sc, window)}
        if args.band:
            tension = roll_model.winding_tensions_N_m(roll_model.RollInputs.from_scenario(sc),
                                                      build_profile(sc.greenhouse, sc.base_dir), 40)
            cases["model, angle"] = _model_climbs(sc, window, drape="angle")
            cases["model, tension"] = _model_climbs(sc, window, winding_tension_N_m=tension)
            cases["model, both"] = _model_climbs(sc, window, drape="angle", winding_tension_N_m=tension)
        print(f"\n## {run}  (h = {h * 1e3:.1f} mm; 1 s = {window:.1f} deg of the drive)")
        print("| climb | method | at | rise | ramp 10-90 % | extra torque | N x_c | windowed peak |")
        print("|---|---|---|---|---|---|---|---|")
        for k in range(max(len(sim), *(len(c) for c in cases.values()))):
            for name, rows in (("simulation", sim), *cases.items()):
                if k < len(rows):
                    c = rows[k]
                    ratio = ""
                    if name != "simulation" and k < len(sim):
                        s = sim[k]
                        ratio = (f" (sim/model {s['rise_m'] / c['rise_m']:.2f}, {s['ramp_deg'] / c['ramp_deg']:.2f}, "
                                 f"{s['extra_Nm'] / c['extra_Nm']:.2f})" if c["extra_Nm"] and not math.isnan(c["ramp_deg"]) else "")
                    foot = " (spans the foot)" if c["foot"] else ""
                    print(f"| {k + 1}{foot} | {name} | {c['drive_deg']:.0f} deg | {c['rise_m'] * 1e3:.1f} mm | "
                          f"{c['ramp_deg']:.0f} deg | {c['extra_Nm']:.2f} N m | {c['n_xc_Nm']:.2f} N m | {c['peak_Nm']:.2f} N m{ratio} |")


if __name__ == "__main__":
    main()
