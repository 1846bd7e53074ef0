"""The constraint solver's iteration cap (``numerics.solver_iterations``) lets a step converge (issue 24).

At a cap of 20 Newton iterations a step that needed more returned the unconverged contact forces,
and runs diverged: the full-scale double layout with ``friction_roof = 0.25`` at 0.04 s (its laid
quilt, started 1 mm above the roof, lands at 0.018 s: 1022 contacts at once, the solver stopped at
20 and a hinge of the edge column reached 215 rad/s in that step; 27 iterations converge it, with
10 rad/s as at friction 0.5), and the 60 m icy release 75 s after its reversal (a fifth of its
steps capped, the re-laid quilt chattering at 10-27 rad/s; at 100 none capped, at most 30 used).
"""

from __future__ import annotations

from pathlib import Path

from quiltroll import engine, scenario_io

EXAMPLES = Path(__file__).parent.parent / "examples"


def test_the_preset_caps_newton_well_above_what_a_step_needs():
    # the hardest steps measured needed 27 (the double layout's landing) and 30 (the icy release)
    assert scenario_io.default().numerics.solver_iterations >= 100


def test_fullscale_double_on_a_slippery_roof_lands_without_diverging():
    """examples/fullscale_double.toml with the roof's friction at 0.25, 0.1 s: diverged at 0.04 s
    ('bad acceleration') at 20 iterations; runs to its duration at 100."""
    sc = scenario_io.load(EXAMPLES / "fullscale_double.toml").replace(contact={"friction_roof": 0.25})
    res = engine.simulate(sc, duration_s=0.1)
    assert res.summary.stable and res.summary.stop_reason == "duration", res.summary.stop_reason
    assert res.summary.sim_s >= 0.1 - 1e-9
