"""Studies: the paper's Table 2 and discretisation convergence, their tables, findings and reports.

Each study defines its cases, runs them through :func:`quiltroll.sweep.run_many` (``jobs``,
``pool``, ``scheduler``, ``should_stop``, ``on_done``, ``progress``) and writes every case's run
folder (:func:`quiltroll.runfolder.write`), its figures, a CSV table and ``report.md``.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from quiltroll import atomic, plots, report, result, runfolder, sweep, theory
from quiltroll.pool import CasePool
from quiltroll.presets.table2 import STUDIES, TABLE2
from quiltroll.result import Result
from quiltroll.scenario import Scenario

SMOOTH_S = 2.0
"""Window [s] of the centred moving mean used for the 'smoothed peak' (removes fragment ripple)."""

PAPER_PEAK_SLOPE_DEG = (25.0, 30.0)
PAPER_PEAK_T_S = 15.0
"""The paper's statement on the maximum load: 'emerging at 15 s with a slope of 25 deg to 30 deg'."""


def smoothed(ch: dict, window_s: float = SMOOTH_S) -> np.ndarray:
    """Centred moving mean of ``torque_Nm`` over ``window_s`` [s] (:func:`quiltroll.result.smoothed`)."""
    return result.smoothed(ch, window_s)


def case_row(name: str, res: Result, start_s: float = 3.0) -> dict:
    """Peak, timing and deviation figures of one case (keys carry units).

    Mean ratio and ripple skip the start-up (``start_s``, at most a third of the run).
    """
    ch, s = res.channels, res.summary
    start_s = min(start_s, s.sim_s / 3.0)
    sm = smoothed(ch)
    i = int(np.argmax(sm)) if len(sm) else 0
    on = ch["t_s"] > start_s
    ratio = (float(ch["torque_Nm"][on].mean() / ch["theory_torque_Nm"][on].mean())
             if on.any() and ch["theory_torque_Nm"][on].mean() > 0 else None)
    return {
        "case": name,
        "peak_Nm": s.max_torque_Nm,
        "t_peak_s": s.t_at_max_s,
        "slope_peak_deg": s.slope_at_max_deg,
        "smoothed_peak_Nm": float(sm[i]) if len(sm) else None,
        "peak_1s_Nm": float(smoothed(ch, 1.0).max()) if len(sm) else None,
        "t_smoothed_peak_s": float(ch["t_s"][i]) if len(sm) else None,
        "slope_smoothed_peak_deg": float(ch["slope_deg"][i]) if len(sm) else None,
        "theory_peak_Nm": s.max_theory_torque_Nm,
        "theory_slope_peak_deg": float(ch["slope_deg"][int(np.argmax(ch["theory_torque_Nm"]))]) if len(sm) else None,
        "mean_Nm": s.mean_torque_Nm,
        "mean_ratio": ratio,
        "mean_abs_dev_Nm": s.mean_abs_dev_from_theory_Nm,
        "max_abs_dev_Nm": s.max_abs_dev_from_theory_Nm,
        "ripple_std_Nm": float(np.std((ch["torque_Nm"] - ch["theory_torque_Nm"])[on])) if on.any() else None,
        "rollup_s": s.sim_s,
        "stop": s.stop_reason,
        "wall_s": s.wall_s,
    }


def _save_case(out: Path, name: str, sc: Scenario, res: Result, built=None) -> Path:
    """A case's run folder, with its side view and a rendered end-state snapshot (when OpenGL
    works), drawn with ``built`` (the case's model, :func:`quiltroll.sweep.run_many`'s ``models``)."""
    for w in runfolder.write(out / name, sc, res, built, title=name, snapshots=1):
        warnings.warn(f"{name}: {w}", stacklevel=2)
    return out / name


def _pictures(results: dict, out: Path) -> str:
    """Markdown embedding each case's side view and, if rendered, its end-state side snapshot."""
    parts = []
    for name in results:
        snaps = sorted((out / name / "snapshots").glob("snap_side_*.png"))
        side = f" ![{name} end]({name}/snapshots/{snaps[-1].name})" if snaps else ""
        if (out / name / "sideview.png").exists():
            parts.append(f"**{name}**\n\n![{name} side view]({name}/sideview.png){side}")
    return "\n\n".join(parts) or "no states kept"


@dataclass
class StudyResult:
    """A finished study: per-case results, the summary table, findings, the report's path."""

    results: dict[str, Result]
    table: pd.DataFrame
    findings: list[dict]
    report_path: Path
    wall_s: float
    interrupted: list[str] = field(default_factory=list)
    """Cases stopped while running (``stop_reason = "interrupted"``)."""
    not_run: list[str] = field(default_factory=list)
    """Cases a stop request kept from starting."""


def table2(out_dir: str | Path, base: Scenario, jobs: int = 1, duration_s: float | None = None,
           scheduler: str | None = None, should_stop=None, on_done=None, progress=None,
           pool: CasePool | None = None) -> StudyResult:
    """The paper's Table 2: four working conditions (overlays on ``base``), Fig. 9, findings, report.

    The cases run as :func:`quiltroll.sweep.run_many` runs them (``jobs``, ``pool``, ``scheduler``, ``on_done``,
    ``progress``). Cut short by ``should_stop``, it reports the cases it has; a finding needs both
    of its cases run to the end."""
    wall0 = time.perf_counter()
    scenarios = {name: base.replace(**overlay) for name, overlay in TABLE2.items()}
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    models: dict = {}
    results = sweep.run_many(scenarios, jobs=jobs, duration_s=duration_s, scheduler=scheduler, should_stop=should_stop,
                       on_done=on_done, progress=progress, pool=pool, models=models)
    stopped, not_run = sweep.cut_short(scenarios, results)
    rows = []
    for name, res in results.items():
        _save_case(out, name, scenarios[name], res, models[name])
        plots.save(plots.torque_figure(res.channels, title=f"Fig. 9 — {name}",
                                       theory=theory.theory_curve(scenarios[name])), out / f"fig9_{name}.png")
        q = scenarios[name].quilt
        rows.append({"thickness_cm": q.thickness_m * 100, "length_cm": q.length_m * 100, **case_row(name, res)})
    # no rows when stopped before any case started (its cases waiting in a shared pool)
    table = pd.DataFrame(rows, columns=None if rows else ["thickness_cm", "length_cm", "case"])
    with atomic.replacing(out / "table2.csv") as tmp:
        table.to_csv(tmp, index=False, float_format="%.4g")
    plots.save(plots.overlay_figure({n: r.channels for n, r in results.items()}, smoothed,
                                    title="Fig. 9 — load curves of Table 2 (smoothed over 2 s) and theory"),
               out / "fig9_overlay.png")
    findings = _table2_findings(table, set(stopped) | set(not_run))
    wall = time.perf_counter() - wall0
    path = _table2_report(out, base, scenarios, results, table, findings, sweep.workers(jobs, pool), wall, stopped,
                          not_run)
    return StudyResult(results=results, table=table, findings=findings, report_path=path, wall_s=wall,
                       interrupted=stopped, not_run=not_run)


def _table2_findings(table: pd.DataFrame, incomplete: set[str] = frozenset()) -> list[dict]:
    t = table.set_index("case") if len(table) else table
    out = []
    for study, (ref, varied) in STUDIES.items():
        if {ref, varied} & set(incomplete):
            continue
        greater = varied if study == "thickness" else ref
        smaller = ref if study == "thickness" else varied
        what = "thicker (2.0 cm)" if study == "thickness" else "longer (300 cm)"
        for col, label in (("peak_Nm", "simulated peak"), ("smoothed_peak_Nm", "smoothed peak"),
                           ("theory_peak_Nm", "theory peak")):
            a, b = t.loc[greater, col], t.loc[smaller, col]
            known = all(v is not None and math.isfinite(v) for v in (a, b))
            # no figure (a run too short to pass its start-up ramp): the claim is not judged
            out.append({"study": study, "claim": f"{what} quilt gives the greater maximum load", "measure": label,
                        "greater_case": greater, "value_Nm": a if known else None, "other_Nm": b if known else None,
                        "holds": bool(a > b) if known else "no data"})
    return out


def _table2_report(out, base, scenarios, results, table, findings, jobs, wall, stopped=(), not_run=()) -> Path:
    cols = [("case", "case", ""), ("thickness_cm", "thickness [cm]", ".1f"), ("length_cm", "length [cm]", ".0f"),
            ("peak_Nm", "peak [N m]", ".2f"), ("t_peak_s", "t at peak [s]", ".1f"),
            ("slope_peak_deg", "slope at peak [deg]", ".1f"), ("smoothed_peak_Nm", "smoothed peak [N m]", ".2f"),
            ("t_smoothed_peak_s", "t [s]", ".1f"), ("slope_smoothed_peak_deg", "slope [deg]", ".1f"),
            ("theory_peak_Nm", "theory peak [N m]", ".2f"), ("theory_slope_peak_deg", "theory peak slope [deg]", ".1f"),
            ("mean_abs_dev_Nm", "mean abs dev [N m]", ".2f"),
            ("max_abs_dev_Nm", "max abs dev [N m]", ".2f"), ("mean_ratio", "mean sim/theory", ".3f"),
            ("rollup_s", "roll-up [s]", ".1f"), ("wall_s", "wall [s]", ".0f")]
    fcols = [("study", "study", ""), ("claim", "paper's claim", ""), ("measure", "measure", ""),
             ("value_Nm", "greater case [N m]", ".2f"), ("other_Nm", "other [N m]", ".2f"), ("holds", "holds", "")]
    rows = table.to_dict("records")
    slopes = [r["slope_smoothed_peak_deg"] for r in rows] or [float("nan")]
    times = [r["t_smoothed_peak_s"] for r in rows] or [float("nan")]
    lo, hi = PAPER_PEAK_SLOPE_DEG
    # where the quasi-static roll of the first case is at the paper's time, at this scenario's speed
    first = next(iter(scenarios))
    speed = scenarios[first].drive.speed_deg_s
    curve = theory.theory_curve(scenarios[first])
    rolled, slope = (float(np.interp(PAPER_PEAK_T_S, curve["t_s"], curve[k])) for k in ("rolled_length_m", "slope_deg"))
    there = (f"not {lo:.0f}-{hi:.0f} deg: a peak at {PAPER_PEAK_T_S:.0f} s cannot lie at the paper's slope here"
             if not lo <= slope <= hi else f"within the paper's {lo:.0f}-{hi:.0f} deg")
    where = (f"The paper puts the maximum load 'on the top of the greenhouse', at {PAPER_PEAK_T_S:.0f} s and a "
             f"slope of {lo:.0f}-{hi:.0f} deg. Here the smoothed peak lies at slopes "
             f"{min(slopes):.1f}-{max(slopes):.1f} deg and times {min(times):.1f}-{max(times):.1f} s. "
             f"At {speed:g} deg/s the shaft has turned {speed * PAPER_PEAK_T_S / 360.0:.1f} revolutions after "
             f"{PAPER_PEAK_T_S:.0f} s: by Eq. 11 the roll of {first} has wound {rolled:.2f} m and lies on a slope of "
             f"{slope:.0f} deg (0: the apron), {there}. At the paper's own drive speed its time axis and "
             "speed are inconsistent (docs/paper.md, item 7). Where the slope at the peak "
             "differs from 25-30 deg, the reason is the balance in Eq. 13 of a growing roll weight and radius "
             "against a falling slope on our assumed arc roof, and the polygon bumps of the coarse grid.")
    ratios = [r["mean_ratio"] for r in rows if r.get("mean_ratio") == r.get("mean_ratio")] or [float("nan")]
    versus = "above" if min(ratios) > 1.0 else "below" if max(ratios) < 1.0 else "close to"
    differs = (f"Where our result differs from the paper's: the simulated mean load lies {versus} the quasi-static "
               f"theory's (mean sim/theory {min(ratios):.2f}-{max(ratios):.2f} in the table), and the raw peak is set "
               "by once-per-turn bumps (the roll climbing "
               "the step at the quilt's start) and, at the paper's 35 rows, by the polygon of coarse fragments "
               "(see the convergence study and README).")
    figs = "\n\n".join(f"![{n}](fig9_{n}.png)" for n in results)
    sections = [
        ("Summary", f"Four working conditions of Table 2 on the base scenario (resolved below), {jobs} worker(s), "
                    f"wall time {wall:.0f} s. Cases 1 and 3 are the same condition and ran once."
                    + sweep.cut_short_text(stopped, not_run) + "\n\n" + report.md_table(rows, cols)
                    + f"\n\nSmoothed peak: centred {SMOOTH_S:.0f} s moving mean of the drive torque."),
        ("The paper's findings", report.md_table(findings, fcols) + "\n\n" + where + "\n\n" + differs),
        ("Load curves (Fig. 9)", "![overlay](fig9_overlay.png)\n\n" + figs),
        ("Roll-up pictures", _pictures(results, out)),
        ("Scenarios", "\n".join(report.scenario_block(n, results[n].scenario_toml) for n in results)),
        ("Software", report.versions()),
    ]
    return report.write(out / "report.md", "Table 2 study: load curves of the rolling machine", sections)


def convergence(out_dir: str | Path, base: Scenario, rows: tuple[int, ...] = (35, 70, 140),
                timesteps: tuple[float | str, ...] = ("auto", 0.001), gradings: tuple[str, ...] = ("uniform", "roll"),
                columns: int | None = None, jobs: int = 1, duration_s: float | None = None, scheduler: str | None = None,
                should_stop=None, on_done=None, progress=None, pool: CasePool | None = None) -> StudyResult:
    """The base scenario at each row grading x rows x time step; how peak and mean torque converge.

    ``columns``: None (the default) keeps the base's; 1 is one column of full width, exact for a
    quilt uniform across the width (``quiltroll study convergence``'s default); more is the full
    grid of them. Every case is checked before any runs.

    The cases run as :func:`quiltroll.sweep.run_many` runs them; cut short by ``should_stop``, it reports the
    cases it has.

    ``*_change`` columns compare each case with the next coarser one of the same grading and time
    step (refined once: ``rows`` from one entry to the next); ``*_vs_finest`` with the finest. The
    time step is the one asked for (``timestep_s``: "auto" or seconds, as ``--dt``), not the one a
    run used (``dt_ms``): the automatic step moves with the rows where there are bushings.
    """
    wall0 = time.perf_counter()
    asked = {dt: "auto" if dt == "auto" else f"{float(dt):g}" for dt in timesteps}  # as --dt gives it
    cases = {f"{g}_rows{r:03d}_dt{'auto' if dt == 'auto' else f'{float(dt) * 1e3:g}ms'}": (g, r, dt)
             for g in gradings for r in rows for dt in timesteps}
    # columns > 1: the full grid of them (grid = "auto" would build one column of full width)
    if columns is not None:
        base = base.replace(quilt={"columns": columns} | ({"grid": "full"} if columns > 1 else {}))
    scenarios = {name: base.replace(quilt={"rows": r, "row_grading": g}, numerics={"timestep_s": dt})
                 for name, (g, r, dt) in cases.items()}
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    models: dict = {}
    results = sweep.run_many(scenarios, jobs=jobs, duration_s=duration_s, scheduler=scheduler, should_stop=should_stop,
                       on_done=on_done, progress=progress, pool=pool, models=models)
    stopped, not_run = sweep.cut_short(scenarios, results)
    table_rows = []
    for name, res in results.items():
        _save_case(out, name, scenarios[name], res, models[name])
        lengths = scenarios[name].row_lengths_m
        table_rows.append({"grading": scenarios[name].quilt.row_grading, "rows": len(lengths),
                           "timestep_s": asked[cases[name][2]], "dt_ms": res.summary.dt_s * 1e3,
                           "fragment_min_cm": lengths.min() * 100, "fragment_max_cm": lengths.max() * 100,
                           **case_row(name, res)})
    # no rows when stopped before any case started (its cases waiting in a shared pool)
    table = pd.DataFrame(table_rows, columns=None if table_rows else ["grading", "rows", "timestep_s", "dt_ms",
                                                                      "case", "stop"])
    order = {a: i for i, a in enumerate(asked.values())}  # the steps in the order asked
    table = table.sort_values(["grading", "timestep_s", "rows"], ascending=[False, True, True],
                              key=lambda c: c.map(order) if c.name == "timestep_s" else c)
    measures = ("peak_Nm", "peak_1s_Nm", "smoothed_peak_Nm", "mean_Nm")
    for _, grp in table.groupby(["grading", "timestep_s"]):
        finest = grp.iloc[-1]
        for col in measures:
            table.loc[grp.index, f"{col}_vs_finest"] = grp[col] / finest[col] - 1.0
            table.loc[grp.index, f"{col}_change"] = grp[col] / grp[col].shift(1) - 1.0
    with atomic.replacing(out / "convergence.csv") as tmp:
        table.to_csv(tmp, index=False, float_format="%.4g")
    plots.save(plots.convergence_figure(table), out / "convergence.png")
    plots.save(plots.overlay_figure({n: results[n].channels for n in table["case"]}, smoothed,
                                    title="Drive torque by discretisation (smoothed over 2 s)"), out / "curves.png")
    wall = time.perf_counter() - wall0
    cols = [("case", "case", ""), ("rows", "rows", "d"), ("fragment_min_cm", "fragment min [cm]", ".2f"),
            ("fragment_max_cm", "max [cm]", ".2f"), ("timestep_s", "dt asked [s]", ""),
            ("dt_ms", "dt used [ms]", ".3f"), ("peak_Nm", "peak [N m]", ".2f"),
            ("peak_Nm_change", "change", "+.1%"), ("peak_1s_Nm", "1 s peak", ".2f"),
            ("peak_1s_Nm_change", "change", "+.1%"), ("mean_Nm", "mean [N m]", ".3f"),
            ("mean_Nm_change", "change", "+.1%"), ("mean_ratio", "mean sim/theory", ".3f"),
            ("theory_peak_Nm", "theory peak", ".2f"), ("rollup_s", "roll-up [s]", ".1f"), ("wall_s", "wall [s]", ".0f")]
    worst = {}
    for g, grp in table.groupby("grading"):
        last = grp.sort_values("rows").iloc[-1]
        worst[g] = max(abs(last[f"{c}_change"]) for c in ("peak_Nm", "peak_1s_Nm", "mean_Nm")) if len(grp) > 1 else None
    advice = ("'change' is the change from the next coarser case of the same grading and time step. "
              + " ".join(f"{g} rows: the last refinement changed peak, 1 s peak and mean by at most {w:.1%}."
                         for g, w in worst.items() if w is not None and np.isfinite(w))
              + " Choose the discretisation where the next refinement changes them by less than your tolerance.")
    sections = [
        ("Summary", f"Base scenario resolved below; {len(results)} runs on {sweep.workers(jobs, pool)} worker(s), "
                    f"wall {wall:.0f} s."
                    + sweep.cut_short_text(stopped, not_run) + "\n\n"
                    + report.md_table(table.to_dict("records"), cols) + "\n\n" + advice),
        ("Figures", "![convergence](convergence.png)\n\n![curves](curves.png)"),
        ("Roll-up pictures", _pictures({n: results[n] for n in table["case"]}, out)),
        ("Scenarios", "\n".join(report.scenario_block(n, results[n].scenario_toml) for n in table["case"])),
        ("Software", report.versions()),
    ]
    path = report.write(out / "report.md", "Convergence study: fragments and time step", sections)
    return StudyResult(results=results, table=table, findings=[], report_path=path, wall_s=wall,
                       interrupted=stopped, not_run=not_run)
