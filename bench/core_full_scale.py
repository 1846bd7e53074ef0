"""The tight-roll core at full scale (issue 38 item 1): ``liaoshen_60x8``, dry, its own grid, the
whole roll-up all awake and with ``numerics.core_turns`` (default 2), side by side in two worker
processes. Prints each run's 1 s peak, mean, time to wind, contact points a step and wall time;
the walls are back to back only in that the two ran at once on two cores.

    python bench/core_full_scale.py [--turns 2] [--template liaoshen_60x8]
"""

from __future__ import annotations

import argparse

from quiltroll import scenario_io, sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--turns", type=float, default=2.0)
    ap.add_argument("--template", default="liaoshen_60x8")
    args = ap.parse_args()
    sc = scenario_io.load(args.template)
    res = sweep.run_many({"awake": sc, "core": sc.replace(numerics={"core_turns": args.turns})}, jobs=2)
    awake = res["awake"].summary
    for name, r in res.items():
        s = r.summary
        rel = "" if name == "awake" else (f" ({s.peak_1s_Nm / awake.peak_1s_Nm - 1:+.1%}, "
                                          f"{s.mean_torque_Nm / awake.mean_torque_Nm - 1:+.1%})")
        print(f"{name}: {s.stop_reason} at {s.sim_s:.1f} s, 1 s peak {s.peak_1s_Nm:.1f} N m, mean "
              f"{s.mean_torque_Nm:.1f} N m{rel}; {s.mean_contacts:.0f} contacts a step; wall {s.wall_s:.0f} s; "
              f"core {s.to_dict().get('core')}")


if __name__ == "__main__":
    main()
