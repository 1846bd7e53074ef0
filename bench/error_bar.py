"""Candidate error bars for a run's 1 s peak and mean against its true grid error (issue 38 item 5).

Whole roll-ups of the default, Table 2 case 4 (a 2 m quilt) and ``examples/thin_shaft_points.toml``
on graded rows (default 35, 49, 70), two at a time. For each it prints the figures and, for the
70-row answer, the bars:

- ``half``: ``|f70 - f35|``, today's companion on half the rows;
- ``root2``: ``|f70 - f49| / (sqrt 2 - 1)``, a companion on rows / sqrt 2 read at first order;
- ``root2_p``: the same at the order the three grids show, ``p = log2(|f35 - f49| / |f49 - f70|)``
  read on steps of sqrt 2 (none where the changes grow or change sign),

beside the true error, ``|f70 - f_finest|``, with ``f_finest`` the converged figures of the
README ("The quilt model": 280 rows; the default's at rods 0.5 h), :data:`FINEST`.

    python bench/error_bar.py [--rows 35 49 70] [--jobs 2]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from quiltroll import scenario_io, sweep
from quiltroll.presets.table2 import TABLE2

ROOT = Path(__file__).resolve().parents[1]
FINEST = {"default": (17.09, 11.28), "case4": (11.71, 8.52), "thin": (7.98, 5.72)}
"""The README's finest figures (1 s peak, mean) [N m], 280 graded rows (25 December 2026)."""


def cases() -> dict:
    base = scenario_io.default()
    return {"default": base, "case4": base.replace(**TABLE2["case4_t1.5cm_L200cm"]),
            "thin": scenario_io.load(ROOT / "examples" / "thin_shaft_points.toml")}


def bars(f: dict[int, float], rows: list[int]) -> tuple[dict, float | None]:
    """The candidate bars [N m] for the finest of ``rows`` (figure per row count ``f``), and the
    observed order per halving (None where the changes grow or change sign)."""
    a, b, c = (f[r] for r in rows[-3:])
    out = {"half": abs(c - a), "root2": abs(c - b) / (math.sqrt(2) - 1)}
    d1, d2 = a - b, b - c
    if d1 * d2 > 0 and abs(d1) > abs(d2):
        p = 2 * math.log2(abs(d1) / abs(d2))  # per halving, read on two steps of sqrt 2
        out["root2_p"] = abs(d2) / (2 ** (p / 2) - 1)
        return out, p
    return out, None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", type=int, nargs="+", default=[35, 49, 70])
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    scs = {f"{name}_{n}": sc.replace(quilt={"rows": n}) for name, sc in cases().items() for n in args.rows}
    res = sweep.run_many(scs, jobs=args.jobs)
    for name in cases():
        for key, k in (("peak_1s_Nm", 0), ("mean_torque_Nm", 1)):
            f = {n: getattr(res[f"{name}_{n}"].summary, key) for n in args.rows}
            true = abs(f[args.rows[-1]] - FINEST[name][k])
            line = ", ".join(f"{n}: {v:.2f}" for n, v in f.items())
            b, p = bars(f, args.rows)
            words = ", ".join(f"{k2} {v:.2f}" + (f" ({v / true:.1f}x)" if true > 0 else "") for k2, v in b.items())
            words += "" if p is None else f"; observed order {p:.2f}"
            print(f"{name} {key}: {line}; finest {FINEST[name][k]:.2f}, true error {true:.2f}; bars: {words}")
        for n in args.rows:
            s = res[f"{name}_{n}"].summary
            print(f"  {name} {n} rows: {s.stop_reason} at {s.sim_s:.1f} s, wall {s.wall_s:.0f} s")


if __name__ == "__main__":
    main()
