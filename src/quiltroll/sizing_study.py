"""``quiltroll size``: every operating condition of a greenhouse, simulated (roll-up, then release)
through the process pool or Dask, and sized for each drive layout: motor, gearbox, shaft, brake.

The quilt's torque does not depend on where the drive enters the shaft (the reduced model carries
the whole width), so each condition is simulated once; the layouts then differ in how many motors
share it and in the shaft's torsion (:func:`quiltroll.sizing.shaft_load`).
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from quiltroll import atomic, conditions, grid_error, plots, report, roll_model, runfolder, sizing, sweep, theory, validation
from quiltroll.errors import ScenarioError
from quiltroll.machine import TubeSection
from quiltroll.result import Result, smoothed
from quiltroll.scenario import Scenario


@dataclass
class SizingResult:
    """``rows`` one per condition and layout (the table of ``sizing.csv``), ``answer`` the opening
    paragraph, ``results`` each condition's simulation, ``interrupted`` / ``not_run`` the cases a
    stop request cut short."""

    rows: list[dict]
    answer: str
    results: dict[str, Result]
    interrupted: list[str] = field(default_factory=list)
    not_run: list[str] = field(default_factory=list)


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
    # at rest the rolling resistance need not help the brake (it reverses with the motion): G r sin a
    static = theory.theory_curve(sc.replace(theory={"rolling_resistance_k": 0.0}))
    return {
        "condition": cond.name,
        "areal_density_kg_m2": sc.quilt.areal_density_kg_m2,  # sc: the scenario under the condition
        "peak_Nm": s.max_torque_Nm,
        "peak_1s_Nm": float(smooth.max()) if len(smooth) else None,
        # the roll's radius at that peak: the lever of the shaft's twist on the quilt's edge
        "peak_radius_m": float(up_ch["roll_radius_m"][int(np.argmax(smooth))]) if len(smooth) else None,
        "peak_power_W": float(smooth.max()) * omega if len(smooth) else None,
        "theory_peak_Nm": s.max_theory_torque_Nm,
        "k_fitted": k_fit,
        "holding_Nm": release.get("holding_1s_Nm") if release.get("started") else None,
        "static_holding_Nm": float(static["theory_torque_Nm"].max()),
        "released": s.stop_reason == "released",
        "stop": s.stop_reason,
        # the second method on the same scenario (quiltroll.roll_model): its 1 s peak, and the run's
        # over it where the run wound the quilt (its summary's ratio)
        "model_peak_1s_Nm": (s.roll_model or {}).get("peak_1s_Nm"),
        "sim_over_model": (s.roll_model or {}).get("sim_over_model_peak_1s"),
    }


QUICK_STOP = "semi-analytic"
"""The ``stop`` of a quick sizing's condition (no simulation ran)."""


def model_row(sc: Scenario, cond: conditions.Condition) -> tuple[dict, dict[str, np.ndarray]]:
    """A condition's row from the semi-analytic roll alone (``quiltroll size --quick``): the keys of
    :func:`condition_row` (no fitted k, no grid error: the model is converged by construction),
    and the model's channels (roll-up and release)."""
    from quiltroll.geometry import build_profile

    ch = roll_model.roll_up(roll_model.RollInputs.from_scenario(sc), build_profile(sc.greenhouse, sc.base_dir),
                            release=True)
    m = roll_model.summarize(ch)
    static = theory.theory_curve(sc.replace(theory={"rolling_resistance_k": 0.0}))
    row = {"condition": cond.name, "areal_density_kg_m2": sc.quilt.areal_density_kg_m2, "peak_Nm": m["peak_Nm"],
           "peak_1s_Nm": m["peak_1s_Nm"], "peak_radius_m": m["radius_at_peak_1s_m"],
           "peak_power_W": m["peak_1s_Nm"] * math.radians(sc.drive.speed_deg_s),
           "theory_peak_Nm": m["max_theory_torque_Nm"], "k_fitted": None, "holding_Nm": m["holding_Nm"],
           "static_holding_Nm": float(static["theory_torque_Nm"].max()), "released": True, "stop": QUICK_STOP,
           "model_peak_1s_Nm": m["peak_1s_Nm"], "sim_over_model": None}
    return with_grid_error(row, None, sc.n_rows, None), ch


def with_grid_error(row: dict, coarse_row: dict | None, rows: int, coarse_rows: int | None) -> dict:
    """A condition's row with the grid error of its 1 s peak (:mod:`quiltroll.grid_error`): the
    companion's 1 s peak on ``coarse_rows`` rows (``coarse_row``, None where it has none), the
    estimate ``grid_error_1s_Nm`` and the design torque ``design_Nm``, the 1 s peak plus that
    error, which the motor, the shaft and the tube are sized on."""
    peak, coarse = row["peak_1s_Nm"], (coarse_row or {}).get("peak_1s_Nm")
    err = abs(peak - coarse) if peak is not None and coarse is not None else None
    return dict(row, rows=rows, companion_rows=coarse_rows, companion_peak_1s_Nm=coarse, grid_error_1s_Nm=err,
                design_Nm=None if peak is None else peak + (err or 0.0))


def layout_rows(sc: Scenario, cond_row: dict, service_factor: float,
                layouts: tuple[str, ...] = sizing.LAYOUTS) -> list[dict]:
    """One row per drive layout of ``layouts`` for a condition: the motor each one needs, the
    shaft, the brake."""
    sh, mo = sc.shaft, sc.motor
    omega = math.radians(sc.drive.speed_deg_s)
    section = TubeSection(sh.diameter_m, sh.inner_diameter_m)
    rows = []
    for layout in layouts:
        torque = cond_row["design_Nm"]
        row = dict(cond_row, layout=layout)
        if torque is None:
            rows.append(row)
            continue
        load = sizing.shaft_load(layout, torque, sc.greenhouse.length_m, sh.shear_modulus_Pa,
                                 section.polar_moment_m4, 0.5 * sh.diameter_m, sh.yield_strength_Pa)
        choice = sizing.select_motor(load.motor_torque_Nm, omega, mo.efficiency, service_factor)
        held = [h for h in (cond_row["holding_Nm"], cond_row["static_holding_Nm"]) if h is not None]
        holding = max(held) if held else None
        motors = 2 if layout == "two_ends" else 1
        row.update({
            "motors": motors,
            "motor_torque_Nm": load.motor_torque_Nm,
            "motor_kW": choice.power_W / 1e3 if choice else None,
            "motor_rated_Nm": choice.rated_torque_Nm if choice else None,
            "installed_kW": motors * choice.power_W / 1e3 if choice else None,
            "gear_ratio": mo.gear_ratio,
            "motor_speed_rpm": mo.gear_ratio * omega * 60.0 / (2.0 * math.pi),
            "shaft_safety_factor": load.safety_factor,
            "shaft_twist_deg": math.degrees(load.twist_rad),
            # the quilt where the shaft is twisted most winds that angle less than at the drive
            # point, so its edge trails by r x twist (quasi-static, at the peak's roll radius;
            # the quilt's own coupling across the width lessens it: docs/assumptions.md, "Sizing")
            "edge_lag_mm": (1e3 * cond_row["peak_radius_m"] * load.twist_rad
                            if cond_row.get("peak_radius_m") is not None else None),
            "brake_Nm": (sizing.brake_torque_Nm(holding, service_factor) / motors) if holding is not None else None,
            "self_locking": sizing.self_locks(mo.efficiency),
        })
        rows.append(row)
    return rows


def answer(sc: Scenario, rows: list[dict]) -> str:
    """The opening paragraph: the layout that needs the least installed power, its motor, gear
    ratio, shaft and brake, and the condition that governs. A layout whose shaft falls short of
    ``shaft.min_safety_factor`` in some condition gets the lightest standard tube that does not
    (:func:`quiltroll.sizing.select_tube`); at equal power a layout that keeps the given shaft wins."""
    sh = sc.shaft
    sized = [r for r in rows if r.get("installed_kW") is not None]
    if not sized:
        return "No condition ran past its start-up: nothing to size." + _unfinished(rows)
    plans = {}
    for lay in sizing.LAYOUTS:
        mine = [r for r in sized if r["layout"] == lay]
        if not mine:
            continue
        tube = None
        if min(r["shaft_safety_factor"] for r in mine) < sh.min_safety_factor:
            tube = sizing.select_tube(lay, max(r["design_Nm"] for r in mine), sc.greenhouse.length_m,
                                      sh.shear_modulus_Pa, sh.yield_strength_Pa, sh.min_safety_factor)
            if tube is None:
                continue
        plans[lay] = (max(mine, key=lambda r: (r["installed_kW"], r["motor_torque_Nm"])), mine, tube)
    if not plans:
        worst = min(sized, key=lambda r: r["shaft_safety_factor"])
        return (f"No drive layout keeps the shaft's safety factor at {sh.min_safety_factor:g}, not even on the "
                f"largest standard tube: the given shaft reaches {worst['shaft_safety_factor']:.2f} "
                f"({worst['condition']}, {worst['layout']})." + _unfinished(rows))
    lay = min(plans, key=lambda k: (plans[k][0]["installed_kW"], plans[k][2] is not None,
                                    plans[k][2].mass_kg_m if plans[k][2] else 0.0, sizing.LAYOUTS.index(k)))
    gov, mine, tube = plans[lay]
    names = {"one_end": "one motor at one end", "middle": "one motor in the middle", "two_ends": "two-end drive"}
    brake = max((r["brake_Nm"] for r in mine if r["brake_Nm"] is not None), default=None)
    lock = "self-locking gear (efficiency <= 50 %)" if gov["self_locking"] else "gear not self-locking"
    given = f"{sh.diameter_m * 1e3:.0f} x {(sh.diameter_m - sh.inner_diameter_m) * 500:.1f} mm"
    if tube is None:
        shaft = (f"shaft {given} (least safety factor {min(r['shaft_safety_factor'] for r in mine):.1f}, "
                 f"largest twist {max(r['shaft_twist_deg'] for r in mine):.2f} deg)")
    else:
        weak = min(mine, key=lambda r: r["shaft_safety_factor"])
        extra = (tube.mass_kg_m * sc.greenhouse.length_m - sh.mass_kg)
        shaft = (f"shaft {tube.d_out_m * 1e3:.1f} x {tube.wall_m * 1e3:.1f} mm (EN 10255 tube; safety factor "
                 f"{tube.load.safety_factor:.1f}, twist {math.degrees(tube.load.twist_rad):.2f} deg; the given "
                 f"{given} reaches only {weak['shaft_safety_factor']:.2f} under {weak['condition']}; the new tube's "
                 f"{extra:+.0f} kg is not in the simulated torque: rerun with it to confirm)")
    return (f"For this greenhouse: {gov['motors']} x {gov['motor_kW']:g} kW motor{'s' if gov['motors'] > 1 else ''} "
            f"({names[lay]}), gear ratio {gov['gear_ratio']:g} ({gov['motor_speed_rpm']:.0f} r/min at the motor), "
            f"{shaft}, brake "
            + (f"{brake:.0f} N m per motor" if brake is not None else "not sized (no release ran)")
            + f", {lock}; governing case: {gov['condition']}, {names[lay]}." + _unfinished(rows))


def _unfinished(rows: list[dict]) -> str:
    """A sentence naming the conditions whose roll-up and release did not run to the end (their
    figures cover only the part that ran), or ''."""
    cut = {r["condition"]: r["stop"] for r in rows if not r.get("released")}
    if not cut:
        return ""
    return (" Not finished, so their figures cover only the part that ran: "
            + "; ".join(f"{name}: {report.stop_words(why)}" for name, why in cut.items()) + ".")


def chosen(file_conditions: list[conditions.Condition], names: list[str] | None = None) -> list[conditions.Condition]:
    """The conditions to size for: those named (``names``, from the scenario file's or the built-in
    :data:`quiltroll.conditions.DEFAULTS`), else the file's, else the built-in ones."""
    if not names:
        return list(file_conditions) or list(conditions.DEFAULTS.values())
    pool = dict(conditions.DEFAULTS) | {c.name: c for c in file_conditions}
    bad = [n for n in names if n not in pool]
    if bad:
        raise ScenarioError("--conditions", f"must name conditions of the scenario or of "
                                            f"{', '.join(conditions.KINDS)}; got {', '.join(bad)}")
    return [pool[n] for n in dict.fromkeys(names)]  # a name given twice runs once


COMPANION = "~half_rows"
"""Suffix of a condition's companion case (half its rows) in the sizing's results."""


def size(out_dir: str | Path, base: Scenario, conds: list[conditions.Condition], jobs: int = 1,
         duration_s: float | None = None, scheduler: str | None = None, should_stop=None, on_done=None,
         progress=None, pool=None, service_factor: float = sizing.SERVICE_FACTOR, layouts: tuple[str, ...] = sizing.LAYOUTS,
         quick: bool = False) -> SizingResult:
    """Simulate ``base`` under each condition (roll-up, then release), size it for each layout and
    write ``sizing.csv``, ``sizing.json``, ``report.md`` and one torque figure per condition into
    ``out_dir`` (each condition's run in ``out_dir/NAME/``). The conditions run as
    :func:`quiltroll.sweep.run_many` runs them (``jobs``, ``pool``, ``scheduler``, ``should_stop``,
    ``on_done``, ``progress``). ``quick``: size from the semi-analytic roll alone
    (:func:`model_row`), in seconds, with no simulation. Every condition and layout is checked
    before anything runs or the folder is touched."""
    bad = [n for n in layouts if n not in sizing.LAYOUTS]
    if bad:
        raise ScenarioError("--layouts", f"must name layouts of {', '.join(sizing.LAYOUTS)}; got {', '.join(bad)}")
    scs = {c.name: conditions.apply(base, c).replace(drive={"direction": "release"}) for c in conds}
    out = atomic.begin(out_dir)
    if quick:
        return _size_quick(out, base, conds, scs, service_factor, layouts)
    # each condition's companion on half the rows: the grid error of its 1 s peak
    coarse = {f"{name}{COMPANION}": grid_error.companion(sc) for name, sc in scs.items()}
    coarse = {k: v for k, v in coarse.items() if v is not None}
    results = sweep.run_many(scs | coarse, jobs=jobs, duration_s=duration_s, scheduler=scheduler,
                               should_stop=should_stop, on_done=on_done, progress=progress, pool=pool)
    stopped, not_run = sweep.cut_short(scs | coarse, results)
    rows = []
    for c in conds:
        if c.name not in results:
            continue
        res, sc = results[c.name], scs[c.name]
        runfolder.write(out / c.name, sc, res, title=c.name, snapshots=None)
        with atomic.replacing(out / f"torque_{c.name}.png") as tmp:  # the run folder's figure, beside the table
            shutil.copyfile(out / c.name / "torque.png", tmp)
        key = f"{c.name}{COMPANION}"
        coarse_row = condition_row(coarse[key], c, results[key]) if key in results else None
        row = with_grid_error(condition_row(sc, c, res), coarse_row, sc.n_rows,
                              coarse[key].n_rows if key in coarse else None)
        rows += layout_rows(sc, row, service_factor, layouts)
    text = answer(base, rows)
    _write(out, base, conds, rows, text, service_factor, layouts, stopped, not_run)
    return SizingResult(rows, text, results, stopped, not_run)


def _size_quick(out: Path, base: Scenario, conds, scs: dict, service_factor: float, layouts) -> SizingResult:
    rows = []
    for c in conds:
        row, ch = model_row(scs[c.name], c)
        plots.save(plots.torque_figure(theory.theory_curve(scs[c.name]), title=f"{c.name}: semi-analytic roll", model=ch),
                   out / f"torque_{c.name}.png")
        rows += layout_rows(scs[c.name], row, service_factor, layouts)
    text = answer(base, rows) + (" Quick: from the semi-analytic roll (quiltroll.roll_model), no simulation; "
                                 "`quiltroll size` confirms it.")
    _write(out, base, conds, rows, text, service_factor, layouts, [], [], quick=True)
    return SizingResult(rows, text, {}, [], [])


def _write(out: Path, base: Scenario, conds, rows: list[dict], text: str, service_factor: float, layouts,
           stopped: list[str], not_run: list[str], quick: bool = False) -> None:
    """``sizing.csv``, ``sizing.json`` and ``report.md`` of a sizing (``quick``: from the
    semi-analytic roll alone)."""
    with atomic.replacing(out / "sizing.csv") as tmp:
        pd.DataFrame(rows).to_csv(tmp, index=False, float_format="%.6g")
    info = {"answer": text, **({"quick": True} if quick else {}), "service_factor": service_factor,
            "conditions": [asdict(c) for c in conds], "layouts": list(layouts), "rows": rows,
            "interrupted": stopped, "not_run": not_run}
    atomic.write_text(out / "sizing.json", json.dumps(info, indent=2) + "\n")
    _report(out, base, conds, rows, text, service_factor, stopped, not_run, quick=quick)


def _report(out, base, conds, rows, text, service_factor, stopped, not_run, quick: bool = False) -> None:
    cols = [("condition", "condition", ""), ("layout", "layout", ""), ("peak_Nm", "peak [N m]", ".1f"),
            ("peak_1s_Nm", "1 s peak [N m]", ".1f"), ("grid_error_1s_Nm", "grid error [N m]", ".1f"),
            ("design_Nm", "design: 1 s peak + grid error [N m]", ".1f"), ("peak_power_W", "peak power [W]", ".0f"),
            ("theory_peak_Nm", "theory peak [N m]", ".1f"),
            ("model_peak_1s_Nm", "semi-analytic 1 s peak [N m]", ".1f"), ("sim_over_model", "simulation / model", ".2f"),
            ("k_fitted", "fitted k", ".3f"),
            ("motor_torque_Nm", "per motor [N m]", ".1f"), ("motor_kW", "motor [kW]", "g"),
            ("motors", "motors", ""), ("shaft_safety_factor", "shaft safety", ".1f"),
            ("shaft_twist_deg", "twist [deg]", ".2f"), ("edge_lag_mm", "edge lag [mm]", ".0f"), ("holding_Nm", "holding, moving [N m]", ".1f"),
            ("static_holding_Nm", "holding, at rest [N m]", ".1f"),
            ("brake_Nm", "brake per motor [N m]", ".1f"), ("stop", "run ended", "")]
    cut = sweep.cut_short_text(stopped, not_run)
    figs = "\n\n".join(f"![{c.name}](torque_{c.name}.png)" for c in conds if any(r["condition"] == c.name for r in rows))
    report.write(out / "report.md", "Sizing", [
        ("Answer", text + cut),
        ("Table", (f"Service factor {service_factor:g} on the design torque (quick: the semi-analytic roll's 1 s peak, "
                   f"quiltroll.roll_model, no simulation)" if quick else
                   f"Service factor {service_factor:g} on the design torque (the 1 s peak plus its grid error: "
                   f"the change from a companion run on half the rows, quiltroll.grid_error)")
                  + f"; motors from the IEC 60072-1 series through "
                  f"the gearbox's efficiency {base.motor.efficiency:g}; shaft torsion for an evenly spread quilt "
                  f"(quiltroll.sizing).\n\n" + report.md_table(rows, cols)),
        ("Torque per condition", figs or "no condition ran"),
        ("Scenario", report.scenario_block("base", base.dumps())),
        ("Software", report.versions()),
    ])
