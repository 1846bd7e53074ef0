"""MuJoCo roll-ups for the two-methods comparison (issue 25), one after another.

Each run is a roll-up only (``drive.direction = "roll_up"``), called through
:func:`quiltroll.engine.simulate` (not ``quiltroll run``), and appends one row to
``bench/two_methods_mujoco.csv`` as soon as it finishes (header written once, flushed after
each row, so partial results survive). A run already in the CSV (same case, contacts and rows)
is skipped. "felt" contacts: ``quilt.compression_modulus_Pa = 5000``; "rigid": the scenario's
own value (0: MuJoCo's contacts). ``quilt.row_grading`` and ``quilt.grid`` stay as the scenario
has them. "wet" is the template's wet condition applied exactly as ``quiltroll size`` applies it
(:func:`quiltroll.conditions.apply`; the built-in ``wet`` where the file has no
``[conditions.wet]``). A grid the scenario checks refuse is not recorded (its error is printed).

    python bench/two_methods_runs.py                         # the whole list, in order
    python bench/two_methods_runs.py --only default          # the runs of one case
    python bench/two_methods_runs.py --only default --rows 35 --duration 5   # a quick check
    python bench/two_methods_runs.py --list                  # the runs, without running them
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from quiltroll import conditions, engine, scenario, scenario_io
from quiltroll.errors import ScenarioError
from quiltroll.presets.table2 import TABLE2

ROOT = Path(__file__).resolve().parent.parent
CSV_PATH = ROOT / "bench" / "two_methods_mujoco.csv"
FELT_MODULUS_PA = 5000.0

COLUMNS = ["case", "contacts", "rows", "row_grading", "grid", "peak_1s_Nm", "mean_torque_Nm", "max_torque_Nm",
           "slope_at_peak_1s_deg", "t_at_peak_1s_s", "max_theory_torque_Nm", "mean_ratio_to_theory",
           "final_rolled_length_m", "stop_reason", "stable", "sim_s", "wall_s", "commit"]
SUMMARY_KEYS = COLUMNS[5:-1]


# --- the scenarios ------------------------------------------------------------------------------

def _default() -> scenario.Scenario:
    return scenario_io.default()


def _case(name: str) -> Callable[[], scenario.Scenario]:
    return lambda: scenario_io.default().replace(**TABLE2[name])


def _thin_shaft() -> scenario.Scenario:
    return scenario_io.load(ROOT / "examples" / "thin_shaft_points.toml")


def _liaoshen(cond_name: str) -> Callable[[], scenario.Scenario]:
    def make() -> scenario.Scenario:
        base, conds = scenario_io.load_conditions("liaoshen_60x8")
        if cond_name == "dry":
            return base  # the template as it is
        # as `quiltroll size` picks it: the file's own condition of that name, else the built-in one
        pool = dict(conditions.DEFAULTS) | {c.name: c for c in conds}
        return conditions.apply(base, pool[cond_name])
    return make


@dataclass
class Spec:
    case: str
    contacts: str                 # "felt" or "rigid"
    make: Callable[[], scenario.Scenario]
    rows: list[int | None] = field(default_factory=lambda: [None])
    """Candidate rows, the first the checks accept is run (None: the scenario's own rows)."""

    @property
    def label(self) -> str:
        rows = "own" if self.rows == [None] else (str(self.rows[0]) if len(self.rows) == 1
                                                 else f"{self.rows[0]}..{self.rows[-1]}")
        return f"{self.case} {self.contacts} rows={rows}"


RUNS: list[Spec] = [
    Spec("default", "felt", _default, [35]),
    Spec("default", "felt", _default, [70]),
    Spec("case2", "rigid", _case("case2_t2.0cm_L300cm"), [70]),
    Spec("case2", "felt", _case("case2_t2.0cm_L300cm"), [70]),
    Spec("case4", "felt", _case("case4_t1.5cm_L200cm"), [70]),
    Spec("thin_shaft", "felt", _thin_shaft, [70]),
    Spec("liaoshen_dry", "rigid", _liaoshen("dry")),
    Spec("liaoshen_wet", "rigid", _liaoshen("wet")),
    Spec("liaoshen_dry", "felt", _liaoshen("dry")),
    Spec("liaoshen_wet", "felt", _liaoshen("wet")),
    # if time allows: the finest rows of 100-140 the checks accept, then the default at 100
    Spec("case2", "rigid", _case("case2_t2.0cm_L300cm"), list(range(140, 99, -1))),
    Spec("default", "felt", _default, [100]),
]


def build(spec: Spec) -> scenario.Scenario:
    """The spec's scenario (roll-up only, its contacts, the first accepted rows); raises the
    ScenarioError of the last candidate when the checks refuse them all."""
    base = spec.make()
    changes: dict = {"drive": {"direction": "roll_up"}}
    if spec.contacts == "felt":
        changes["quilt"] = {"compression_modulus_Pa": FELT_MODULUS_PA}
    elif spec.contacts != "rigid":
        raise ValueError(spec.contacts)
    sc = base.replace(**changes)
    err = None
    for rows in spec.rows:
        try:
            cand = sc if rows is None else sc.replace(quilt={"rows": rows})
            cand.row_lengths_m  # the grading, checked now rather than at the build
            return cand
        except ScenarioError as exc:
            err = exc
    raise err


# --- the CSV ------------------------------------------------------------------------------------

def done_keys(path: Path) -> set[tuple[str, str, int]]:
    if not path.exists() or path.stat().st_size == 0:
        return set()
    with path.open(newline="") as fh:
        return {(r["case"], r["contacts"], int(r["rows"])) for r in csv.DictReader(fh)}


def append_row(path: Path, row: dict) -> None:
    new = not path.exists() or path.stat().st_size == 0
    with path.open("a", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        if new:
            w.writeheader()
        w.writerow(row)
        fh.flush()


def commit() -> str:
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout.strip()


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.10g}"
    return v


# --- main ---------------------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", metavar="NAME",
                    help="run only the runs of this case (repeatable), e.g. default, case2, liaoshen_wet")
    ap.add_argument("--rows", type=int, action="append", metavar="N",
                    help="run only the runs whose candidate rows include N (repeatable)")
    ap.add_argument("--csv", type=Path, default=CSV_PATH, help=f"CSV to append to (default {CSV_PATH})")
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds (a quick check; default: the scenario's)")
    ap.add_argument("--list", action="store_true", help="list the runs and exit")
    args = ap.parse_args(argv)

    specs = [s for s in RUNS if (not args.only or s.case in args.only)
             and (not args.rows or any(r in s.rows for r in args.rows))]
    if args.only:
        unknown = set(args.only) - {s.case for s in RUNS}
        if unknown:
            ap.error(f"--only: unknown case(s) {', '.join(sorted(unknown))}; known: "
                     f"{', '.join(dict.fromkeys(s.case for s in RUNS))}")
    if args.list:
        for s in specs:
            print(s.label)
        return 0

    rev = commit()
    for spec in specs:
        try:
            sc = build(spec)
        except ScenarioError as exc:
            print(f"[{spec.label}] refused: {exc}", flush=True)
            continue
        key = (spec.case, spec.contacts, sc.n_rows)
        if key in done_keys(args.csv):
            print(f"[{spec.label}] skipped: {spec.case} {spec.contacts} {sc.n_rows} rows already in {args.csv}",
                  flush=True)
            continue
        print(f"[{spec.label}] start {time.strftime('%H:%M:%S')}: {sc.n_rows} rows ({sc.quilt.row_grading}), "
              f"grid {sc.quilt.grid} -> {sc.quilt.built_grid}, E_c {sc.quilt.compression_modulus_Pa:g} Pa, "
              f"added load {sc.quilt.added_load_kg_m2:g} kg/m^2, friction roof/shaft/quilt "
              f"{sc.contact.friction_roof:g}/{sc.contact.friction_shaft:g}/{sc.contact.friction_quilt:g}",
              flush=True)
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                res = engine.simulate(sc, duration_s=args.duration)
        except ScenarioError as exc:
            print(f"[{spec.label}] refused: {exc}", flush=True)
            continue
        except Exception as exc:  # noqa: BLE001 -- an unattended list goes on to the next run
            print(f"[{spec.label}] FAILED after {time.perf_counter() - t0:.0f} s: {type(exc).__name__}: {exc}",
                  flush=True)
            continue
        s = res.summary.to_dict()
        row = {"case": spec.case, "contacts": spec.contacts, "rows": sc.n_rows, "row_grading": sc.quilt.row_grading,
               "grid": sc.quilt.built_grid, "commit": rev}
        row |= {k: _fmt(s.get(k, "")) for k in SUMMARY_KEYS}
        append_row(args.csv, row)
        print(f"[{spec.label}] done in {time.perf_counter() - t0:.0f} s (wall_s {s['wall_s']:.1f}): "
              f"stop {s['stop_reason']}, stable {s['stable']}, sim {s['sim_s']:.1f} s, "
              f"peak_1s {s['peak_1s_Nm']:.4g} N m, mean {s['mean_torque_Nm']:.4g} N m", flush=True)
        for w in s.get("warnings", []):
            print(f"[{spec.label}]   summary warning: {w}", flush=True)
        for w in caught:
            print(f"[{spec.label}]   python warning: {w.category.__name__}: {w.message}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
