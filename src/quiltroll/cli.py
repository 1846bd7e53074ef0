"""Command line: ``quiltroll run | theory | study | size | render | validate | serve`` (thin; the work is in the library).

Bad input prints one line ``quiltroll: error: FIELD: ALLOWED`` and exits with code 2.
A run that diverges keeps and writes its partial results and exits with code 1.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from quiltroll import atomic, cli_parser
from quiltroll.errors import ScenarioError


def _cmd_serve(args) -> int:
    try:
        from quiltroll.web import app
    except ImportError as exc:
        raise ScenarioError("serve", f"needs NiceGUI: pip install 'quiltroll[web]' ({exc.name} is missing)") from None
    runs = Path(args.runs)
    if runs.exists() and not runs.is_dir():
        raise ScenarioError("--runs", f"must be a folder (new or existing); {runs} is a file")
    from quiltroll.web import safety

    warning = safety.host_warning(args.host, runs)
    if warning:
        print(warning, file=sys.stderr, flush=True)
    safety.check_listen(args.host, args.port)  # a port in use: one line and exit code 2, not a traceback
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


def _cmd_render(args) -> int:
    import numpy as np

    from quiltroll import plots, render, runfolder, scenario_io

    src = Path(args.source)
    if src.is_dir():
        rep = render.Replay.from_dir(src)
        out = Path(args.out or src / "render")
    else:
        from quiltroll.interrupt import StopRequest

        sc, out = scenario_io.load(src), Path(args.out or "runs/render")
        with StopRequest() as stop:  # a stopped run is rendered as far as it got, then exits 130 / 143
            # its own pictures below: none from the run's report
            res = runfolder.run(sc, out, duration_s=args.duration, should_stop=stop, with_grid_error=False,
                                snapshots=None).result
        if not len(res.channels["t_s"]):
            raise ScenarioError(str(src), f"the run stopped before its first record ({res.summary.stop_reason})")
        rep = render.Replay.from_result(sc, res)
    times = args.times or tuple(np.linspace(rep.t_s[0], rep.t_s[-1], 5))
    out.mkdir(parents=True, exist_ok=True)
    files = render.snapshots(rep, times, out)
    plots.save(render.side_view_figure(rep, times), out / "sideview.png")
    if args.video:
        files.append(render.video(rep, out / "rollup.mp4", fps=args.fps))
    print(f"{len(files)} files ({', '.join(sorted({f.suffix for f in files}))}) and sideview.png -> {out}")
    if not src.is_dir() and stop.requested is not None:
        print(f"interrupted by {stop.requested.name} at t = {res.summary.sim_s:.2f} s simulated; rendered up to "
              f"then -> {out}")
        return stop.exit_code
    return 0


def _cmd_validate(args) -> int:
    import pandas as pd

    from quiltroll import engine, runfolder, scenario_io, validation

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
            runfolder.write(Path(args.out) / "simulation", sc, res)
            print(f"interrupted by {stop.requested.name} at t = {res.summary.sim_s:.2f} s simulated; the run so "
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


def _cmd_theory(args) -> int:
    import json

    import pandas as pd

    from quiltroll import plots, report, roll_model, runfolder, scenario_io, theory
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
    atomic.write_text(out / "scenario.toml", runfolder.folder_scenario(out, sc))
    plots.save(plots.torque_figure(curve, title="Quasi-static roll-up load: Eq. 13 and the semi-analytic roll",
                                   model=model), out / "theory.png")
    i = int(curve["theory_torque_Nm"].argmax())
    print(f"theory peak {curve['theory_torque_Nm'][i]:.2f} N m at t = {curve['t_s'][i]:.1f} s, "
          f"slope {curve['slope_deg'][i]:.1f} deg, rolled {curve['rolled_length_m'][i]:.2f} m (Eq. 13)")
    print(f"semi-analytic roll ({figures['contacts']} quilt): 1 s peak {figures['peak_1s_Nm']:.2f} N m at t = "
          f"{figures['t_at_peak_1s_s']:.1f} s, slope {figures['slope_at_peak_1s_deg']:.1f} deg "
          f"({figures['peak_1s_Nm'] / curve['theory_torque_Nm'][i]:.2f} x Eq. 13's peak); mean "
          f"{figures['mean_torque_Nm']:.2f} N m{report.band_words(figures, 2)}; rigid-step bound {figures['rigid_step_bound_Nm']:.2f} N m; a step's "
          f"climb {figures['climb_s']:.1f} s, its inertia {figures['inertia_over_weight']:.1e} of the weight (quasi-static) -> {out}")
    return 0


def _cmd_run(args) -> int:
    from quiltroll.interrupt import StopRequest

    with StopRequest() as stop:  # Ctrl-C / SIGTERM: stop at the next record, write it all, exit 130 / 143
        return _run(args, stop)


def _run(args, stop) -> int:
    """``quiltroll run`` with stop request ``stop``: :func:`quiltroll.runfolder.run` with a progress
    bar, then the summary's lines and the exit code."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from quiltroll import report, runfolder, scenario_io

    console = Console(stderr=True, soft_wrap=True)  # one line per message, whatever the width
    if args.resume and (args.scenario or args.out):
        raise ScenarioError("--resume", "takes the scenario and the folder of the saved run: give neither "
                                        "a scenario nor --out")
    with Progress(TextColumn("[bold]roll-up"), BarColumn(), TextColumn("{task.fields[t]:.1f} s sim"),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=console,
                  disable=args.quiet or not console.is_terminal) as bar:
        task = bar.add_task("run", total=1.0, t=0.0)

        def progress(t_s, total_s, rows):
            bar.update(task, completed=min(t_s / total_s, 1.0), t=t_s)

        def started(run) -> None:
            if args.resume:
                console.print(f"resuming {args.resume} at t = {run.st.d.time:.2f} s simulated, to "
                              f"{run.duration_s:.1f} s")
            else:
                for w in run.st.b.warnings:
                    console.print(f"[yellow]warning:[/] {w}")

        how = {"duration_s": args.duration, "should_stop": stop, "on_progress": progress,
               "checkpoint_every_s": args.checkpoint_every, "with_grid_error": args.grid_error, "on_start": started}
        if args.resume:
            done = runfolder.resume(args.resume, **how)
        else:
            done = runfolder.run(scenario_io.load(args.scenario), args.out or "runs/default", **how)
    for w in done.warnings:
        console.print(f"[yellow]warning:[/] {w}")
    s, out = done.result.summary, done.out
    for line in report.run_lines(s.to_dict()):
        console.print(line)
    console.print(f"{s.stop_reason} after {s.sim_s:.1f} s simulated in {s.wall_s:.1f} s wall "
                  f"(dt {s.dt_s * 1e3:.2f} ms) -> {out}")
    if not s.stable:
        console.print("[red]the run diverged; the partial results above were kept[/]")
        return 1
    if stop.requested is not None and s.stop_reason == "interrupted":
        resume = f"; go on with: quiltroll run --resume {out}" if done.checkpointed else ""
        console.print(f"interrupted by {stop.requested.name} at t = {s.sim_s:.2f} s simulated; "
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

        res = deviation_study.deviation(out, base, tuple(args.causes or deviation_study.CAUSES), jobs=args.jobs,
                                        duration_s=args.duration or deviation_study.DEFAULT_DURATION_S,
                                        scheduler=args.scheduler, should_stop=stop, on_done=_case_done)
    else:
        if len(args.columns) != 1:
            raise ScenarioError("--columns", "give one number of columns")
        res = studies.convergence(out, base, rows=args.rows, timesteps=args.dt, gradings=tuple(args.grading),
                                  columns=args.columns[0], jobs=args.jobs, duration_s=args.duration, scheduler=args.scheduler,
                                  should_stop=stop, on_done=_case_done)
    print(res.table.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    print(f"{args.name} study: {len(res.results)} cases in {res.wall_s:.0f} s wall -> {res.report_path}")
    return _sweep_exit(stop, res, out)


def _case_done(names: list[str], res, n_done: int, n_cases: int) -> None:
    """A study's progress: one line on stderr as each case ends."""
    s = res.summary
    print(f"[{n_done}/{n_cases}] {', '.join(names)}: {s.stop_reason} at {s.sim_s:.1f} s simulated, "
          f"{s.wall_s:.0f} s wall", file=sys.stderr, flush=True)


def _sweep_exit(stop, res, out: Path) -> int:
    """The exit code of a study or sizing; after a stop request, one line on what it cut short."""
    if stop.requested is None:
        return 0
    print(f"interrupted by {stop.requested.name}: cut short {', '.join(res.interrupted) or 'none'}; "
          f"not run {', '.join(res.not_run) or 'none'}; the rest finished -> {out}", file=sys.stderr)
    return stop.exit_code


def _cmd_size(args) -> int:
    from quiltroll import scenario_io, sizing, sizing_study
    from quiltroll.interrupt import StopRequest

    base, conds = scenario_io.load_conditions(args.scenario)
    conds = sizing_study.chosen(conds, args.conditions)
    layouts = tuple(args.layouts or sizing.LAYOUTS)
    out = Path(args.out or "runs/size")
    if out.exists() and not out.is_dir():
        raise ScenarioError("--out", f"must be a folder (new or existing); {out} is a file")
    with StopRequest() as stop:
        res = sizing_study.size(out, base, conds, jobs=args.jobs, duration_s=args.duration,
                                scheduler=args.scheduler, should_stop=stop, on_done=_case_done,
                                layouts=layouts, quick=args.quick, optimise=args.optimise)
    print(res.answer)
    print(f"sizing: {len(conds)} condition(s), {len(res.results)} simulation(s)"
          f"{' (quick: the semi-analytic roll)' if args.quick else ''} -> {out / 'report.md'}")
    return _sweep_exit(stop, res, out)


def main(argv: list[str] | None = None) -> int:
    # headless rendering (snapshots, animations) through EGL unless the user chose a backend: MuJoCo
    # reads MUJOCO_GL when it is first imported, which the commands below do
    os.environ.setdefault("MUJOCO_GL", "egl")
    args = cli_parser.parser(__doc__.splitlines()[0]).parse_args(argv)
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
