"""Speed benchmark (issue 6): the default 3D model, the reduced model and its refinements, and a sweep.

Prints, side by side, wall seconds per simulated second, steps/s and contacts for

- the default 3D scenario (35 x 10 fragments; ``--sim-s`` of it, or the whole roll-up with ``--full``),
  with the laid quilt asleep (the default) and all awake (``numerics.sleep_ahead_m = 0``),
- the reduced model (``quilt.grid = "reduced"``: one column of full width) at 35, 70 and 140 rows,
  each a whole roll-up,
- a sweep of 4 reduced scenarios on 1 and on 2 worker processes (speed-up),

and the ratio of each to its target on the 2-core reference machine (a ratio <= 1 meets it):
default 3D <= 0.9 wall s per simulated s; the reduced 140-row roll-up < 10 s wall; with
``--table2``, the Table 2 study with the reduced model < 60 s wall.

    python bench/bench_rollup.py                  # about 4 minutes on 2 cores
    python bench/bench_rollup.py --full --table2  # whole default 3D roll-up too (about 5 minutes more)
    python bench/bench_rollup.py --repeat 3       # the fastest of 3 runs of each case (the machine drifts)

Measurements and what each change bought: bench/NOTES.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

# headless pictures in the Table 2 study: MuJoCo picks its OpenGL backend when first imported
os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np

from quiltroll import engine, scenario_io, studies, sweep

TARGET_3D_WALL_PER_SIM = 0.9
TARGET_REDUCED140_WALL_S = 10.0
TARGET_TABLE2_WALL_S = 60.0


def bench(label: str, sc, duration_s: float | None, target: tuple[str, float] | None, repeat: int = 1) -> dict:
    """One case: the fastest of ``repeat`` runs (the runs are deterministic; only the wall time
    differs, and on a shared machine it drifts)."""
    runs = [engine.simulate(sc, duration_s=duration_s) for _ in range(repeat)]
    res = min(runs, key=lambda r: r.summary.wall_s)
    s = res.summary.to_dict()
    tq = res.channels["torque_Nm"]
    ratio = ""
    if target is not None:
        kind, value = target
        ratio = f"{(s['wall_s_per_sim_s'] if kind == 'per_sim' else s['wall_s']) / value:.2f}"
    return {"case": label, "sim_s": s["sim_s"], "wall_s": s["wall_s"], "wall_per_sim": s["wall_s_per_sim_s"],
            "steps_per_s": s["steps"] / s["wall_s"], "contacts": s["mean_contacts"], "peak_Nm": float(tq.max()),
            "mean_Nm": float(tq.mean()), "stop": s["stop_reason"], "ratio": ratio}


def sweep_speedup() -> dict:
    base = scenario_io.default().replace(quilt={"grid": "reduced"})
    scs = {f"t{t:.3f}": base.replace(quilt={"thickness_m": t}) for t in (0.012, 0.015, 0.018, 0.02)}
    wall = {}
    for jobs in (1, 2):
        t0 = time.perf_counter()
        sweep.run_many(scs, jobs=jobs, duration_s=30.0)
        wall[jobs] = time.perf_counter() - t0
    return {"wall_1_s": wall[1], "wall_2_s": wall[2], "speedup": wall[1] / wall[2]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=20.0, help="simulated seconds of the 3D case (default 20)")
    ap.add_argument("--full", action="store_true", help="the whole default 3D roll-up")
    ap.add_argument("--table2", action="store_true", help="also time the Table 2 study (reduced model, all cores)")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each case; the fastest is reported (default 1)")
    args = ap.parse_args()
    base = scenario_io.default()
    red = base.replace(quilt={"grid": "reduced"})
    sim_3d = None if args.full else args.sim_s
    awake = {"numerics": {"sleep_ahead_m": 0}}
    n = args.repeat
    rows = [bench("default 3D (35 x 10)", base, sim_3d, ("per_sim", TARGET_3D_WALL_PER_SIM), n),
            bench("  same, all awake", base.replace(**awake), sim_3d, ("per_sim", TARGET_3D_WALL_PER_SIM), n),
            bench("reduced, 35 rows", red, None, None, n),
            bench("reduced, 70 rows", red.replace(quilt={"rows": 70}), None, None, n),
            bench("reduced, 140 rows", red.replace(quilt={"rows": 140}), None, ("wall", TARGET_REDUCED140_WALL_S), n)]
    print(f"quiltroll bench  mujoco {mujoco.__version__}  numpy {np.__version__}  "
          f"python {platform.python_version()}  {platform.machine()}")
    cols = ["case", "sim_s", "wall_s", "wall_per_sim", "steps_per_s", "contacts", "peak_Nm", "mean_Nm", "stop", "ratio"]
    print("  ".join(f"{c:<22s}" if c == "case" else f"{c:>12s}" for c in cols))
    for r in rows:
        print("  ".join(f"{r[c]:<22s}" if c == "case" else (f"{r[c]:>12.3f}" if isinstance(r[c], float)
                                                            else f"{r[c]:>12}") for c in cols))
    sw = sweep_speedup()
    print(f"sweep of 4 reduced cases (30 s each): 1 worker {sw['wall_1_s']:.1f} s, 2 workers {sw['wall_2_s']:.1f} s, "
          f"speed-up {sw['speedup']:.2f} (ideal 2.00)")
    if args.table2:
        with tempfile.TemporaryDirectory() as tmp:
            res = studies.table2(tmp, red, jobs=2)
        print(f"Table 2 study (reduced, 2 workers): {res.wall_s:.1f} s wall, ratio {res.wall_s / TARGET_TABLE2_WALL_S:.2f}")
    print(f"targets (ratio <= 1 meets it): default 3D <= {TARGET_3D_WALL_PER_SIM} wall s per simulated s "
          f"(ratio of wall_per_sim); reduced 140 rows whole roll-up < {TARGET_REDUCED140_WALL_S:.0f} s wall; "
          f"Table 2 study < {TARGET_TABLE2_WALL_S:.0f} s wall")


if __name__ == "__main__":
    main()
