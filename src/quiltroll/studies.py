"""Studies: many scenarios in a process pool, the paper's Table 2, and discretisation convergence.

:func:`run_many` runs a study's cases serially, in a :class:`quiltroll.pool.CasePool` (its own, or
one shared with other callers such as the web app's jobs) or on a Dask cluster, with a stop
request, a call as each case ends and per-case progress (:class:`CaseProgress`: simulated time,
torque so far). The study functions pass ``jobs``, ``pool``, ``scheduler``, ``should_stop``,
``on_done`` and ``progress`` on to it.

Each study writes every case's full outputs (``CASE/timeseries.csv``, ``summary.json``,
``scenario.toml``, ``torque.png``), its figures, a CSV table and ``report.md``.
"""

from __future__ import annotations

import math
import time
import uuid
import warnings
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from quiltroll import atomic, plots, report, result, theory
from quiltroll.presets.table2 import STUDIES, TABLE2
from quiltroll.errors import ScenarioError
from quiltroll.pool import CasePool
from quiltroll.result import Result
from quiltroll.scenario import Scenario

STATE_INTERVAL_S = 0.5
"""Each case keeps its state about every 0.5 s (``CASE/states.npz``) for its pictures."""

POOL_POLL_S = 0.05
"""Wall time [s] between a pool case's reads of its stop event."""

DASK_POLL_S = 0.5
"""Wall time [s] between a Dask task's reads of the cluster-wide stop event."""

SMOOTH_S = 2.0
"""Window [s] of the centred moving mean used for the 'smoothed peak' (removes fragment ripple)."""

PAPER_PEAK_SLOPE_DEG = (25.0, 30.0)
PAPER_PEAK_T_S = 15.0
"""The paper's statement on the maximum load: 'emerging at 15 s with a slope of 25 deg to 30 deg'."""


@dataclass(frozen=True)
class CaseProgress:
    """Where a running case of :func:`run_many` stands (its ``progress`` callback's argument)."""

    names: list[str]
    """The case's names (those sharing its scenario)."""
    case: int
    """Its number among the distinct scenarios, 1 to ``n_cases``, in the order given."""
    n_cases: int
    t_s: float
    """Simulated time so far [s]."""
    total_s: float
    """Simulated time it runs to at most [s]."""
    torque_Nm: float | None
    """Drive torque at the last record [N m] (None before the first)."""
    peak_Nm: float | None
    """Largest drive torque of the roll-up so far [N m]: after the drive's speed ramp, as the
    summary's ``max_torque_Nm`` (None before)."""


def _simulate(args: tuple[Scenario, float | None, bool], should_stop=None, report=None):
    """One case; ``report(t_s, total_s, torque_Nm, peak_Nm)`` about every simulated half second
    (:class:`CaseProgress`). Its :class:`Result`, or, if the third argument is true, the result
    and the case's built model (for its pictures)."""
    from quiltroll import engine
    from quiltroll.run.summary import rolling_up

    sc, duration, with_model = args
    run = engine.Run(sc, duration_s=duration, keep_states=STATE_INTERVAL_S)
    progress = None
    if report is not None:
        seen = {"n": 0, "peak": None}

        def progress(t_s, total_s):
            rows = run.probe.rows
            n, tq = len(rows["t_s"]), rows["torque_Nm"]
            new = {k: np.asarray(rows[k][seen["n"]:n]) for k in ("t_s", "phase", "torque_Nm")}
            up = new["torque_Nm"][rolling_up(new, sc.numerics.record_interval_s)]
            if len(up):
                seen["peak"] = float(up.max()) if seen["peak"] is None else max(seen["peak"], float(up.max()))
            seen["n"] = n
            report(float(t_s), float(total_s), float(tq[-1]) if n else None, seen["peak"])

    run.advance(progress, should_stop)
    return (run.result(), run.st.b) if with_model else run.result()


def _pool_case(key: str, args, stop_event, progress_queue):
    """A case in a pool worker: None (not run) if its caller was stopped while it waited."""
    if stop_event.is_set():
        return None
    report = None if progress_queue is None else lambda *p: progress_queue.put((key, *p))
    return _simulate(args, _PolledStop(stop_event, POOL_POLL_S), report)


def run_many(scenarios: dict[str, Scenario], jobs: int = 1, duration_s: float | None = None,
             scheduler: str | None = None, should_stop=None, on_done=None, progress=None,
             pool: CasePool | None = None, models: dict | None = None) -> dict[str, Result]:
    """Simulate each named scenario; identical scenarios run once.

    ``jobs > 1`` runs them in a :class:`quiltroll.pool.CasePool` of that many workers (the
    platform's default start method) made for this call; ``pool`` runs them in that pool instead,
    shared with other callers (``jobs`` is then ignored). Either way this call has at most one case
    per worker queued or running, and hands out the next as one ends, so the cases of callers sharing
    a pool take turns. ``scheduler`` (a Dask scheduler address, ``tcp://host:8786``) runs them on
    that Dask cluster instead (``pip install distributed``; the workers need quiltroll installed).
    Results are identical to a serial run either way (MuJoCo is deterministic).

    ``should_stop()`` turning true (a :class:`quiltroll.interrupt.StopRequest`) stops this call's
    running cases at their next record (``stop_reason = "interrupted"``) and starts no more (a
    case waiting in a shared pool's queue never starts): the returned dict then holds only the
    cases that ran (not on Dask). Other callers of a shared pool go on.

    ``on_done(names, result, n_done, n_cases)`` is called as each case ends (the names sharing
    that scenario; on Dask once all have ended), and ``progress(p)`` (a :class:`CaseProgress`)
    about every simulated half second of each running case (not on Dask): a study's progress.
    Both are called in the caller's thread.

    ``models``, a dict, receives each case's built model (name -> :class:`quiltroll.model.Built`,
    from the worker that ran it, without its MjSpec): a study draws its pictures with it instead of
    building the model again.
    """
    unique: dict[str, Scenario] = {}
    key_of: dict[str, str] = {}
    for name, sc in scenarios.items():
        key = sc.dumps()
        key_of[name] = key
        unique.setdefault(key, sc)
    keys = list(unique)
    work = {k: (unique[k], duration_s, models is not None) for k in keys}
    names_of = {k: [n for n in scenarios if key_of[n] == k] for k in keys}
    by_key: dict[str, Result] = {}
    built_of: dict = {}

    def finished(k: str, got) -> None:
        res = got
        if models is not None:
            res, built_of[k] = got
        by_key[k] = res
        if on_done is not None:
            on_done(names_of[k], res, len(by_key), len(keys))

    def reporter(k: str):
        if progress is None:
            return None
        return lambda *p: progress(CaseProgress(names_of[k], keys.index(k) + 1, len(keys), *p))

    if scheduler is not None:
        got = _run_on_dask(scheduler, list(work.values()), should_stop)
        for k, r in zip(keys, got):
            if r is not None:
                finished(k, r)
    elif pool is None and (jobs <= 1 or len(work) == 1):
        for k in keys:
            if should_stop is not None and should_stop():
                break
            finished(k, _simulate(work[k], should_stop, reporter(k)))
    elif pool is None:
        with CasePool(min(jobs, len(work))) as own:
            _run_in_pool(own, work, should_stop, finished, reporter)
    else:
        _run_in_pool(pool, work, should_stop, finished, reporter)
    if models is not None:
        models.update({name: built_of[key_of[name]] for name in scenarios if key_of[name] in built_of})
    return {name: by_key[key_of[name]] for name in scenarios if key_of[name] in by_key}


def _run_in_pool(pool: CasePool, work: dict, should_stop, finished, reporter) -> None:
    """:func:`run_many`'s cases ``work`` (key -> arguments) in ``pool``, at most one per worker at a
    time; its wait loop wakes every 0.2 s to pass on progress and look at ``should_stop``."""
    stop_event = pool.event()
    reports = {k: reporter(k) for k in work}
    updates = pool.queue() if any(reports.values()) else None
    queued, running, stopped = list(work), {}, False
    try:
        while queued or running:
            stopped = stopped or (should_stop is not None and should_stop())
            if stopped:
                stop_event.set()  # the running cases stop at their next record
                for f in running:
                    f.cancel()  # succeeds for a case still waiting in the pool's queue
            # hand out a case only when a worker is free: a stop then starts none of the rest
            while queued and len(running) < pool.workers and not stopped:
                k = queued.pop(0)
                running[pool.submit(_pool_case, k, work[k], stop_event, updates)] = k
            if not running:
                break
            done, _ = wait(running, timeout=0.2, return_when=FIRST_COMPLETED)
            while updates is not None and not updates.empty():  # a case's last report comes before its end
                k, *p = updates.get()
                reports[k](*p)
            for f in done:
                k = running.pop(f)
                res = None if f.cancelled() else f.result()
                if res is not None:
                    finished(k, res)
    except BaseException:
        stop_event.set()  # a case failed (or the caller was interrupted): stop this call's other cases
        raise


def workers(jobs: int, pool: CasePool | None) -> int:
    """How many workers :func:`run_many` gives the cases (for a study's report; 1: serial)."""
    return pool.workers if pool is not None else max(jobs, 1)


def cut_short(scenarios: dict[str, Scenario], results: dict[str, Result]) -> tuple[list[str], list[str]]:
    """Cases ``interrupted`` while running, and cases never run."""
    stopped = [n for n, r in results.items() if r.summary["stop_reason"] == "interrupted"]
    return stopped, [n for n in scenarios if n not in results]


class _PolledStop:
    """A case's ``should_stop``: ``is_set()`` of an event in another process (a manager's, or a Dask
    cluster's), read at most every ``every_s`` of wall time (each read is a round trip)."""

    def __init__(self, event, every_s: float):
        self.event, self.every_s = event, every_s
        self.last = 0.0
        self.set = False

    def __call__(self) -> bool:
        now = time.monotonic()
        if not self.set and now - self.last >= self.every_s:
            self.last = now
            self.set = self.event.is_set()
        return self.set


def _simulate_on_dask(args, stop_name: str) -> Result | None:
    """A Dask task: None (not run) if the study was stopped before it started."""
    from distributed import Event

    event = Event(stop_name)
    if event.is_set():
        return None
    return _simulate(args, _PolledStop(event, DASK_POLL_S))


def _run_on_dask(address: str, work: list, should_stop=None) -> list[Result | None]:
    """Each case as a task on the Dask cluster at ``address``. On ``should_stop()`` a cluster-wide
    event stops the running tasks at their next record; the tasks not started return None."""
    try:
        from distributed import Client, Event, wait as dask_wait
    except ImportError:
        raise ScenarioError("--scheduler", "needs Dask's distributed package: pip install distributed") from None
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise ScenarioError("--scheduler", f"cannot connect to the Dask scheduler at {address}: {exc}") from None
    with client:
        name = f"quiltroll-stop-{uuid.uuid4().hex}"
        stop = Event(name, client=client)
        futures = [client.submit(_simulate_on_dask, w, name, pure=False) for w in work]
        while not all(f.done() for f in futures):
            try:
                dask_wait(futures, timeout=0.2, return_when="FIRST_COMPLETED")
            except TimeoutError:
                pass
            if should_stop is not None and should_stop() and not stop.is_set():
                stop.set()
        return client.gather(futures)


def smoothed(ch: dict, window_s: float = SMOOTH_S) -> np.ndarray:
    """Centred moving mean of ``torque_Nm`` over ``window_s`` [s] (:func:`quiltroll.result.smoothed`)."""
    return result.smoothed(ch, window_s)


def case_row(name: str, res: Result, start_s: float = 3.0) -> dict:
    """Peak, timing and deviation figures of one case (keys carry units).

    Mean ratio and ripple skip the start-up (``start_s``, at most a third of the run).
    """
    ch, s = res.channels, res.summary
    start_s = min(start_s, s["sim_s"] / 3.0)
    sm = smoothed(ch)
    i = int(np.argmax(sm)) if len(sm) else 0
    on = ch["t_s"] > start_s
    ratio = (float(ch["torque_Nm"][on].mean() / ch["theory_torque_Nm"][on].mean())
             if on.any() and ch["theory_torque_Nm"][on].mean() > 0 else None)
    return {
        "case": name,
        "peak_Nm": s["max_torque_Nm"],
        "t_peak_s": s["t_at_max_s"],
        "slope_peak_deg": s["slope_at_max_deg"],
        "smoothed_peak_Nm": float(sm[i]) if len(sm) else None,
        "peak_1s_Nm": float(smoothed(ch, 1.0).max()) if len(sm) else None,
        "t_smoothed_peak_s": float(ch["t_s"][i]) if len(sm) else None,
        "slope_smoothed_peak_deg": float(ch["slope_deg"][i]) if len(sm) else None,
        "theory_peak_Nm": s["max_theory_torque_Nm"],
        "theory_slope_peak_deg": float(ch["slope_deg"][int(np.argmax(ch["theory_torque_Nm"]))]) if len(sm) else None,
        "mean_Nm": s["mean_torque_Nm"],
        "mean_ratio": ratio,
        "mean_abs_dev_Nm": s["mean_abs_dev_from_theory_Nm"],
        "max_abs_dev_Nm": s["max_abs_dev_from_theory_Nm"],
        "ripple_std_Nm": float(np.std((ch["torque_Nm"] - ch["theory_torque_Nm"])[on])) if on.any() else None,
        "rollup_s": s["sim_s"],
        "stop": s["stop_reason"],
        "wall_s": s["wall_s"],
    }


def _save_case(out: Path, name: str, sc: Scenario, res: Result, built=None) -> Path:
    """A case's outputs, with its side view and a rendered end-state snapshot (when OpenGL works),
    drawn with ``built`` (the case's model, :func:`run_many`'s ``models``) or a model built anew."""
    from quiltroll import render

    d = res.save(out / name)
    plots.save(plots.torque_figure(res.channels, title=name, theory=theory.theory_curve(sc)), d / "torque.png")
    if res.states and len(res.channels["t_s"]):
        rep = render.Replay.from_result(sc, res, built)
        times = (rep.t_s[0], 0.5 * (rep.t_s[0] + rep.t_s[-1]), rep.t_s[-1])
        plots.save(render.side_view_figure(rep, times), d / "sideview.png")
        try:
            render.snapshots(rep, [rep.t_s[-1]], d / "snapshots", width=480, height=360)
        except Exception as exc:  # no OpenGL here: the side view stands in, and the user is told why
            warnings.warn(f"{name}: no rendered snapshot ({type(exc).__name__}: {exc}); the side view stands in",
                          stacklevel=2)
    return d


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

    The cases run as :func:`run_many` runs them (``jobs``, ``pool``, ``scheduler``, ``on_done``,
    ``progress``). Cut short by ``should_stop``, it reports the cases it has; a finding needs both
    of its cases run to the end."""
    wall0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scenarios = {name: base.replace(**overlay) for name, overlay in TABLE2.items()}
    models: dict = {}
    results = run_many(scenarios, jobs=jobs, duration_s=duration_s, scheduler=scheduler, should_stop=should_stop,
                       on_done=on_done, progress=progress, pool=pool, models=models)
    stopped, not_run = cut_short(scenarios, results)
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
    path = _table2_report(out, base, scenarios, results, table, findings, workers(jobs, pool), wall, stopped,
                          not_run)
    return StudyResult(results=results, table=table, findings=findings, report_path=path, wall_s=wall,
                       interrupted=stopped, not_run=not_run)


def _cut_short_text(stopped, not_run) -> str:
    """A sentence naming the cases a stop request cut short (empty if none)."""
    parts = ([f"interrupted while running: {', '.join(stopped)}"] if stopped else []) + (
        [f"not run: {', '.join(not_run)}"] if not_run else [])
    return f" **The study was stopped** ({'; '.join(parts)}); its figures cover what ran." if parts else ""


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
                    + _cut_short_text(stopped, not_run) + "\n\n" + report.md_table(rows, cols)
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
                jobs: int = 1, duration_s: float | None = None, scheduler: str | None = None,
                should_stop=None, on_done=None, progress=None, pool: CasePool | None = None) -> StudyResult:
    """The base scenario at each row grading x rows x time step; how peak and mean torque converge.

    The cases run as :func:`run_many` runs them; cut short by ``should_stop``, it reports the
    cases it has.

    ``*_change`` columns compare each case with the next coarser one of the same grading and time
    step (refined once: ``rows`` from one entry to the next); ``*_vs_finest`` with the finest. The
    time step is the one asked for (``timestep_s``: "auto" or seconds, as ``--dt``), not the one a
    run used (``dt_ms``): the automatic step moves with the rows where there are bushings.
    """
    wall0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    asked = {dt: "auto" if dt == "auto" else f"{float(dt):g}" for dt in timesteps}  # as --dt gives it
    cases = {f"{g}_rows{r:03d}_dt{'auto' if dt == 'auto' else f'{float(dt) * 1e3:g}ms'}": (g, r, dt)
             for g in gradings for r in rows for dt in timesteps}
    scenarios = {name: base.replace(quilt={"rows": r, "row_grading": g}, numerics={"timestep_s": dt})
                 for name, (g, r, dt) in cases.items()}
    models: dict = {}
    results = run_many(scenarios, jobs=jobs, duration_s=duration_s, scheduler=scheduler, should_stop=should_stop,
                       on_done=on_done, progress=progress, pool=pool, models=models)
    stopped, not_run = cut_short(scenarios, results)
    table_rows = []
    for name, res in results.items():
        _save_case(out, name, scenarios[name], res, models[name])
        lengths = scenarios[name].row_lengths_m
        table_rows.append({"grading": scenarios[name].quilt.row_grading, "rows": len(lengths),
                           "timestep_s": asked[cases[name][2]], "dt_ms": res.summary["dt_s"] * 1e3,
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
        ("Summary", f"Base scenario resolved below; {len(results)} runs on {workers(jobs, pool)} worker(s), "
                    f"wall {wall:.0f} s."
                    + _cut_short_text(stopped, not_run) + "\n\n"
                    + report.md_table(table.to_dict("records"), cols) + "\n\n" + advice),
        ("Figures", "![convergence](convergence.png)\n\n![curves](curves.png)"),
        ("Roll-up pictures", _pictures({n: results[n] for n in table["case"]}, out)),
        ("Scenarios", "\n".join(report.scenario_block(n, results[n].scenario_toml) for n in table["case"])),
        ("Software", report.versions()),
    ]
    path = report.write(out / "report.md", "Convergence study: fragments and time step", sections)
    return StudyResult(results=results, table=table, findings=[], report_path=path, wall_s=wall,
                       interrupted=stopped, not_run=not_run)
