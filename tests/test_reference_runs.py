"""The default and every example, run briefly, against ``tests/reference/`` (``tests/reference/cases.py``
says how they are written; ``python tests/reference/cases.py --write`` rewrites them where a change
is meant to change results).

On every machine, never skipped: each stored channel and summary figure within ``cases.TOL`` (1e-7)
of the largest magnitude of its unit in the case, over the records and figures that one-ulp twins
of the run reproduced when the references were written (``steady``). Why machines differ, and how
far a one-ulp change of an input moved the cases (1.3e-10 at most on that scale where they do not
branch): ``cases.TOL``. Where the MuJoCo, numpy and processor class are those the references were
written with, bit for bit besides, every record and figure (but the summary's BLAS-dependent step
limits, ``cases.LANCZOS``): a refactor must not change a bit."""

import json
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "reference"))
import cases  # noqa: E402


@pytest.mark.parametrize("name", list(cases.CASES))
def test_reference_run_matches(name):
    ref = cases.load(name)
    res = cases.run_case(name)
    summary = json.loads(cases.summary_text(res.summary.to_dict()))  # as stored: through JSON
    diff = cases.differences(res.channels, summary, ref["channels"], ref["summary"], ref["steady"], ref["unsteady"])
    over = {k: v for k, v in sorted(diff.items(), key=lambda kv: -kv[1]) if not v <= cases.TOL}
    assert not over, (f"{name}: beyond TOL = {cases.TOL:g} of their unit's scale "
                      f"({', '.join(f'{k} {v:.2g}' for k, v in list(over.items())[:8])})")
    if ref["versions"] == cases.versions():
        changed = cases.bit_differences(res.channels, summary, ref["channels"], ref["summary"])
        assert not changed, f"{name}: not bit-identical on {ref['versions']}: {changed[:8]}"


def test_the_comparison_sees_a_change_beyond_tol_and_admits_one_below():
    """The tolerance is on each unit's scale: a torque moved by 2 TOL of the largest torque fails,
    a deviation of 1e-3 of itself passes where it is noise against the case's angles."""
    import numpy as np

    ch = {"t_s": np.array([0.1, 0.2]), "torque_Nm": np.array([10.0, -20.0]), "slope_deg": np.array([30.0, 40.0]),
          "deviation_deg": np.array([1e-7, -2e-7]), "contacts": np.array([14.0, 15.0])}
    summary = {"max_torque_Nm": 20.0, "stop_reason": "duration", "versions": {"numpy": "0"},
               "dt_limits_s": {"bushings together": 1.0363e-3}}
    same = cases.differences(ch, summary, ch, summary)
    assert max(same.values()) == 0.0
    moved = {**ch, "torque_Nm": ch["torque_Nm"] + [0.0, 2 * cases.TOL * 20.0],
             "deviation_deg": ch["deviation_deg"] * (1 + 1e-3)}
    diff = cases.differences(moved, summary, ch, summary)
    assert diff["torque_Nm"] == pytest.approx(2 * cases.TOL) and diff["deviation_deg"] < cases.TOL
    assert cases.differences({**ch, "contacts": ch["contacts"] + [0, 1]}, summary, ch, summary)["contacts"] > cases.TOL
    other = {**summary, "stop_reason": "wound", "versions": {"numpy": "1"}}
    d = cases.differences(ch, other, ch, summary)
    assert d["summary.stop_reason"] == math.inf and "summary.versions" not in d
    # only the steady records and figures: a branch after the first record, an unsteady peak
    branched = {**ch, "torque_Nm": ch["torque_Nm"] + [0.0, 1.0]}
    d = cases.differences(branched, {**summary, "max_torque_Nm": 21.0}, ch, summary, {"torque_Nm": 1},
                          ["max_torque_Nm"])
    assert max(d.values()) == 0.0 and "summary.max_torque_Nm" not in d
    short = {k: v[:1] for k, v in ch.items()}
    assert cases.differences(short, summary, ch, summary, {"torque_Nm": 1})["slope_deg"] == math.inf
    no_slope = {k: v for k, v in ch.items() if k != "slope_deg"}
    assert cases.differences(no_slope, summary, ch, summary)["slope_deg"] == math.inf
    lanczos = {**summary, "dt_limits_s": {"bushings together": 1.0363e-3 * (1 + 1e-15)}}
    assert cases.bit_differences(ch, lanczos, ch, summary) == []
    assert cases.bit_differences(moved, summary, ch, summary) == ["torque_Nm", "deviation_deg"]


def test_steadiness_keeps_the_records_and_figures_a_one_ulp_twin_reproduces():
    from types import SimpleNamespace

    import numpy as np

    ch = {"t_s": np.array([0.1, 0.2, 0.3]), "torque_Nm": np.array([10.0, 20.0, 30.0]),
          "contacts": np.array([4.0, 5.0, 6.0])}
    res = SimpleNamespace(channels=ch, summary=SimpleNamespace(
        to_dict=lambda: {"max_torque_Nm": 30.0, "t_at_max_s": 0.3, "wall_s": 1.0}))
    twin = SimpleNamespace(channels={**ch, "torque_Nm": ch["torque_Nm"] * [1, 1 + 1e-12, 1 + 1e-6],
                                     "contacts": ch["contacts"] + [0, 1, 0]},
                           summary=SimpleNamespace(to_dict=lambda: {"max_torque_Nm": 30.0, "t_at_max_s": 0.2,
                                                                    "wall_s": 2.0}))
    steady, unsteady, worst = cases.steadiness(res, [twin])
    assert steady == {"t_s": 3, "torque_Nm": 2, "contacts": 1}
    assert unsteady == ["t_at_max_s"]
    assert worst == pytest.approx(20.0 * 1e-12 / 30.0, rel=1e-3)  # the torque's steady record
