"""Deviation at full scale (issue 14): wall time and peak memory of the 60 s run of the 60 m
double-side machine (examples/fullscale_double.toml with a cause, default the speed mismatch).

Runs in its own process so that the peak resident memory (``ru_maxrss``) is that run's alone, and
prints the ratios to the targets: the wall time to ``TARGET_WALL_S`` and the memory to
``TARGET_RSS_MIB``.

    python bench/bench_deviation.py [--cause mismatch] [--sim-s 60] [--control]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

TARGET_WALL_S = 600.0
"""Target: the 60 s run in 10 min on 2 cores (the issue's run, a laptop's coffee break)."""

TARGET_RSS_MIB = 1024.0
"""Target: under 1 GiB (a laptop runs two beside a browser)."""


def _case(cause: str, sim_s: float, control: bool) -> dict:
    from quiltroll import engine, scenario_io

    path = EXAMPLES / ("fullscale_double.toml" if cause == "none" else f"deviation_{cause}.toml")
    sc = scenario_io.load(path, overrides={"control": {"enabled": control}})
    res = engine.simulate(sc, duration_s=sim_s)
    s = res.summary.to_dict()
    return {"cause": cause, "control": control, "fragments": s["fragments"], "sim_s": s["sim_s"], "wall_s": s["wall_s"],
            "wall_per_sim": s["wall_s_per_sim_s"], "stop": s["stop_reason"], "contacts": s["mean_contacts"],
            "skew_deg": float(res.channels["skew_deg"][-1]), "max_rss_MiB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--case":
        print(json.dumps(_case(sys.argv[2], float(sys.argv[3]), sys.argv[4] == "on")))
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cause", default="mismatch", help="none, thickness, length, patch or mismatch (default mismatch)")
    ap.add_argument("--sim-s", type=float, default=60.0, help="simulated seconds (default 60)")
    ap.add_argument("--control", action="store_true", help="with the PI correction")
    args = ap.parse_args()
    out = subprocess.run([sys.executable, __file__, "--case", args.cause, str(args.sim_s), "on" if args.control else "off"],
                         check=True, capture_output=True, text=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    print(f"{r['cause']} (correction {'on' if r['control'] else 'off'}): {r['fragments']} fragments, {r['sim_s']:.1f} s "
          f"simulated ({r['stop']}), {r['wall_s']:.1f} s wall, {r['wall_per_sim']:.2f} wall s/sim s, "
          f"{r['contacts']:.0f} contacts, skew {r['skew_deg']:+.4f} deg, max RSS {r['max_rss_MiB']:.0f} MiB")
    print(f"ratio to targets: wall {r['wall_s'] / TARGET_WALL_S:.2f} (of {TARGET_WALL_S:.0f} s), "
          f"memory {r['max_rss_MiB'] / TARGET_RSS_MIB:.2f} (of {TARGET_RSS_MIB:.0f} MiB)")


if __name__ == "__main__":
    main()
