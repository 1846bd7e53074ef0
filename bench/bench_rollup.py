"""Speed benchmark: the default 3D roll-up for a fixed simulated time (or the whole roll-up).

Prints wall seconds per simulated second, steps/s, contacts and torque statistics, and the ratio
to the target (issue 2: the full default roll-up at <= 2 wall s per simulated second on the
2-core reference machine; a ratio <= 1 meets it).

    python bench/bench_rollup.py            # 20 s of the default 3D model + the 1-column model
    python bench/bench_rollup.py --full     # the whole default roll-up (about 5 minutes)
"""

from __future__ import annotations

import argparse
import platform

import mujoco
import numpy as np

from quiltroll import engine, presets

TARGET_WALL_PER_SIM = 2.0


def bench(label: str, sc, duration_s: float | None) -> dict:
    res = engine.simulate(sc, duration_s=duration_s)
    s = res.summary
    tq = res.channels["torque_Nm"]
    row = {
        "case": label,
        "sim_s": s["sim_s"],
        "wall_s": s["wall_s"],
        "wall_per_sim": s["wall_s_per_sim_s"],
        "ratio_to_target": s["wall_s_per_sim_s"] / TARGET_WALL_PER_SIM,
        "steps_per_s": s["steps"] / s["wall_s"],
        "dt_ms": s["dt_s"] * 1e3,
        "contacts": s["mean_contacts"],
        "torque_max": float(tq.max()),
        "torque_mean": float(tq.mean()),
        "torque_std": float(tq.std()),
        "dev_theory": s["mean_abs_dev_from_theory_Nm"],
        "stop": s["stop_reason"],
    }
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=20.0, help="simulated seconds per case (default 20)")
    ap.add_argument("--full", action="store_true", help="run the whole default roll-up instead")
    args = ap.parse_args()
    duration = None if args.full else args.sim_s
    base = presets.default()
    rows = [bench("default 3D (35 x 10)", base, duration),
            bench("1 column, full width", base.replace(quilt={"columns": 1}), duration)]
    print(f"quiltroll bench  mujoco {mujoco.__version__}  numpy {np.__version__}  "
          f"python {platform.python_version()}  {platform.machine()}")
    cols = ["case", "sim_s", "wall_s", "wall_per_sim", "ratio_to_target", "steps_per_s", "dt_ms", "contacts",
            "torque_max", "torque_mean", "torque_std", "dev_theory", "stop"]
    print("  ".join(f"{c:>15s}" if c != "case" else f"{c:<22s}" for c in cols))
    for r in rows:
        print("  ".join(f"{r[c]:<22s}" if c == "case" else (f"{r[c]:>15.3f}" if isinstance(r[c], float)
                                                            else f"{r[c]:>15}") for c in cols))
    print(f"target: wall s per simulated s <= {TARGET_WALL_PER_SIM} for the default 3D roll-up "
          "(ratio_to_target <= 1 meets it); torque in N m")


if __name__ == "__main__":
    main()
