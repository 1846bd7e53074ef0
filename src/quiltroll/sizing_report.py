"""The sizing's answer and files: the opening paragraph (the design, what governs it, whether the
re-simulation confirmed it), ``sizing.csv`` (one design per layout), ``conditions.csv``,
``sizing.json`` and ``report.md``; for ``--optimise`` the search's front and finalists."""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import pandas as pd

from quiltroll import atomic, conditions, motors, report, runfolder, sweep
from quiltroll.drive_design import NAMES, Design, tube_name

CRITERIA = {"thermal": "thermal duty (RMS torque)",
            "overload": "peak torque (rated; 1.6 x rated for 15 s only for a peak that neither recurs nor lasts longer)",
            "breakdown": "breakdown torque at the lowest voltage",
            "starting": "restart torque at the lowest voltage and the worm's friction at rest",
            "gear_duty": "gearbox duty (service factor x RMS, AGMA 6034 rating)",
            "gear_peak": "gearbox peak (AGMA 6034 rating)", "gear_stall": "gearbox at a stall (momentary rating)",
            "strength": "shaft strength", "twist": "shaft twist (edge lag)", "brake": "brake size"}


def best(designs: dict[str, Design | None]) -> Design | None:
    """The feasible design of least cost (then least power, the lighter tube, the layout's order)."""
    ok = [d for d in designs.values() if d is not None and d.feasible]
    return min(ok, key=lambda d: (d.cost, d.installed_kW, d.tube_mass_kg)) if ok else None


def describe(sc, d: Design) -> str:
    """A design in one sentence's worth of words."""
    sz = sc.sizing
    lock = ("self-locking at rest and running" if d.gear.locks_dynamic else
            "self-locking at rest only (not while running: keep the brake)" if d.gear.locks_static else "not self-locking")
    sh = d.shaft
    stall = (f": the motor{'s stall' if d.motors > 1 else ' stalls'} at {sh['stall_Nm']:.0f} N m, the breakdown "
             f"torque, before {sh['stalls_in']}'s load is driven" if sh.get("stalls_in") else "")
    twist = (f", twist {sh['twist_deg_per_m']:.2f} deg/m, edge lag {sh['edge_lag_mm']:.0f} mm ({d.checks['twist'][1]})"
             if "twist" in d.checks else "")
    return (f"{d.motors} x {d.motor.power_W / 1e3:g} kW motor{'s' if d.motors > 1 else ''} ({NAMES[d.layout]}), "
            f"{sz.poles}-pole {sz.supply_hz:g} Hz at {d.motor_speed_rpm:.0f} r/min, gearbox {d.gear.describe()}, "
            f"{lock}, output {motors.rpm(d.output_speed_rad_s):.2f} r/min; shaft {tube_name(d.tube)}, least safety "
            f"factor {sh['shaft_safety_factor']:.2f} ({d.checks['strength'][1]}{stall}){twist}; brake "
            f"{d.brake_Nm:g} N m at the motor (needs {d.brake_required_Nm:.3g} N m, {d.brake_case})")


def governing_text(d: Design) -> str:
    m = d.motor.governing
    shaft = max(("strength", "twist"), key=lambda k: d.checks.get(k, (0.0, ""))[0])
    return (f"the motor is governed by its {CRITERIA[m]} in {d.checks[m][1]} ({d.checks[m][0]:.0%} of rated), "
            f"the shaft by its {CRITERIA[shaft].replace('shaft ', '')} in {d.checks[shaft][1]} "
            f"({d.checks[shaft][0]:.0%} of the limit)")


def _cases_text(sc, crow: list[dict]) -> str:
    op = [r["condition"] for r in crow if r.get("operating", True)]
    other = [r["condition"] for r in crow if not r.get("operating", True)]
    return (f" The motor is sized for the operating conditions ({', '.join(op)})"
            + (f"; {', '.join(other)} size{'s' if len(other) == 1 else ''} the shaft's strength and the brake only"
               if other else "") + ".")


def stopped_text(crow: list[dict], stopped, not_run, companion: str) -> str:
    """The opening of a sizing stopped before it finished (empty if it was not): what ran to its
    end, what was stopped part way, what never ran, in the user's words; the conditions'
    companions (names ending in ``companion``) are counted with their condition."""
    if not stopped and not not_run:
        return ""
    own = lambda names: sorted(n for n in names if not n.endswith(companion))  # noqa: E731
    half = lambda names: sorted(n.removesuffix(companion) for n in names if n.endswith(companion))  # noqa: E731
    cut, never = own(stopped), own(not_run)
    done = [r["condition"] for r in crow if r["condition"] not in cut and r["condition"] not in never]
    short = half(stopped) + half(not_run)
    parts = ([f"ran to its end: {', '.join(done)}"] if done else []) + (
        [f"stopped part way: {', '.join(cut)}"] if cut else []) + ([f"not run: {', '.join(never)}"] if never else []) + (
        [f"the grid-error companion (half the rows) not finished: {', '.join(short)}"] if short else [])
    return ("**Not an answer: this sizing was stopped before it finished** (cancelled, or interrupted); "
            + "; ".join(parts) + ". Run it again to the end for a design. On what ran alone: ")


def answer(sc, designs: dict, crow: list[dict], confirm: dict | None, quick: bool = False, opening: str = "") -> str:
    """The opening paragraph (``quick``: the loads on another tube came from the semi-analytic roll
    again, not from a simulation; ``opening``: :func:`stopped_text` of a sizing stopped part way,
    which then comes first and is no answer)."""
    if opening:
        return opening + _on_what_ran(sc, designs, crow)
    d = best(designs)
    if d is None:
        if not crow:
            return "No condition ran past its start-up: nothing to size." + _unfinished(crow)
        return ("No design meets every limit with the layouts, the gearbox and the tubes allowed. "
                + shortfalls(designs) + _unfinished(crow))
    text = f"For this greenhouse: {describe(sc, d)}; {governing_text(d)}." + _cases_text(sc, crow) + _two_methods(crow)
    if confirm is not None:
        steps = "; ".join(f"on the {r['tube']} tube for {', '.join(r['rerun'])}" for r in confirm["rounds"])
        again = "Recomputed by the semi-analytic roll" if quick else "Simulated again"
        if confirm["confirmed"]:
            text += f" {again} {steps}: confirmed."
        else:
            f = confirm["first"]
            text += (f" {again} {steps}: the first pick ({f.motors} x {f.motor.power_W / 1e3:g} kW, "
                     f"{NAMES[f.layout]}, {tube_name(f.tube)}) fell short on its own tube's loads and the design "
                     f"above replaced it" + ("." if confirm["settled"] else
                                            "; its own tube was not simulated (the rounds ran out)."))
    elif d.tube.series == "given":
        text += " The design keeps the simulated tube: no second simulation needed."
    return text + _unfinished(crow)


def _on_what_ran(sc, designs: dict, crow: list[dict]) -> str:
    """The design a stopped sizing's partial loads would give, worded as no answer."""
    d = best(designs)
    if not crow:
        return "no condition ran past its start-up."
    if d is None:
        return "no design meets every limit." + _unfinished(crow)
    return (f"{d.motors} x {d.motor.power_W / 1e3:g} kW ({NAMES[d.layout]}) on {tube_name(d.tube)}, not confirmed."
            + _unfinished(crow))


def unchecked(sc, conds) -> str:
    """A sentence naming the kinds of condition (dry, wet, snow, icy) that none sized was, or ''."""
    missing = conditions.kinds_unchecked(sc, list(conds))
    return (f" Not checked: {', '.join(missing)} (no condition of {'that kind' if len(missing) == 1 else 'those kinds'} "
            "was sized; add it to --conditions).") if missing else ""


def shortfalls(designs: dict) -> str:
    """Each layout's failed limits, worst first (a utilisation over 1: by how much it falls short)."""
    parts = []
    for lay, d in designs.items():
        if d is None:
            continue
        if d.motor is None:
            parts.append(f"{NAMES[lay]}: no motor of the series is large enough")
            continue
        bad = sorted(((u, k, case) for k, (u, case) in d.checks.items() if u > 1.0 + 1e-9), reverse=True)
        if d.brake_Nm is None:
            bad.append((math.inf, "brake", d.brake_case))
        parts.append(f"{NAMES[lay]} ({d.motors} x {d.motor.power_W / 1e3:g} kW, {tube_name(d.tube)}): "
                     + ", ".join(f"{CRITERIA[k]} {u:.2f} x its limit ({case})" if math.isfinite(u)
                                 else f"no brake size holds {case}'s torque" for u, k, case in bad))
    return "Shortfalls: " + "; ".join(parts) + "." if parts else ""


def _two_methods(crow: list[dict]) -> str:
    """A sentence with the simulated 1 s peaks over the semi-analytic roll's (issue 17's check)."""
    ratios = [r["sim_over_model"] for r in crow if r.get("sim_over_model") is not None]
    if not ratios:
        return ""
    span = f"{min(ratios):.2f}" if max(ratios) - min(ratios) < 0.005 else f"{min(ratios):.2f}-{max(ratios):.2f}"
    return f" Check by a second method: the simulated 1 s peaks are {span} x the semi-analytic roll's."


def _unfinished(rows: list[dict]) -> str:
    """A sentence naming the conditions whose roll-up and release did not run to the end (their
    figures cover only the part that ran), or ''."""
    cut = {r["condition"]: r["stop"] for r in rows if not r.get("released")}
    if not cut:
        return ""
    return (" Not finished, so their figures cover only the part that ran: "
            + "; ".join(f"{name}: {report.stop_words(why)}" for name, why in cut.items()) + ".")


COND_COLS = [("condition", "condition", ""), ("areal_density_kg_m2", "quilt [kg/m^2]", ".1f"),
             ("peak_Nm", "peak [N m]", ".0f"), ("peak_1s_Nm", "1 s peak [N m]", ".0f"),
             ("grid_error_1s_Nm", "grid error [N m]", ".0f"), ("design_Nm", "design [N m]", ".0f"), ("design_from", "design from", ""),
             ("rms_Nm", "RMS [N m]", ".0f"), ("mean_Nm", "mean [N m]", ".0f"), ("start_Nm", "start [N m]", ".0f"),
             ("climb_s", "climb [s]", ".1f"), ("roll_up_s", "roll-up [s]", ".0f"),
             ("theory_peak_Nm", "Eq. 13 peak [N m]", ".0f"), ("model_peak_1s_Nm", "semi-analytic 1 s peak [N m]", ".0f"),
             ("holding_Nm", "holding, moving [N m]", ".0f"), ("static_holding_Nm", "holding, at rest [N m]", ".0f"),
             ("stop", "run ended", "")]

DESIGN_COLS = [("layout", "layout", ""), ("motors", "motors", ""), ("motor_kW", "motor [kW]", "g"),
               ("motor_governing", "motor governed by", ""), ("thermal_utilisation", "thermal", ".2f"),
               ("overload_utilisation", "overload", ".2f"), ("breakdown_utilisation", "breakdown", ".2f"),
               ("starting_utilisation", "restart", ".2f"), ("gear_ratio", "ratio", ".0f"),
               ("gear_efficiency", "gear eff.", ".2f"), ("gear_start_efficiency", "eff. from rest", ".2f"),
               ("worm_centre_mm", "worm size [mm]", ".0f"), ("gear_duty_utilisation", "gear duty", ".2f"),
               ("gear_peak_utilisation", "gear peak", ".2f"), ("gear_stall_utilisation", "gear stall", ".2f"),
               ("tube", "tube", ""),
               ("shaft_safety_factor", "shaft safety", ".2f"), ("twist_deg_per_m", "twist [deg/m]", ".2f"),
               ("edge_lag_mm", "edge lag [mm]", ".0f"), ("brake_Nm", "brake at motor [N m]", "g"),
               ("cost", "cost", ".0f"), ("governing", "nearest its limit", "")]


def _method(sc, quick: bool) -> str:
    sz = sc.sizing
    sf = motors.service_factor(sz.hours_per_day, sz.load_class)
    return (("Loads from the semi-analytic roll (quiltroll.roll_model), no simulation. " if quick else
             "Loads from the simulations; the design torque is the 1 s peak plus its grid error (a companion on "
             "half the rows), or the semi-analytic band's top where that is larger. ")
            + f"Motor: rated torque through the gearbox covers the roll-up's RMS torque, "
            f"the design peak (within 1.6 x rated, IEC 60034-1's 15 s, only where it neither recurs every turn nor "
            f"lasts longer), breakdown ({sc.motor.breakdown_factor:g} x rated) "
            f"and the restart within locked-rotor torque at the worm's efficiency from rest (friction "
            f"{sz.worm_friction_static:g}): {sc.motor.locked_rotor_factor:g} x rated, both at {sz.voltage_min:.0%} voltage. Gearbox: each worm stage "
            f"the smallest centre distance whose AGMA 6034 rating carries the AGMA service factor {sf:g} "
            f"({sz.hours_per_day:g} h a day, {sz.load_class} load) x the RMS, the design peak, and a stall within "
            f"{sz.gear_peak_factor:g} x the rating. Utilisations above 1 fail. Shaft: von Mises of torsion and the roll's bending between supports "
            f"{sz.support_spacing_m:g} m apart, against `shaft.min_safety_factor` {sc.shaft.min_safety_factor:g}; the "
            f"twist's edge lag against {sc.shaft.max_edge_lag_m * 1e3:.0f} mm in the operating conditions (docs/assumptions.md, \"Sizing\").")


def write(out: Path, sc, conds, designs: dict, crow: list[dict], text: str, stopped, not_run,
          quick: bool = False, confirm: dict | None = None) -> None:
    rows = [d.row() for d in designs.values() if d is not None]
    with atomic.replacing(out / "sizing.csv") as tmp:
        pd.DataFrame(rows).to_csv(tmp, index=False, float_format="%.6g")
    with atomic.replacing(out / "conditions.csv") as tmp:
        pd.DataFrame(crow).to_csv(tmp, index=False, float_format="%.6g")
    info = {"answer": text, **({"quick": True} if quick else {}), "conditions": [asdict(c) for c in conds],
            "operating": [c.name for c in conds if c.operating], "layouts": list(designs), "rows": rows, "condition_rows": crow,
            "confirm": _confirm_record(confirm),
            "interrupted": stopped, "not_run": not_run}
    atomic.write_text(out / "sizing.json", json.dumps(info, indent=2, default=_plain) + "\n")
    cut = sweep.cut_short_text(stopped, not_run)
    figs = "\n\n".join(f"![{r['condition']}](torque_{r['condition']}.png)" for r in crow)
    report.write(out / "report.md", "Sizing", [
        ("Answer", text + cut),
        ("Designs, one per layout", _method(sc, quick) + "\n\n" + report.md_table(rows, DESIGN_COLS)),
        ("Conditions", report.md_table(crow, COND_COLS)),
        ("Torque per condition", figs or "no condition ran"),
        ("Scenario", report.scenario_block("base", runfolder.folder_scenario(out, sc))),
        ("Software", report.versions()),
    ])


def _confirm_record(confirm: dict | None) -> dict | None:
    """What the second simulations did, for ``sizing.json``."""
    if confirm is None:
        return None
    return ({k: confirm[k] for k in ("confirmed", "settled", "rerun", "tube", "rows")}
            | {"rounds": [{k: r[k] for k in ("tube", "rerun", "before", "rows")} for r in confirm["rounds"]]})


def _plain(x):
    return None if isinstance(x, float) and not math.isfinite(x) else str(x)


def optimise_answer(sc, found: dict, confirms: list[dict]) -> str:
    """The opening paragraph of ``--optimise``: the winner, the runner-up and why it lost, and what
    the simulations found."""
    fin = found["finalists"]
    if not fin:
        return f"No design of the {found['evaluated']} searched meets every limit."
    w = fin[0]
    text = (f"Least cost of {found['evaluated']} designs ({len(found['feasible'])} meet every limit; semi-analytic "
            f"roll): {describe(sc, w)}; cost {w.cost:.0f} ({w.installed_kW:g} kW, {w.tube_mass_kg:.0f} kg of tube).")
    if len(fin) > 1:
        r = fin[1]
        why = (f"it lost by {r.cost - w.cost:.1f} ({r.installed_kW - w.installed_kW:+g} kW, "
               f"{r.tube_mass_kg - w.tube_mass_kg:+.0f} kg)" if r.cost - w.cost > 1e-6 else
               f"it costs the same and lost on margin: its nearest limit is at {r.governing_utilisation:.0%} "
               f"({'{} in {}'.format(*r.governing)}), the winner's at {w.governing_utilisation:.0%}")
        text += (f" Runner-up: {r.motors} x {r.motor.power_W / 1e3:g} kW ({NAMES[r.layout]}, {r.gear.family}, "
                 f"{tube_name(r.tube)}), cost {r.cost:.0f}: {why}.")
    for c in confirms:
        s, d = c["simulated"], c["design"]
        verdict = "meets every limit" if s.feasible else "falls short: " + ", ".join(
            f"{k} {u:.2f} ({case})" for k, (u, case) in s.checks.items() if u > 1.0)
        text += (f" Simulated ({', '.join(c['rerun'])}) on {tube_name(d.tube)}, {NAMES[d.layout]}: the "
                 f"{d.motors} x {d.motor.power_W / 1e3:g} kW design {verdict}.")
    return text


def write_search(out: Path, sc, conds, found: dict, confirms: list[dict], text: str) -> None:
    rows = [d.row() for d in found["feasible"]]
    with atomic.replacing(out / "designs.csv") as tmp:
        pd.DataFrame([d.row() for d in found["designs"]]).to_csv(tmp, index=False, float_format="%.6g")
    front = [d.row() for d in found["pareto"]]
    fin = [d.row() for d in found["finalists"]]
    sims = [dict(c["simulated"].row(), simulated=", ".join(c["rerun"])) for c in confirms]
    with atomic.replacing(out / "sizing.csv") as tmp:
        pd.DataFrame(fin).to_csv(tmp, index=False, float_format="%.6g")
    info = {"answer": text, "optimise": True, "conditions": [asdict(c) for c in conds], "rows": fin,
            "pareto": front, "simulated": sims, "evaluated": found["evaluated"], "feasible": len(rows),
            "rolls": found["rolls"], "roll_s": found["roll_s"], "design_s": found["design_s"]}
    atomic.write_text(out / "sizing.json", json.dumps(info, indent=2, default=_plain) + "\n")
    per = 1e3 * found["design_s"] / max(1, found["evaluated"])
    report.write(out / "report.md", "Sizing: the search", [
        ("Answer", text),
        ("Search", f"{found['evaluated']} designs (layout x gearbox family x tube, each with its smallest motor) on "
                   f"{found['rolls']} semi-analytic rolls ({found['roll_s']:.1f} s); the designs themselves took "
                   f"{per:.2f} ms each. " + _method(sc, True)),
        ("Pareto front (installed power against tube mass)", report.md_table(front, DESIGN_COLS)),
        ("Finalists (semi-analytic roll at full resolution)", report.md_table(fin, DESIGN_COLS)),
        ("Finalists simulated", ("Each finalist's governing conditions simulated on its tube (no companion: "
                                 "no grid error); the other conditions keep the model's loads.\n\n"
                                 + report.md_table(sims, DESIGN_COLS)) if sims else "not simulated (--quick)"),
        ("Scenario", report.scenario_block("base", runfolder.folder_scenario(out, sc))),
        ("Software", report.versions()),
    ])
