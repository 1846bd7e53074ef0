"""The automatic time step: the stability limit rounded down to 3 significant digits, so that the
last bits of the bushings' coupled limit (scipy's Lanczos, BLAS-dependent) do not reach the step
(issue 24)."""

import math

import pytest

from quiltroll import engine, scenario_io
from quiltroll.bushing import BushingSet
from quiltroll.model import build
from quiltroll.model.options import round_down


def _digits_at_most(x: float, n: int) -> bool:
    return float(f"{x:.{n - 1}e}") == x


def _bushed():
    """A small full grid whose step the bushings together set (0.871 ms unrounded)."""
    return scenario_io.default().replace(quilt={"grid": "full", "rows": 12, "columns": 10, "row_grading": "uniform",
                                            "length_m": 1.0})


def test_automatic_step_has_three_digits_and_stays_below_the_limit():
    res = engine.simulate(_bushed(), duration_s=0.005)
    s = res.summary.to_dict()
    limit = min(s["dt_limits_s"].values())
    assert limit == s["dt_limits_s"]["bushings together"]  # the BLAS-dependent limit sets it
    assert s["dt_s"] <= limit
    assert _digits_at_most(s["dt_s"], 3), s["dt_s"]
    assert s["dt_s"] > 0.99 * limit  # rounded, not cut further


def test_limits_that_differ_in_their_last_bits_give_the_same_step(monkeypatch):
    """The paper grid's coupled limit on two machines: 1.036317147904722 and ...731 ms; here x
    and x (1 + 1e-12)."""
    sc = _bushed()
    steps = []
    for limit in (1.036317147904722e-3, 1.036317147904722e-3 * (1 + 1e-12)):
        monkeypatch.setattr(BushingSet, "coupled_critical_dt", lambda self, v=limit: v)
        b = build(sc)
        assert b.dt_limits_s["bushings together"] == limit
        steps.append(b.dt_s)
    assert steps[0] == steps[1] == 1.03e-3


def test_a_step_the_user_sets_is_not_rounded():
    sc = scenario_io.default().replace(quilt={"rows": 12, "columns": 1, "length_m": 0.6},
                                   numerics={"timestep_s": 1.23456e-3})
    assert build(sc).dt_s == 1.23456e-3


@pytest.mark.parametrize("x, down", [(1.036317147904722e-3, 1.03e-3), (2.5e-3, 2.5e-3), (1e-5, 1e-5),
                                     (9.9999e-4, 9.99e-4), (1.0299999999999999e-3, 1.02e-3),
                                     (4.56789e2, 456.0), (math.inf, math.inf)])
def test_round_down_never_rounds_up(x, down):
    assert round_down(x) == down
    assert round_down(x) <= x
