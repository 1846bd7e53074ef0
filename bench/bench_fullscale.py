"""Full-scale greenhouse (issue 6): wall time and peak memory of examples/fullscale_liaoshen.toml.

Runs the reduced model (one column of full width) for the whole roll-up, and the 3D grid
(83 x 10 fragments) for ``--sim-s`` simulated seconds, each in its own process so that the peak
resident memory (``ru_maxrss``) is that case's alone.

    python bench/bench_fullscale.py [--sim-s 10]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
from pathlib import Path

SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "fullscale_liaoshen.toml"


def _case(grid: str, duration: float | None) -> dict:
    from quiltroll import engine, scenario_io, theory

    sc = scenario_io.load(SCENARIO, overrides={"quilt": {"grid": grid}})
    res = engine.simulate(sc, duration_s=duration)
    s, ch = res.summary.to_dict(), res.channels
    return {"grid": grid, "fragments": s["fragments"], "sim_s": s["sim_s"], "wall_s": s["wall_s"],
            "wall_per_sim": s["wall_s_per_sim_s"], "stop": s["stop_reason"], "contacts": s["mean_contacts"],
            "peak_Nm": float(ch["torque_Nm"].max()), "theory_peak_Nm": float(theory.theory_curve(sc)["theory_torque_Nm"].max()),
            "max_rss_MiB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--case":
        grid, duration = sys.argv[2], None if sys.argv[3] == "auto" else float(sys.argv[3])
        print(json.dumps(_case(grid, duration)))
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=10.0, help="simulated seconds of the 3D case (default 10)")
    args = ap.parse_args()
    for grid, duration in (("reduced", "auto"), ("full", str(args.sim_s))):
        out = subprocess.run([sys.executable, __file__, "--case", grid, duration], check=True,
                             capture_output=True, text=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        print(f"{grid:8s} {r['fragments']:5d} fragments  {r['sim_s']:7.1f} s simulated ({r['stop']})  "
              f"{r['wall_s']:7.1f} s wall  {r['wall_per_sim']:6.2f} wall s/sim s  {r['contacts']:6.0f} contacts  "
              f"peak {r['peak_Nm']:7.1f} N m (theory {r['theory_peak_Nm']:.1f})  max RSS {r['max_rss_MiB']:.0f} MiB")


if __name__ == "__main__":
    main()
