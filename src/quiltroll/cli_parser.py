"""The ``quiltroll`` command's arguments: its subcommands, their options and the checks of their values.

A bad value gets the one-line error of every other bad input (``quiltroll: error: ...``, exit 2).
"""

from __future__ import annotations

import argparse
import math
import os

from quiltroll import scenario_sections as sections  # the fields alone: no numpy at start-up
from quiltroll.errors import one_line


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0; got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be a number > 0; got {text!r}")
    return v


def _duration(text: str) -> float:
    """``--duration`` [s]: a number that the scenario's ``numerics.duration_s`` allows (its range,
    checked as the TOML loader checks it; the web form's run panel says the same)."""
    from dataclasses import fields

    from quiltroll.errors import ScenarioError
    from quiltroll.scenario_fields import check_value

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number; got {text.strip()!r}") from None
    meta = {f.name: f.metadata for f in fields(sections.Numerics)}["duration_s"]
    try:
        return float(check_value("numerics.duration_s", meta, v))
    except ScenarioError as exc:
        raise argparse.ArgumentTypeError(exc.allowed) from None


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
    """Comma-separated names, none empty (``dry,,wet`` is a typo, not two names) and none twice."""
    values = tuple(v.strip() for v in text.split(","))
    if not values or not all(values):
        raise argparse.ArgumentTypeError(f"must be comma-separated names, none empty; got {text!r}")
    if len(set(values)) < len(values):
        raise argparse.ArgumentTypeError(f"must name each once; got {text!r}")
    return values


def _grading_list(text: str) -> tuple[str, ...]:
    allowed = sections.choices("quilt", "row_grading")
    values = tuple(v.strip() for v in text.split(",") if v.strip())
    bad = [v for v in values if v not in allowed]
    if bad or not values:
        raise argparse.ArgumentTypeError(f"must be {' and/or '.join(allowed)}, comma-separated; got {text!r}")
    return values


class _Parser(argparse.ArgumentParser):
    """argparse with the one-line error of every other bad input (no usage block), exit code 2."""

    def error(self, message: str):
        message = message[len("argument "):] if message.startswith("argument ") else message
        self.exit(2, f"quiltroll: error: {one_line(message)} (see {self.prog} --help)\n")


def parser(description: str) -> argparse.ArgumentParser:
    """The ``quiltroll`` command's parser, its subcommands and their options."""
    p = _Parser(prog="quiltroll", description=description)
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="simulate a roll-up and write timeseries, summary, scenario, plot")
    run.add_argument("scenario", nargs="?", help="scenario TOML (overlays the built-in paper default)")
    run.add_argument("--out", help="output directory (default: runs/default)")
    run.add_argument("--duration", type=_duration,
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
    st.add_argument("--duration", type=_duration,
                    help="simulated time per case [s] (default: until wound; deviation: 60)")
    st.add_argument("--scheduler", metavar="ADDRESS",
                    help="run the cases on a Dask cluster (scheduler address, e.g. tcp://host:8786) instead of --jobs")
    st.add_argument("--grid", choices=[g for g in sections.choices("quilt", "grid") if g != sections.AUTO],
                    default="reduced",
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
    sz.add_argument("--duration", type=_duration, help="simulated time per condition [s] (default: wound and released)")
    sz.add_argument("--quick", action="store_true",
                    help="size from the semi-analytic roll alone (seconds, no simulation; quiltroll.roll_model)")
    sz.add_argument("--optimise", action="store_true",
                    help="search layout x gearbox x tube for the design of least cost on the semi-analytic roll, "
                         "then simulate the winner and the runner-up (with --quick: the search alone)")
    rn = sub.add_parser("render", help="snapshots, side view and animation of a run (headless)")
    rn.add_argument("source", help="a run directory (from 'quiltroll run') or a scenario TOML to run first")
    rn.add_argument("--times", type=_float_list, help="snapshot times [s] (default: 5 evenly spread)")
    rn.add_argument("--out", help="output directory (default: RUN_DIR/render, or runs/render)")
    rn.add_argument("--video", action="store_true", help="also write an MP4 animation of the whole run")
    rn.add_argument("--fps", type=_positive, default=10.0, help="animation frame rate (default 10)")
    rn.add_argument("--duration", type=_duration, help="with a scenario: simulated time [s]")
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


def _float_list(text: str) -> tuple[float, ...]:
    vals = _split(text, float)
    if not vals or not all(math.isfinite(v) and v >= 0 for v in vals):
        raise argparse.ArgumentTypeError(f"must be comma-separated times >= 0; got {text!r}")
    return vals


def _calibration(text: str) -> tuple[float, float, float]:
    vals = _split(text, float)
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise argparse.ArgumentTypeError(f"must be three numbers I0_A,T_NM,I_A; got {text!r}")
    return vals
