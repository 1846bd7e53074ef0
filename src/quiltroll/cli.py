"""Command line: ``quiltroll run | theory | study | size | render | validate | serve`` (thin; the work is in the library).

Bad input prints one line ``quiltroll: error: FIELD: ALLOWED`` and exits with code 2.
A run that diverges keeps and writes its partial results and exits with code 1.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

from quiltroll import atomic
from quiltroll.errors import ScenarioError, one_line


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0; got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be a number > 0; got {text!r}")
    return v


def _jobs(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1; got {text!r}")
    return v


def _split(text: str, conv) -> tuple:
    """Comma-separated values converted by ``conv``; () if any does not convert."""
    try:
        return tuple(conv(x) for x in text.split(","))
    except ValueError:
        return ()


def _int_list(text: str) -> tuple[int, ...]:
    vals = _split(text, int)
    if not vals or min(vals) < 1:
        raise argparse.ArgumentTypeError(f"must be comma-separated integers >= 1; got {text!r}")
    return vals


def _dt_list(text: str) -> tuple[float | str, ...]:
    out: list[float | str] = []
    for x in text.split(","):
        out.append("auto" if x == "auto" else _positive(x))
    return tuple(out)


def _name_list(text: str) -> tuple[str, ...]:
    values = tuple(v.strip() for v in text.split(",") if v.strip())
    if not values:
        raise argparse.ArgumentTypeError(f"must be comma-separated names; got {text!r}")
    return values


def _grading_list(text: str) -> tuple[str, ...]:
    values = tuple(v.strip() for v in text.split(",") if v.strip())
    bad = [v for v in values if v not in ("uniform", "roll")]
    if bad or not values:
        raise argparse.ArgumentTypeError(f"must be uniform and/or roll, comma-separated; got {text!r}")
    return values


class _Parser(argparse.ArgumentParser):
    """argparse with the one-line error of every other bad input (no usage block), exit code 2."""

    def error(self, message: str):
        message = message[len("argument "):] if message.startswith("argument ") else message
        self.exit(2, f"quiltroll: error: {one_line(message)} (see {self.prog} --help)\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="quiltroll", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="simulate a roll-up and write timeseries, summary, scenario, plot")
    run.add_argument("scenario", nargs="?", help="scenario TOML (overlays the built-in paper default)")
    run.add_argument("--out", help="output directory (default: runs/default)")
    run.add_argument("--duration", type=_positive,
                     help="simulated time [s] (default: until wound; with --resume: the time to go on to)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--checkpoint-every", type=_positive, metavar="S",
                     help="save the whole state to OUT/checkpoint.pkl every S simulated seconds (atomically), "
                          "and at the end of a run stopped by its duration or an interrupt")
    run.add_argument("--resume", metavar="DIR",
                     help="go on with the run saved in DIR/checkpoint.pkl (its scenario; results into DIR)")
    run.add_argument("--no-grid-error", dest="grid_error", action="store_false",
                     help="skip the companion run on half the rows that estimates the grid error of the "
                          "peak and mean (it runs beside the run, in a worker process)")
    th = sub.add_parser("theory", help="quasi-static load curves: Eq. 3-13 and the semi-analytic roll (no simulation)")
    th.add_argument("scenario", nargs="?", help="scenario TOML")
    th.add_argument("--out", default="runs/theory", help="output directory (default: runs/theory)")
    st = sub.add_parser("study", help="run a study: table2 (the paper's working conditions), convergence, "
                                      "deviation (what skews a double-side roll, with and without correction), or "
                                      "sensitivity (the semi-analytic roll's peak against the felt's parameters, seconds)")
    st.add_argument("name", choices=["table2", "convergence", "deviation", "sensitivity"])
    st.add_argument("--scenario", help="base scenario TOML (default: the paper's setup)")
    st.add_argument("--out", help="output directory (default: runs/study-NAME)")
    st.add_argument("--jobs", type=_jobs, default=os.cpu_count() or 1, help="parallel workers (default: all cores)")
    st.add_argument("--duration", type=_positive,
                    help="simulated time per case [s] (default: until wound; deviation: 60)")
    st.add_argument("--scheduler", metavar="ADDRESS",
                    help="run the cases on a Dask cluster (scheduler address, e.g. tcp://host:8786) instead of --jobs")
    st.add_argument("--grid", choices=["reduced", "full"], default="reduced",
                    help="table2: quilt grid of every case (default: reduced, one column of full width; "
                         "the cases are symmetric across the width)")
    st.add_argument("--rows", type=_int_list, default=(35, 70, 140), help="convergence: rows per column (35,70,140)")
    st.add_argument("--dt", type=_dt_list, default=("auto",), help="convergence: time steps [s] (auto; e.g. auto,0.001)")
    st.add_argument("--grading", type=_grading_list, default=("uniform", "roll"),
                    help="convergence: row gradings (uniform,roll: equal rows, or rows graded to the roll)")
    st.add_argument("--columns", type=_int_list, default=(1,),
                    help="convergence: columns (default 1: one column of full width, exact for a symmetric quilt)")
    st.add_argument("--causes", type=_name_list,
                    help="deviation: causes of skew to run (default: all of none,thickness,length,patch,mismatch)")
    sz = sub.add_parser("size", help="size motor, gearbox, shaft and brake over the operating conditions")
    sz.add_argument("scenario", nargs="?", help="scenario TOML, with optional [conditions.NAME] tables")
    sz.add_argument("--out", help="output directory (default: runs/size)")
    sz.add_argument("--jobs", type=_jobs, default=os.cpu_count() or 1, help="parallel workers (default: all cores)")
    sz.add_argument("--scheduler", metavar="ADDRESS", help="run the conditions on a Dask cluster instead of --jobs")
    sz.add_argument("--conditions", type=_name_list,
                    help="conditions to run, comma-separated (default: the scenario's, else dry,wet,snow,icy)")
    sz.add_argument("--layouts", type=_name_list,
                    help="drive layouts to size, comma-separated (default: one_end,middle,two_ends)")
    sz.add_argument("--duration", type=_positive, help="simulated time per condition [s] (default: wound and released)")
    sz.add_argument("--quick", action="store_true",
                    help="size from the semi-analytic roll alone (seconds, no simulation; quiltroll.roll_model)")
    sz.add_argument("--service-factor", type=_positive, default=1.5,
                    help="factor on the 1 s peak torque for the motor and the brake (default 1.5)")
    rn = sub.add_parser("render", help="snapshots, side view and animation of a run (headless)")
    rn.add_argument("source", help="a run directory (from 'quiltroll run') or a scenario TOML to run first")
    rn.add_argument("--times", type=_float_list, help="snapshot times [s] (default: 5 evenly spread)")
    rn.add_argument("--out", help="output directory (default: RUN_DIR/render, or runs/render)")
    rn.add_argument("--video", action="store_true", help="also write an MP4 animation of the whole run")
    rn.add_argument("--fps", type=_positive, default=10.0, help="animation frame rate (default 10)")
    rn.add_argument("--duration", type=_positive, help="with a scenario: simulated time [s]")
    sv = sub.add_parser("serve", help="local web app: scenario editor, runs with progress and cancel, results "
                                      "(needs the web extra: pip install 'quiltroll[web]')")
    sv.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    sv.add_argument("--port", type=_port, default=8765, help="port (default 8765)")
    sv.add_argument("--runs", default="runs/web", help="folder of the run folders (default runs/web)")
    sv.add_argument("--jobs", type=_jobs, default=1,
                    help="worker processes of the shared pool; further runs and study cases wait in its queue "
                         "(default 1)")
    va = sub.add_parser("validate", help="compare measured motor currents with a simulation")
    va.add_argument("measured", help="CSV: t_s (or t_ms), optional test, currents NAME_A or NAME_mA")
    src = va.add_mutually_exclusive_group()
    src.add_argument("--scenario", help="scenario TOML to simulate (default: the paper's setup)")
    src.add_argument("--run", help="directory of an earlier 'quiltroll run' to compare with instead")
    cal = va.add_mutually_exclusive_group(required=True)
    cal.add_argument("--torque-constant", type=_positive, metavar="NM_PER_A",
                     help="K = C_T Phi cos(phi) per motor [N m/A]")
    cal.add_argument("--calibrate", type=_calibration, metavar="I0_A,T_NM,I_A",
                     help="no-load current, known torque per motor and its current")
    va.add_argument("--no-load-current", type=float, default=0.0, metavar="A",
                    help="with --torque-constant: no-load current I0 [A] (default 0)")
    va.add_argument("--calibrate-quilt", action="store_true",
                    help="fit the rolling resistance k and the felt's compression modulus to the log with the "
                         "semi-analytic roll (seconds, no simulation); writes quilt_fit.toml to paste into the scenario")
    va.add_argument("--max-shift", type=_positive, default=10.0, help="largest time shift searched [s] (default 10)")
    va.add_argument("--out", default="runs/validate", help="output directory (default: runs/validate)")
    return p


def _port(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = -1
    if not 1 <= v <= 65535:
        raise argparse.ArgumentTypeError(f"must be an integer in [1, 65535]; got {text!r}")
    return v


def _cmd_serve(args) -> int:
    try:
        from quiltroll.web import app
    except ImportError as exc:
        raise ScenarioError("serve", f"needs NiceGUI: pip install 'quiltroll[web]' ({exc.name} is missing)") from None
    runs = Path(args.runs)
    if runs.exists() and not runs.is_dir():
        raise ScenarioError("--runs", f"must be a folder (new or existing); {runs} is a file")
    import signal

    # uvicorn re-raises the Ctrl-C it handled after the shutdown, through the handler it found. Left
    # at Python's default, asyncio's runner puts its own there, which turns it into a cancellation
    # of the main task only if that has not finished yet: a race that ended some stopped servers
    # with exit code 0. Our own handler notes the signal, whichever way the shutdown goes.
    received: list[int] = []

    def note(sig, frame):
        received.append(sig)
        raise KeyboardInterrupt

    before = signal.signal(signal.SIGINT, note)
    try:
        app.serve(args.host, args.port, runs, workers=args.jobs)
    except KeyboardInterrupt:
        received.append(signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, before)
    if received:
        print(f"quiltroll serve stopped; running jobs stopped at their next record and kept their results "
              f"in {runs}", file=sys.stderr)
        return 130
    return 0


def _float_list(text: str) -> tuple[float, ...]:
    vals = _split(text, float)
    if not vals or not all(math.isfinite(v) and v >= 0 for v in vals):
        raise argparse.ArgumentTypeError(f"must be comma-separated times >= 0; got {text!r}")
    return vals


def _cmd_render(args) -> int:
    import numpy as np

    from quiltroll import engine, plots, render, scenario_io

    src = Path(args.source)
    if src.is_dir():
        rep = render.Replay.from_dir(src)
        out = Path(args.out or src / "render")
    else:
        from quiltroll.interrupt import StopRequest

        sc = scenario_io.load(src)
        with StopRequest() as stop:  # a stopped run is rendered as far as it got, then exits 130 / 143
            res = engine.simulate(sc, duration_s=args.duration, keep_states=STATE_INTERVAL_S, should_stop=stop)
        out = Path(args.out or "runs/render")
        res.save(out)
        if not len(res.channels["t_s"]):
            raise ScenarioError(str(src), f"the run stopped before its first record ({res.summary['stop_reason']})")
        rep = render.Replay.from_result(sc, res)
    times = args.times or tuple(np.linspace(rep.t_s[0], rep.t_s[-1], 5))
    out.mkdir(parents=True, exist_ok=True)
    files = render.snapshots(rep, times, out)
    plots.save(render.side_view_figure(rep, times), out / "sideview.png")
    if args.video:
        files.append(render.video(rep, out / "rollup.mp4", fps=args.fps))
    print(f"{len(files)} files ({', '.join(sorted({f.suffix for f in files}))}) and sideview.png -> {out}")
    if not src.is_dir() and stop.requested is not None:
        print(f"interrupted by {stop.requested.name} at t = {res.summary['sim_s']:.2f} s simulated; rendered up to "
              f"then -> {out}")
        return stop.exit_code
    return 0


def _calibration(text: str) -> tuple[float, float, float]:
    vals = _split(text, float)
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise argparse.ArgumentTypeError(f"must be three numbers I0_A,T_NM,I_A; got {text!r}")
    return vals


def _cmd_validate(args) -> int:
    import pandas as pd

    from quiltroll import engine, scenario_io, validation

    measured = validation.read_measured(args.measured)
    if args.calibrate:
        constants = validation.calibrate(*args.calibrate)
    else:
        constants = validation.MotorConstants(args.torque_constant, args.no_load_current)
    if args.calibrate_quilt:
        return _calibrate_quilt(args, measured, constants)
    if args.run:
        run_dir = Path(args.run)
        for f in ("timeseries.csv", "scenario.toml"):
            if not (run_dir / f).exists():
                raise ScenarioError("--run", f"{run_dir} has no {f} (give the --out directory of 'quiltroll run')")
        sim = pd.read_csv(run_dir / "timeseries.csv")
        sc = scenario_io.load(run_dir / "scenario.toml")
    else:
        from quiltroll.interrupt import StopRequest

        sc = scenario_io.load(args.scenario)
        with StopRequest() as stop:
            res = engine.simulate(sc, should_stop=stop)
        if stop.requested is not None:  # keep the partial run, compare nothing
            res.save(Path(args.out) / "simulation")
            print(f"interrupted by {stop.requested.name} at t = {res.summary['sim_s']:.2f} s simulated; the run so "
                  f"far -> {Path(args.out) / 'simulation'} (not compared)")
            return stop.exit_code
        sim = res.to_pandas()
    v = validation.validate(measured, constants, sim, sc, max_shift_s=args.max_shift)
    out = validation.write_outputs(args.out, v, measured, constants, sim, sc, calibrated=bool(args.calibrate))
    m = v.mean_metrics
    print(f"mean of {len(v.per_test)} test(s) vs simulation: max |err| {m['max_abs_err_Nm']:.2f} N m, "
          f"mean |err| {m['mean_abs_err_Nm']:.2f}, RMS {m['rms_Nm']:.2f}, within 2 N m {m['within_2Nm']:.1%}; "
          f"fitted k = {v.fitted_k:.4f} -> {out}")
    return 0


def _calibrate_quilt(args, measured, constants) -> int:
    import numpy as np

    from quiltroll import roll_fit, scenario_io, validation

    sc = scenario_io.load(Path(args.run) / "scenario.toml" if args.run else args.scenario)
    tests = list(validation.to_torque(measured, constants).values())
    t = tests[0]["t_s"].to_numpy()
    # the tests on the first one's clock (they start together), averaged
    tq = np.mean([np.interp(t, d["t_s"].to_numpy(), d["torque_Nm"].to_numpy()) for d in tests], axis=0)
    try:
        fit = roll_fit.fit_quilt(t, tq, sc, max_shift_s=args.max_shift)
    except ValueError as exc:
        raise ScenarioError(args.measured, str(exc)) from None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic.write_text(out / "quilt_fit.toml", fit["toml"])
    print(f"fitted on {len(tests)} test(s) with the semi-analytic roll: k = {fit['rolling_resistance_k']:.4f}, "
          f"E_c = {fit['compression_modulus_Pa']:.4g} Pa (RMS of the 1 s means {fit['rms_before_Nm']:.2f} -> "
          f"{fit['rms_after_Nm']:.2f} N m, shift {fit['shift_s']:+.2f} s) -> {out / 'quilt_fit.toml'}")
    return 0


STATE_INTERVAL_S = 0.2
"""Saved states of a run (states.npz) for replay and rendering, about every 0.2 s."""


def _cmd_theory(args) -> int:
    import json

    import pandas as pd

    from quiltroll import plots, roll_model, scenario_io, theory
    from quiltroll.geometry import build_profile

    sc = scenario_io.load(args.scenario)
    curve = theory.theory_curve(sc)
    model = roll_model.roll_up(roll_model.RollInputs.from_scenario(sc), build_profile(sc.greenhouse, sc.base_dir),
                               release=sc.drive.direction == "release")
    figures = roll_model.figures(sc, model)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with atomic.replacing(out / "theory.csv") as tmp:
        pd.DataFrame(curve).to_csv(tmp, index=False, float_format="%.6g")
    with atomic.replacing(out / "roll_model.csv") as tmp:
        pd.DataFrame(model).to_csv(tmp, index=False, float_format="%.6g")
    atomic.write_text(out / "roll_model.json", json.dumps(figures, indent=2) + "\n")
    atomic.write_text(out / "scenario.toml", sc.dumps())
    plots.save(plots.torque_figure(curve, title="Quasi-static roll-up load: Eq. 13 and the semi-analytic roll",
                                   model=model), out / "theory.png")
    i = int(curve["theory_torque_Nm"].argmax())
    print(f"theory peak {curve['theory_torque_Nm'][i]:.2f} N m at t = {curve['t_s'][i]:.1f} s, "
          f"slope {curve['slope_deg'][i]:.1f} deg, rolled {curve['rolled_length_m'][i]:.2f} m (Eq. 13)")
    print(f"semi-analytic roll ({figures['contacts']} quilt): 1 s peak {figures['peak_1s_Nm']:.2f} N m at t = "
          f"{figures['t_at_peak_1s_s']:.1f} s, slope {figures['slope_at_peak_1s_deg']:.1f} deg "
          f"({figures['peak_1s_Nm'] / curve['theory_torque_Nm'][i]:.2f} x Eq. 13's peak); mean "
          f"{figures['mean_torque_Nm']:.2f} N m; rigid-step bound {figures['rigid_step_bound_Nm']:.2f} N m; a step's "
          f"climb {figures['climb_s']:.1f} s, its inertia {figures['inertia_over_weight']:.1e} of the weight (quasi-static) -> {out}")
    return 0


def _cmd_run(args) -> int:
    from quiltroll.interrupt import StopRequest

    with StopRequest() as stop:  # Ctrl-C / SIGTERM: stop at the next record, write it all, exit 130 / 143
        return _run(args, stop)


def _run(args, stop, on_progress=None) -> int:
    """``quiltroll run`` with stop request ``stop``; ``on_progress(t_s, total_s, rows)`` (if given) is
    called with the run's records so far (``rows["t_s"]``, ``rows["torque_Nm"]``, ...) about every
    simulated half second (the web app's live progress, :mod:`quiltroll.web.jobs`)."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from quiltroll import engine, grid_error, plots, report, scenario_io, theory
    from quiltroll.run import checkpoint

    console = Console(stderr=True, soft_wrap=True)  # one line per message, whatever the width
    if args.resume:
        if args.scenario or args.out:
            raise ScenarioError("--resume", "takes the scenario and the folder of the saved run: give neither "
                                            "a scenario nor --out")
        out = Path(args.resume)
        run, every_s = checkpoint.load(out)
        sc = run.sc
        if args.duration is not None:
            run.set_duration(args.duration)
        console.print(f"resuming {out} at t = {run.st.d.time:.2f} s simulated, to {run.duration_s:.1f} s")
    else:
        sc = scenario_io.load(args.scenario)
        out = Path(args.out or "runs/default")
        if out.exists() and not out.is_dir():
            raise ScenarioError("--out", f"must be a folder (new or existing); {out} is a file")
        run = engine.Run(sc, duration_s=args.duration, keep_states=STATE_INTERVAL_S)
        every_s = None
        for w in run.st.b.warnings:
            console.print(f"[yellow]warning:[/] {w}")
    every_s = args.checkpoint_every or every_s
    saver = checkpoint.Checkpointer(out, every_s) if every_s else None
    side = grid_error.Companion(sc, args.duration) if getattr(args, "grid_error", False) else None
    with Progress(TextColumn("[bold]roll-up"), BarColumn(), TextColumn("{task.fields[t]:.1f} s sim"),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=console,
                  disable=args.quiet or not console.is_terminal) as bar:
        task = bar.add_task("run", total=1.0, t=0.0)

        def progress(t_s, total_s):
            bar.update(task, completed=min(t_s / total_s, 1.0), t=t_s)
            if on_progress is not None:
                on_progress(t_s, total_s, run.probe.rows)

        try:
            run.advance(progress, stop, saver)
        except BaseException:
            if side is not None:
                side.close()
            raise
        if saver is not None:
            saver.final(run)
    res = run.result()
    res.summary["grid"] = grid_error.grid_name(sc)
    if side is not None:
        res.summary["grid_error"] = side.result(res.summary, stop)
    built = run.st.b
    res.save(out, summary=False)  # summary.json last, after the figures and the report
    plots.save(plots.torque_figure(res.channels, title="quiltroll roll-up: drive torque",
                                   theory=theory.theory_curve(sc)), out / "torque.png")
    if sc.machine.layout == "double" and len(res.channels["t_s"]):
        plots.save(plots.fig7_figure(res.channels, title="double-side machine: ends, motors, deviation"),
                   out / "fig7.png")
    for w in report.run_report(out, sc, res, built=built):
        console.print(f"[yellow]warning:[/] {w}")
    res.save_summary(out)
    s = res.summary
    for w in s["warnings"][len(built.warnings):]:  # found during the run (e.g. shaft safety factor)
        console.print(f"[yellow]warning:[/] {w}")
    for line in report.run_lines(s):
        console.print(line)
    console.print(f"{s['stop_reason']} after {s['sim_s']:.1f} s simulated in {s['wall_s']:.1f} s wall "
                  f"(dt {s['dt_s'] * 1e3:.2f} ms) -> {out}")
    if not s["stable"]:
        console.print("[red]the run diverged; the partial results above were kept[/]")
        return 1
    if stop.requested is not None and s["stop_reason"] == "interrupted":
        resume = f"; go on with: quiltroll run --resume {out}" if saver is not None else ""
        console.print(f"interrupted by {stop.requested.name} at t = {s['sim_s']:.2f} s simulated; "
                      f"the results up to then are in {out}{resume}")
    return stop.exit_code  # 0, or 130 / 143 after a signal (also one that came while writing)


def _cmd_study(args) -> int:
    from quiltroll.interrupt import StopRequest

    with StopRequest() as stop:  # Ctrl-C / SIGTERM: finished cases kept, running ones stopped and kept
        return _study(args, stop)


def _study(args, stop) -> int:
    from quiltroll import scenario_io, studies

    base = scenario_io.load(args.scenario)
    out = Path(args.out or f"runs/study-{args.name}")
    if args.name == "table2":
        res = studies.table2(out, base.replace(quilt={"grid": args.grid}), jobs=args.jobs, duration_s=args.duration,
                             scheduler=args.scheduler, should_stop=stop, on_done=_case_done)
        for f in res.findings:
            if f["holds"] == "no data":
                print(f"{f['study']:9s} {f['measure']:15s} {f['claim']}: no data (the runs did not pass their start-up)")
                continue
            print(f"{f['study']:9s} {f['measure']:15s} {f['claim']}: {'holds' if f['holds'] else 'does NOT hold'} "
                  f"({f['value_Nm']:.2f} vs {f['other_Nm']:.2f} N m)")
    elif args.name == "sensitivity":
        from quiltroll import roll_sensitivity

        table = roll_sensitivity.run(out, base)
        for name, (lo, hi) in roll_sensitivity.spread(table).items():
            print(f"{name:24s} 1 s peak {lo:.4g} .. {hi:.4g} N m over {roll_sensitivity.SWEEPS[name]}")
        print(f"-> {out}")
        return 0
    elif args.name == "deviation":
        from quiltroll import deviation_study

        causes = tuple(args.causes or deviation_study.CAUSES)
        unknown = [c for c in causes if c not in deviation_study.CAUSES]
        if unknown:
            raise ScenarioError("--causes", f"must name causes among {', '.join(deviation_study.CAUSES)}; got {', '.join(unknown)}")
        if base.machine.layout != "double" or base.quilt.grid != "full":
            raise ScenarioError("--scenario", 'must be a double-side machine on the full grid (machine.layout = "double", '
                                              'quilt.grid = "full"), such as examples/fullscale_double.toml')
        deviation_study.cases(base, causes)  # validate every case before running any
        res = deviation_study.deviation(out, base, causes, jobs=args.jobs,
                                        duration_s=args.duration or deviation_study.DEFAULT_DURATION_S,
                                        scheduler=args.scheduler, should_stop=stop, on_done=_case_done)
    else:
        if len(args.columns) != 1:
            raise ScenarioError("--columns", "give one number of columns")
        # columns > 1: the full grid of them (grid = "auto" would build one column of full width)
        base = base.replace(quilt={"columns": args.columns[0]} | ({"grid": "full"} if args.columns[0] > 1 else {}))
        for g in args.grading:  # validate every case before running any
            for r in args.rows:
                for dt in args.dt:
                    base.replace(quilt={"rows": r, "row_grading": g}, numerics={"timestep_s": dt})
        res = studies.convergence(out, base, rows=args.rows, timesteps=args.dt, gradings=tuple(args.grading),
                                  jobs=args.jobs, duration_s=args.duration, scheduler=args.scheduler,
                                  should_stop=stop, on_done=_case_done)
    print(res.table.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    print(f"{args.name} study: {len(res.results)} cases in {res.wall_s:.0f} s wall -> {res.report_path}")
    return _sweep_exit(stop, res, out)


def _case_done(names: list[str], res, n_done: int, n_cases: int) -> None:
    """A study's progress: one line on stderr as each case ends."""
    s = res.summary
    print(f"[{n_done}/{n_cases}] {', '.join(names)}: {s['stop_reason']} at {s['sim_s']:.1f} s simulated, "
          f"{s['wall_s']:.0f} s wall", file=sys.stderr, flush=True)


def _sweep_exit(stop, res, out: Path) -> int:
    """The exit code of a study or sizing; after a stop request, one line on what it cut short."""
    if stop.requested is None:
        return 0
    print(f"interrupted by {stop.requested.name}: cut short {', '.join(res.interrupted) or 'none'}; "
          f"not run {', '.join(res.not_run) or 'none'}; the rest finished -> {out}", file=sys.stderr)
    return stop.exit_code


def _cmd_size(args) -> int:
    from quiltroll import conditions, scenario_io, sizing, sizing_study
    from quiltroll.interrupt import StopRequest

    base, conds = scenario_io.load_conditions(args.scenario)
    known = {c.name: c for c in conds} or dict(conditions.DEFAULTS)
    if args.conditions:
        pool = dict(conditions.DEFAULTS) | {c.name: c for c in conds}
        bad = [n for n in args.conditions if n not in pool]
        if bad:
            raise ScenarioError("--conditions", f"must name conditions of the scenario or of "
                                                f"{', '.join(conditions.KINDS)}; got {', '.join(bad)}")
        known = {n: pool[n] for n in args.conditions}
    layouts = tuple(args.layouts or sizing.LAYOUTS)
    bad = [n for n in layouts if n not in sizing.LAYOUTS]
    if bad:
        raise ScenarioError("--layouts", f"must name layouts of {', '.join(sizing.LAYOUTS)}; got {', '.join(bad)}")
    out = Path(args.out or "runs/size")
    if out.exists() and not out.is_dir():
        raise ScenarioError("--out", f"must be a folder (new or existing); {out} is a file")
    for c in known.values():  # every condition valid on this scenario before any runs
        conditions.apply(base, c)
    with StopRequest() as stop:
        res = sizing_study.size(out, base, list(known.values()), jobs=args.jobs, duration_s=args.duration,
                                scheduler=args.scheduler, should_stop=stop, on_done=_case_done,
                                service_factor=args.service_factor,
                                layouts=layouts, quick=args.quick)
    print(res.answer)
    print(f"sizing: {len(res.rows) // max(1, len(layouts)) if args.quick else len(res.results)} condition(s)"
          f"{' (quick: the semi-analytic roll)' if args.quick else ''} -> {out / 'report.md'}")
    return _sweep_exit(stop, res, out)


def main(argv: list[str] | None = None) -> int:
    # headless rendering (snapshots, animations) through EGL unless the user chose a backend: MuJoCo
    # reads MUJOCO_GL when it is first imported, which the commands below do
    os.environ.setdefault("MUJOCO_GL", "egl")
    args = _parser().parse_args(argv)
    try:
        return {"run": _cmd_run, "theory": _cmd_theory, "study": _cmd_study, "size": _cmd_size,
                "validate": _cmd_validate, "render": _cmd_render,
                "serve": _cmd_serve}[args.command](args)
    except ScenarioError as exc:
        print(f"quiltroll: error: {exc}", file=sys.stderr)
        return 2


def entry() -> None:
    sys.exit(main())


if __name__ == "__main__":
    entry()
