"""The paper's Table 2: four working conditions, each an overlay on the default (paper_1to5.toml).

Table 2 ("Simulation analysis of working conditions"), all with double-side motor drive:

| study | thickness/cm | length/cm |
|---|---|---|
| different thickness | 1.5 | 300 |
| different thickness | 2.0 | 300 |
| different length | 1.5 | 300 |
| different length | 1.5 | 200 |

Cases 1 and 3 are the same condition (each study's reference); a study runs it once.
"""

from __future__ import annotations

TABLE2: dict[str, dict] = {
    "case1_t1.5cm_L300cm": {"quilt": {"thickness_m": 0.015, "length_m": 3.0}},
    "case2_t2.0cm_L300cm": {"quilt": {"thickness_m": 0.020, "length_m": 3.0}},
    "case3_t1.5cm_L300cm": {"quilt": {"thickness_m": 0.015, "length_m": 3.0}},
    "case4_t1.5cm_L200cm": {"quilt": {"thickness_m": 0.015, "length_m": 2.0}},
}
"""Case name -> scenario overlay (SI units), in Table 2's order."""

STUDIES: dict[str, tuple[str, str]] = {
    "thickness": ("case1_t1.5cm_L300cm", "case2_t2.0cm_L300cm"),
    "length": ("case3_t1.5cm_L300cm", "case4_t1.5cm_L200cm"),
}
"""Table 2's two studies: (reference case, varied case). The paper's finding: the varied case of
the thickness study (thicker) and the reference of the length study (longer) carry the greater
maximum load."""
