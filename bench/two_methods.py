"""The two methods side by side (issue 25): MuJoCo's finest converging grid against the
semi-analytic roll (quiltroll.roll_model), for the 1 s peak and the mean, with MuJoCo's contacts
and with the felt's.

The MuJoCo figures come from ``bench/two_methods_mujoco.csv`` (``bench/two_methods_runs.py``) and,
for the rigid quilt's finest grids that the README's convergence tables ran (140 graded rows on
the default, 130 on case 4 and the thin shaft), from those tables. The model runs here, each case
in well under a second, at the scenario's rolling resistance (k = 0.05) and at k = 0: MuJoCo's
contacts have no rolling resistance of their own (docs/paper.md, item 14), so k = 0 is like with
like.

    python bench/two_methods.py            # prints the Markdown table
"""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from two_methods_runs import CSV_PATH, RUNS, build  # noqa: E402

from quiltroll import roll_model  # noqa: E402
from quiltroll.geometry import build_profile  # noqa: E402

README_RIGID = {  # README, "Convergence": the finest graded grid of each table (MuJoCo's contacts)
    ("default", "rigid"): (140, 17.50, 10.29),
    ("case4", "rigid"): (130, 11.71, 7.85),
    ("thin_shaft", "rigid"): (130, 8.65, 5.30),
}
"""(case, contacts) -> (graded rows, 1 s peak [N m], mean [N m])."""


def mujoco_rows() -> dict[tuple[str, str], tuple[int, float, float, str]]:
    """The finest finished (wound) grid of each case and contacts in the CSV, else the README's."""
    best: dict = {}
    if CSV_PATH.exists():
        with CSV_PATH.open(newline="") as fh:
            for r in csv.DictReader(fh):
                if r["stop_reason"] != "wound":
                    continue
                key, rows = (r["case"], r["contacts"]), int(r["rows"])
                if key not in best or rows > best[key][0]:
                    best[key] = (rows, float(r["peak_1s_Nm"]), float(r["mean_torque_Nm"]), "csv")
    for key, (rows, peak, mean) in README_RIGID.items():
        if key not in best or rows > best[key][0]:
            best[key] = (rows, peak, mean, "README")
    return best


def model_figures(sc) -> dict:
    prof = build_profile(sc.greenhouse, sc.base_dir)
    out = {}
    for k in (sc.theory.rolling_resistance_k, 0.0):
        inp = roll_model.RollInputs.from_scenario(sc, rolling_resistance_k=k)
        wall = time.perf_counter()
        out[k] = roll_model.summarize(roll_model.roll_up(inp, prof)) | {"wall_s": time.perf_counter() - wall}
    return out


def main() -> None:
    sim = mujoco_rows()
    seen = set()
    print("| case | quilt | MuJoCo grid | MuJoCo 1 s peak | model (k = 0.05) | model (k = 0) | MuJoCo / model (k = 0) "
          "| MuJoCo mean | model mean (k = 0.05) | model mean (k = 0) | MuJoCo / model (k = 0) | model wall |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for spec in RUNS:
        for contacts in ("rigid", "felt"):
            key = (spec.case, contacts)
            if key in seen:
                continue
            seen.add(key)
            sc = build(type(spec)(spec.case, contacts, spec.make))
            m = model_figures(sc)
            k = sc.theory.rolling_resistance_k
            a, b = m[k], m[0.0]
            if key in sim:
                rows, peak, mean, src = sim[key]
                grid = f"{rows} graded" + (" (README)" if src == "README" else "")
                cells = [grid, f"{peak:.4g}", f"{a['peak_1s_Nm']:.4g}", f"{b['peak_1s_Nm']:.4g}",
                         f"{peak / b['peak_1s_Nm']:.2f}", f"{mean:.4g}", f"{a['mean_torque_Nm']:.4g}",
                         f"{b['mean_torque_Nm']:.4g}", f"{mean / b['mean_torque_Nm']:.2f}"]
            else:
                cells = ["not run", "", f"{a['peak_1s_Nm']:.4g}", f"{b['peak_1s_Nm']:.4g}", "", "",
                         f"{a['mean_torque_Nm']:.4g}", f"{b['mean_torque_Nm']:.4g}", ""]
            print(f"| {spec.case} | {contacts} | " + " | ".join(cells) + f" | {a['wall_s'] * 1e3:.0f} ms |")


if __name__ == "__main__":
    main()
