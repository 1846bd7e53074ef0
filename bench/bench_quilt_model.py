"""The quilt model of issue 26 against the one before it, back to back in one script: the default
(round fragments on the felt's compression, the 5 cm clamp) and `examples/rigid_contacts.toml`
(box fragments on MuJoCo's contacts, the ball tie: the default until issue 26), each a whole
roll-up of the reduced model on the default's 70 graded rows, one after the other in this process.

    python bench/bench_quilt_model.py [--rows 70] [--core 0] [--in-3d]

Prints each one's wall time, steps, contacts per step and torque figures, and the wall-time ratio
(new / old). ``--core T`` runs the new model with ``numerics.core_turns = T`` as well; ``--in-3d``
the new model built in 3D as well (capsules, the roof's hull, a ball at the ridge: what the
planar quilt replaced, ``model.quilt.planar_quilt``). Compare only runs made back to back.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from quiltroll import scenario_io
from quiltroll.engine import simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _run(label: str, sc) -> float:
    t0 = time.perf_counter()
    res = simulate(sc)
    wall = time.perf_counter() - t0
    s = res.summary.to_dict()
    print(f"{label}: {wall:.1f} s wall, {s['steps']} steps, {s['mean_contacts']:.0f} contacts, stop {s['stop_reason']} "
          f"at {s['sim_s']:.1f} s; peak {s['max_torque_Nm']:.2f}, 1 s peak {s['peak_1s_Nm']:.2f} at "
          f"{s['slope_at_max_deg']:.1f} deg, mean {s['mean_torque_Nm']:.2f} N m")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rows", type=int, default=70)
    ap.add_argument("--core", type=float, default=0.0)
    ap.add_argument("--in-3d", action="store_true")
    args = ap.parse_args()
    rows = {"quilt": {"rows": args.rows}}
    new = _run("round felt, clamp", scenario_io.load(None, rows))
    old = _run("box, MuJoCo's contacts", scenario_io.load(EXAMPLES / "rigid_contacts.toml", rows))
    print(f"wall ratio new / old: {new / old:.2f}")
    if args.core > 0:
        core = _run(f"round felt, clamp, core {args.core:g} turns",
                    scenario_io.load(None, rows | {"numerics": {"core_turns": args.core}}))
        print(f"wall ratio core / new: {core / new:.2f}")
    if args.in_3d:
        import importlib

        importlib.import_module("quiltroll.model.build").planar_quilt = lambda sc: False  # decided there once
        in_3d = _run("round felt, clamp, in 3D", scenario_io.load(None, rows))
        print(f"wall ratio planar / 3D: {new / in_3d:.2f}")


if __name__ == "__main__":
    main()
