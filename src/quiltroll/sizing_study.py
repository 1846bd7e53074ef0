"""``quiltroll size``: every operating condition of a greenhouse, simulated (roll-up, then release)
through the process pool or Dask, and a design for each drive layout judged against every limit
(:mod:`quiltroll.drive_design`). Where the chosen design needs a heavier tube than the one
simulated, the conditions that govern it are simulated again on that tube, and the design is
confirmed or stepped up. ``--optimise`` searches every layout, gearbox and tube on the
semi-analytic roll first (:mod:`quiltroll.design_search`).

The quilt's torque does not depend on where the drive enters the shaft (the reduced model carries
the whole width), so each condition is simulated once per tube; the layouts then differ in how
many motors share it and in the shaft's torsion (:func:`quiltroll.sizing.shaft_load`).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

from quiltroll import (atomic, conditions, design_search, drive_design, grid_error, plots, runfolder, sizing,
                       sizing_report, sweep, theory)
from quiltroll.errors import ScenarioError
from quiltroll.result import Result
from quiltroll.scenario import Scenario
from quiltroll.sizing_loads import (case_loads, condition_row, design_torque, model_row, tube_suffix, under,
                                    with_grid_error)


@dataclass
class SizingResult:
    """``rows`` one design per layout (``sizing.csv``), ``conditions`` one row per condition (its
    figures), ``answer`` the opening paragraph, ``results`` each simulation, ``interrupted`` /
    ``not_run`` the cases a stop request cut short, ``search`` the optimiser's report (or None)."""

    rows: list[dict]
    answer: str
    results: dict[str, Result]
    interrupted: list[str] = field(default_factory=list)
    not_run: list[str] = field(default_factory=list)
    conditions: list[dict] = field(default_factory=list)
    search: dict | None = None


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


def _check(base: Scenario, conds, layouts) -> None:
    bad = [n for n in layouts if n not in sizing.LAYOUTS]
    if bad:
        raise ScenarioError("--layouts", f"must name layouts of {', '.join(sizing.LAYOUTS)}; got {', '.join(bad)}")
    if not any(c.operating for c in conds):
        raise ScenarioError("conditions", f"at least one condition sized must be operating (conditions.NAME.operating "
                                          f"= true) to size the motor; none of {', '.join(c.name for c in conds)} is")


def size(out_dir: str | Path, base: Scenario, conds: list[conditions.Condition], jobs: int = 1,
         duration_s: float | None = None, scheduler: str | None = None, should_stop=None, on_done=None,
         progress=None, pool=None, layouts: tuple[str, ...] = sizing.LAYOUTS, quick: bool = False,
         optimise: bool = False) -> SizingResult:
    """Simulate ``base`` under each condition (roll-up, then release), design each layout and write
    ``sizing.csv`` (the designs), ``conditions.csv``, ``sizing.json``, ``report.md`` and one torque
    figure per condition into ``out_dir`` (each condition's run in ``out_dir/NAME/``). The
    conditions run as :func:`quiltroll.sweep.run_many` runs them (``jobs``, ``pool``,
    ``scheduler``, ``should_stop``, ``on_done``, ``progress``). ``quick``: from the semi-analytic
    roll alone, in seconds. ``optimise``: search every layout, gearbox and tube on the semi-analytic
    roll, then simulate the winner and the runner-up (not with ``quick``). Every condition and
    layout is checked before anything runs or the folder is touched."""
    _check(base, conds, layouts)
    scs = {c.name: under(base, c) for c in conds}
    out = atomic.begin(out_dir)
    run = dict(jobs=jobs, duration_s=duration_s, scheduler=scheduler, should_stop=should_stop, on_done=on_done,
               progress=progress, pool=pool)
    if optimise:
        return _size_optimise(out, base, conds, scs, layouts, quick, run)
    if quick:
        return _size_quick(out, base, conds, scs, layouts)
    # each condition's companion on half the rows: the grid error of its 1 s peak
    coarse = {f"{name}{COMPANION}": grid_error.companion(sc) for name, sc in scs.items()}
    coarse = {k: v for k, v in coarse.items() if v is not None}
    results = sweep.run_many(scs | coarse, **run)
    stopped, not_run = sweep.cut_short(scs | coarse, results)
    crow = _condition_rows(out, conds, scs, coarse, results)
    errs = {r["condition"]: r["grid_error_1s_Nm"] for r in crow}

    def simulate(t, names):  # the first pass's grid error carried over
        return _on_tube(out, base, conds, t, names, run, results, grid_errors=errs)

    loads = case_loads(crow)
    if not loads:  # no condition ran past its start-up
        designs, confirm = {}, None
    elif stopped or not_run:  # cut short: judged on what ran, no second simulations
        designs, confirm = {lay: drive_design.lightest(base, loads, lay) for lay in layouts}, None
    else:
        designs, confirm = _settle(base, crow, layouts, simulate)
    opening = sizing_report.stopped_text(crow, stopped, not_run, COMPANION)
    text = sizing_report.answer(base, designs, crow, confirm, opening=opening) + sizing_report.unchecked(base, conds)
    sizing_report.write(out, base, conds, designs, crow, text, stopped, not_run, confirm=confirm)
    return SizingResult([d.row() for d in designs.values() if d], text, results, stopped, not_run, crow)


def _condition_rows(out: Path, conds, scs: dict, coarse: dict, results: dict, suffix: str = "",
                    grid_errors: dict | None = None) -> list[dict]:
    """Each condition's row from its simulation, its run folder written (``suffix`` on its name);
    the grid error from its companion, or from ``grid_errors`` (condition -> N m) carried over."""
    rows = []
    for c in conds:
        name = c.name + suffix
        if name not in results:
            continue
        res, sc = results[name], scs[c.name]
        runfolder.write(out / name, sc, res, title=name, snapshots=None)
        with atomic.replacing(out / f"torque_{name}.png") as tmp:  # the run folder's figure, beside the table
            shutil.copyfile(out / name / "torque.png", tmp)
        key = f"{c.name}{COMPANION}"
        coarse_row = condition_row(coarse[key], c, results[key]) if key in results and key in coarse else None
        row = with_grid_error(condition_row(sc, c, res), coarse_row, sc.n_rows,
                              coarse[key].n_rows if key in coarse else None)
        if grid_errors is not None and grid_errors.get(c.name) is not None and row["peak_1s_Nm"] is not None:
            row.update(grid_error_1s_Nm=grid_errors[c.name], **design_torque(row, grid_errors[c.name]))
        rows.append(row)
    return rows


def _on_tube(out: Path, base: Scenario, conds, t, names, run: dict, results: dict,
             grid_errors: dict | None = None) -> list[dict]:
    """The conditions ``names`` simulated on tube ``t`` (:func:`quiltroll.sizing_loads.tube_suffix`
    on their names), their run folders written and their rows returned. ``results`` holds the
    runs so far: a run already in it is not run again, and the new ones are added to it."""
    again = [c for c in conds if c.name in names]
    suffix = tube_suffix(t)
    sub = {c.name: under(base, c, t) for c in again}
    todo = {c.name + suffix: sub[c.name] for c in again if c.name + suffix not in results}
    if todo:
        results.update(sweep.run_many(todo, **run))
    return _condition_rows(out, again, sub, {}, results, suffix=suffix, grid_errors=grid_errors)


ROUNDS = 3
"""At most this many second simulations, each on the tube the best design then needs."""


def _overlay(rows: list[dict], new: list[dict]) -> list[dict]:
    by = {r["condition"]: r for r in rows} | {r["condition"]: r for r in new}
    return list(by.values())


def _settle(base: Scenario, crow: list[dict], layouts, simulate) -> tuple[dict, dict | None]:
    """Each layout's design, with the best one judged on loads simulated on its own tube.

    The first pass judges every layout on the given tube's loads. While the best design needs a
    tube whose loads were not simulated, the conditions that govern it (and its brake) are
    simulated on that tube (``simulate(tube, names)`` -> their rows), and every layout's design on
    that tube is judged again on them: kept if it still meets every limit (its motor re-picked),
    else moved to the lightest heavier tube that does. At most :data:`ROUNDS` times. Returns the
    designs and what the rounds did (None where the given tube carries the best design)."""
    key = drive_design.tube_name
    designs = {lay: drive_design.lightest(base, case_loads(crow), lay) for lay in layouts}
    first = sizing_report.best(designs)
    if first is None or first.tube.series == "given":
        return designs, None
    loads_on, rounds = {}, []
    for _ in range(ROUNDS):
        b = sizing_report.best(designs)
        if b is None or b.tube.series == "given" or key(b.tube) in loads_on:
            break
        names = {case for _, case in b.checks.values()} | {b.brake_case}
        new = simulate(b.tube, names)
        loads_on[key(b.tube)] = case_loads(_overlay(crow, new))
        rounds.append({"tube": key(b.tube), "rerun": sorted(r["condition"] for r in new), "rows": new,
                       "before": f"{b.motors} x {b.motor.power_W / 1e3:g} kW, {drive_design.NAMES[b.layout]}"})
        for lay, d in designs.items():
            if d is None or key(d.tube) != key(b.tube):
                continue
            loads = loads_on[key(b.tube)]
            again = drive_design.evaluate(base, loads, lay, d.gear.family, d.tube)
            designs[lay] = again if again.carries else drive_design.lightest(base, loads, lay, given_first=False)
    last = sizing_report.best(designs)
    same = (last is not None and (last.layout, key(last.tube), last.motor.power_W)
            == (first.layout, key(first.tube), first.motor.power_W))
    return designs, {"confirmed": same, "rounds": rounds, "first": first,
                     "settled": last is not None and key(last.tube) in loads_on,
                     "rerun": sorted({n for r in rounds for n in r["rerun"]}), "tube": key(first.tube),
                     "rows": [row for r in rounds for row in r["rows"]]}


def _size_quick(out: Path, base: Scenario, conds, scs: dict, layouts) -> SizingResult:
    crow = []
    for c in conds:
        row, ch = model_row(scs[c.name], c)
        plots.save(plots.torque_figure(theory.theory_curve(scs[c.name]), title=f"{c.name}: semi-analytic roll", model=ch),
                   out / f"torque_{c.name}.png")
        crow.append(row)

    def simulate(t, names):  # the semi-analytic roll again, on the tube
        return [model_row(under(base, c, t), c)[0] for c in conds if c.name in names]

    designs, confirm = _settle(base, crow, layouts, simulate)
    text = sizing_report.answer(base, designs, crow, confirm, quick=True) + sizing_report.unchecked(base, conds) + (
        " Quick: from the semi-analytic roll (quiltroll.roll_model), no simulation; `quiltroll size` confirms it.")
    sizing_report.write(out, base, conds, designs, crow, text, [], [], quick=True, confirm=confirm)
    return SizingResult([d.row() for d in designs.values() if d], text, {}, [], [], crow)


def _size_optimise(out: Path, base: Scenario, conds, scs: dict, layouts, quick: bool, run: dict) -> SizingResult:
    """The search (:func:`quiltroll.design_search.search`); unless ``quick``, each finalist's
    governing conditions (and its brake's) simulated on its tube and the finalist judged on them,
    the other conditions keeping the model's rows. These runs have no companion: their 1 s peaks
    carry no grid error."""
    found = design_search.search(base, conds, layouts)
    results, confirms = {}, []
    if not quick:
        for d in found["finalists"]:  # the runs of a tube both finalists share run once
            names = {case for _, case in d.checks.values()} | {d.brake_case}
            rows = _on_tube(out, base, conds, d.tube, names, run, results)
            loads = case_loads(_overlay(found["loads_rows"][drive_design.tube_name(d.tube)], rows))
            check = drive_design.evaluate(base, loads, d.layout, d.gear.family, d.tube, power_W=d.motor.power_W)
            confirms.append({"design": d, "simulated": check, "rerun": [r["condition"] for r in rows], "rows": rows})
    text = sizing_report.optimise_answer(base, found, confirms) + sizing_report.unchecked(base, conds)
    sizing_report.write_search(out, base, conds, found, confirms, text)
    return SizingResult([d.row() for d in found["finalists"]], text, results, [], [], search=found)
