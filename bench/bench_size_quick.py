"""`quiltroll size --quick` (the semi-analytic roll, issue 25) against `quiltroll size` (the
simulation) on the 60 m Liaoshen template, back to back in one script: wall times and their ratio.

    python bench/bench_size_quick.py [--jobs 2] [--conditions dry]

The full sizing runs the conditions named (default: dry alone, a roll-up and release with its
half-rows companion; all four take 20-34 min on 2 cores); the quick one runs all four. The ratio
printed is per condition: full wall / conditions over quick wall / 4. Compare only runs made back
to back.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _size(args: list[str], out: str) -> tuple[float, dict]:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "quiltroll", "size", "liaoshen_60x8", "--out", out, *args], check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0, json.loads((Path(out) / "sizing.json").read_text())


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--conditions", default="dry")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        quick_s, quick = _size(["--quick"], f"{tmp}/quick")
        full_s, full = _size(["--jobs", str(args.jobs), "--conditions", args.conditions], f"{tmp}/full")
    n = len(args.conditions.split(","))
    print(f"quick, 4 conditions: {quick_s:.1f} s wall; full, {n} condition(s) on {args.jobs} workers: {full_s:.0f} s wall; "
          f"per condition {full_s / n:.0f} s against {quick_s / 4:.2f} s, ratio {(full_s / n) / (quick_s / 4):.0f}")
    for name, info in (("quick", quick), ("full", full)):
        print(f"{name}: {info['answer']}")
    for r in full["rows"]:
        if r["layout"] == "middle":
            q = next(x for x in quick["rows"] if x["layout"] == "middle" and x["condition"] == r["condition"])
            print(f"{r['condition']}: 1 s peak simulated {r['peak_1s_Nm']:.0f} N m (design {r['design_Nm']:.0f}), "
                  f"semi-analytic {q['peak_1s_Nm']:.0f} N m, simulation / model {r['sim_over_model']:.2f}")


if __name__ == "__main__":
    main()
