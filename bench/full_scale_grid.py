"""The 60 m template's grid on the paper's rigid fragments: its own 166 graded rows against 250.

The whole reduced roll-up of ``liaoshen_60x8``, dry, at 16.8 deg/s (the 1:5 model's speed, at
which docs/assumptions.md's table, "Full-scale templates", was measured), on the rigid fragments
(box, no felt compliance, no clamp), the two grids side by side in two worker processes. It prints
each grid's mean torque and 1 s peak of the roll-up and their changes; docs/assumptions.md claims
the mean within 4 % (measured 0.8 %) and the 1 s peak within 5 % (measured 3.4 %), exit 1 if not.

Until 25 December 2026 this was ``tests/test_rollup_slow.py::test_full_scale_template_grid_is_converged``,
a slow test: 1567 s of CI's 5400, on a model the sizing no longer uses (the felt since issue 26).

    python bench/full_scale_grid.py [--jobs 2]
"""

from __future__ import annotations

import argparse
import sys

from quiltroll import scenario_io, studies, sweep

RIGID = {"fragment_shape": "box", "compression_modulus_Pa": 0.0, "clamp_length_m": 0.0}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    sc = scenario_io.load("liaoshen_60x8").replace(quilt=RIGID, drive={"speed_deg_s": 16.8})
    res = sweep.run_many({"template": sc, "finer": sc.replace(quilt={"rows": 250})}, jobs=args.jobs)
    figures = {}
    for name, r in res.items():
        up = {k: v[r.channels["phase"] == 0] for k, v in r.channels.items()}
        figures[name] = (r.summary.mean_torque_Nm, float(studies.smoothed(up, 1.0).max()))
        print(f"{name}: {r.summary.stop_reason} after {r.summary.sim_s:.1f} s simulated in {r.summary.wall_s:.0f} s "
              f"wall; mean {figures[name][0]:.1f} N m, 1 s peak {figures[name][1]:.1f} N m")
    (mean, peak), (mean_fine, peak_fine) = figures["template"], figures["finer"]
    d_mean, d_peak = mean / mean_fine - 1, peak / peak_fine - 1
    print(f"166 rows against 250: mean {d_mean:+.1%} (claimed within 4 %), 1 s peak {d_peak:+.1%} (within 5 %)")
    wound = all(r.summary.stop_reason == "wound" for r in res.values())
    return 0 if wound and abs(d_mean) <= 0.04 and abs(d_peak) <= 0.05 else 1


if __name__ == "__main__":
    sys.exit(main())
