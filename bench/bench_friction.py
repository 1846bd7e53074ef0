"""Static friction (issue 37): what each remedy for MuJoCo's creeping friction costs on the
default roll-up, back to back in one process.

Runs the whole default roll-up (70 graded rows, reduced planar model) with

- ``soft``: pyramidal cones, impratio 1, no noslip pass (the default until issue 37),
- ``noslip``: the same with ``numerics.noslip_iterations`` = 10 (MuJoCo's islands off),
- ``elliptic``: elliptic cones at ``contact.impratio`` = 100 (the default since issue 37),
- ``elliptic10``, ``elliptic1000``: the same at impratio 10 and 1000 (does the torque converge?),

and prints for each the wall time and its ratio to ``soft``, the 1 s peak, the mean torque, the
wound time and the contact points a step. The creep itself is measured in
tests/test_friction.py.

    python bench/bench_friction.py --only soft,elliptic,elliptic10,elliptic1000   # about 3 minutes
    python bench/bench_friction.py              # all: about 15 minutes on 2 cores (noslip is 17x)
    python bench/bench_friction.py --sim-s 40   # the first 40 s of each only

Measurements: bench/NOTES.md.
"""

from __future__ import annotations

import argparse
import platform

from quiltroll import engine, scenario_io

REMEDIES = {
    "soft": ({"cone": "pyramidal", "impratio": 1.0}, {"noslip_iterations": 0}),
    "noslip": ({"cone": "pyramidal", "impratio": 1.0}, {"noslip_iterations": 10}),
    "elliptic": ({"cone": "elliptic", "impratio": 100.0}, {"noslip_iterations": 0}),
    "elliptic10": ({"cone": "elliptic", "impratio": 10.0}, {"noslip_iterations": 0}),
    "elliptic1000": ({"cone": "elliptic", "impratio": 1000.0}, {"noslip_iterations": 0}),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=None, help="simulated seconds of each (default: the whole roll-up)")
    ap.add_argument("--only", default=",".join(REMEDIES), help="remedies to run, comma-separated; the first is the base")
    args = ap.parse_args()
    base = scenario_io.default()
    print(f"{platform.node()}: default roll-up, {base.n_rows} rows, back to back")
    rows, wall0 = [], None
    for name in args.only.split(","):
        contact, numerics = REMEDIES[name]
        res = engine.simulate(base.replace(contact=contact, numerics=numerics), duration_s=args.sim_s)
        s = res.summary
        wall0 = s.wall_s if wall0 is None else wall0
        rows.append((name, s.wall_s, s.wall_s / wall0, s.peak_1s_Nm, s.mean_torque_Nm, s.sim_s, s.stop_reason,
                     s.mean_contacts))
        print(f"{name:9s} wall {s.wall_s:7.1f} s ({s.wall_s / wall0:.2f}x {args.only.split(',')[0]}), "
              f"1 s peak {s.peak_1s_Nm:.2f} N m, mean {s.mean_torque_Nm:.2f} N m, {s.stop_reason} at {s.sim_s:.2f} s, "
              f"{s.mean_contacts:.0f} contacts", flush=True)


if __name__ == "__main__":
    main()
