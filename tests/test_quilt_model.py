"""The quilt of issue 26: round fragments, the clamp at the quilt's lower end, the roll core.

Expected values come from the geometry by hand: a chord of a circle, the quilt's length, the shaft's
radius; and from the all-awake model on the same grid for the core's lock."""

import math

import mujoco
import numpy as np
import pytest

from quiltroll import scenario_io
from quiltroll.engine import Run
from quiltroll.errors import ScenarioError
from quiltroll.model import build


def _contacts_at_rest(sc):
    b = build(sc)
    d = mujoco.MjData(b.model)
    mujoco.mj_forward(b.model, d)
    return b, d


@pytest.mark.parametrize("rows", [70, 140, 280])
def test_round_fragments_start_clear_of_each_other_at_any_length(rows):
    """280 graded rows are 5.2 mm long near the shaft, a third of the 15 mm thickness: rods of
    fragments two and three apart would overlap where they lie, and the laid chain must still end
    where a 3 m quilt on the 3.0 m roof and apron ends. No contact at rest (every part 1 mm apart);
    the rows' lengths add up to the quilt's."""
    sc = scenario_io.default().replace(quilt={"rows": rows})
    b, d = _contacts_at_rest(sc)
    assert d.ncon == 0
    assert float(sc.row_lengths_m.min()) < (0.4 * sc.quilt.thickness_m if rows == 280 else 1.0)
    m = b.model
    # the laid end sits under the shaft: the shaft's axis is one radius, half a thickness and the
    # 1 mm clearance above the joint at the laid rows' end (on the quilt's midline)
    n_clamp = sum(1 for x in np.cumsum(sc.row_lengths_m[::-1]) if x <= sc.quilt.clamp_length_m + 1e-12)
    laid_end = b.frag_body[len(sc.row_lengths_m) - n_clamp, 0]
    gap = np.hypot(*(d.xpos[m.body("shaft").id, 1:] - d.xpos[laid_end, 1:]))
    assert gap == pytest.approx(sc.shaft.radius_m + 0.5 * sc.quilt.thickness_m + 1e-3, rel=1e-9)


def test_box_fragments_keep_their_floor():
    """Box fragments cannot be shorter than the quilt is thick: 280 rows of a 3 m, 1.5 cm quilt
    are refused with the largest count (200) named."""
    with pytest.raises(ScenarioError, match=r"quilt.rows: must give at most 200 rows"):
        scenario_io.default().replace(quilt={"rows": 280, "fragment_shape": "box"})


def test_the_clamp_wraps_the_quilt_end_on_the_pipe():
    """quilt.clamp_length_m = 0.05 on the default: the last rows within 5 cm of the quilt's end
    (2.1 cm each near the shaft: two) lie on the pipe, their joints on the circle of radius
    r0 + 1 mm + h/2 about the axis, each row a chord of it; each is welded to the shaft (no
    violation at rest); the rolled length starts at the clamped length."""
    sc = scenario_io.default().replace(quilt={"clamp_length_m": 0.05})
    lengths = sc.row_lengths_m
    assert lengths[-1] + lengths[-2] <= 0.05 < lengths[-1] + lengths[-2] + lengths[-3]
    b, d = _contacts_at_rest(sc)
    m = b.model
    axis = d.xpos[m.body("shaft").id, 1:]
    rho = sc.shaft.radius_m + 1e-3 + 0.5 * sc.quilt.thickness_m
    nr = len(lengths)
    for r in (nr - 2, nr - 1):
        assert np.hypot(*(d.xpos[b.frag_body[r, 0], 1:] - axis)) == pytest.approx(rho, rel=1e-9)
    # the two chords of 2.1 cm on a 4.15 cm radius turn the joint points by 2 asin(l / 2 rho) each
    start = d.xpos[b.frag_body[nr - 2, 0], 1:] - axis
    end_pt = d.xpos[b.frag_body[nr - 1, 0], 1:] - axis
    turned = math.acos(np.dot(start, end_pt) / (np.linalg.norm(start) * np.linalg.norm(end_pt)))
    assert turned == pytest.approx(2 * math.asin(lengths[-2] / (2 * rho)), rel=1e-9)
    welds = [i for i in range(m.neq) if m.equality(i).name.startswith("clamp_")]
    assert len(welds) == 2
    eq = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    assert np.abs(d.efc_pos[eq]).max() < 1e-12
    run = Run(sc, duration_s=0.02)
    run.advance()
    assert run.probe.rows["rolled_length_m"][0] == pytest.approx(lengths[-2:].sum(), abs=1e-4)


def test_without_a_clamp_the_tie_is_the_papers_ball():
    """clamp_length_m = 0: the last row's end on a ball (connect) only, no weld, and no core."""
    sc = scenario_io.default().replace(quilt={"clamp_length_m": 0.0}, numerics={"core_turns": 1.0})
    b = build(sc)
    names = [b.model.equality(i).name for i in range(b.model.neq)]
    assert names == ["tie_c00"]
    assert Run(sc, duration_s=0.01).st.core is None


def test_the_core_holds_its_rows_on_the_shaft():
    """With core_turns = 0.5, the rows that joined the core turn with the shaft: over the 10 s after
    30 s, each core row's angle relative to the shaft stays within 1 deg (its lock's give; in the
    all-awake model rows one turn under creep by up to 4 deg in 10 s, docs/numerics.md)."""
    sc = scenario_io.default().replace(numerics={"core_turns": 0.5})
    run = Run(sc, duration_s=30.0)
    slept = run.st.laid.asleep.copy()  # the laid quilt asleep at the start, by row (one column)
    run.advance()
    st = run.st
    core = st.core
    b = core.boundary[0]
    assert core.n_core[0] >= 3
    m, d = st.m, st.d
    shaft = m.body("shaft").id

    def angles():
        rs = d.xmat[shaft].reshape(3, 3).T
        out = []
        for r in range(b, len(sc.row_lengths_m)):
            rel = rs @ d.xmat[st.b.frag_body[r, 0]].reshape(3, 3)
            out.append(math.degrees(math.atan2(rel[2, 1], rel[1, 1])))
        return np.array(out)

    before = angles()
    run.set_duration(40.0)
    run.advance()
    assert np.abs((angles() - before + 180) % 360 - 180).max() < 1.0
    # the core's rows touch nothing but the awake rows of their column, and those all of them,
    # the rows that slept at the start too (until 25 December 2026 those joined colliding with
    # nothing, and the outer turns sank through them: the roll's radius fell from 75 to 60 mm)
    rows = range(core.boundary[0], core.first_clamped[0])
    assert slept[list(rows)].any()  # the case is tested
    awake = next(g for g in core.geoms[rows[0] - 1][0] if m.geom_contype[g])  # a rod of the outer turn
    for r in rows:
        for g in core.geoms[r][0]:
            assert m.geom_contype[g] == 0
            if st.b.model.geom_contype[g]:  # a collision geom (not one only drawn)
                assert m.geom_contype[awake] & m.geom_conaffinity[g], (r, g)


def test_the_core_leaves_in_a_release():
    """A short quilt wound and released with a core: rows join while winding and all leave again
    as it unwinds (a row stays in the core only while it is covered)."""
    sc = scenario_io.default().replace(quilt={"length_m": 0.6, "rows": 24}, greenhouse={"apron_m": 0.0},
                                   drive={"direction": "release"}, numerics={"core_turns": 0.5, "record_interval_s": 0.1})
    run = Run(sc)
    run.advance()
    core = run.st.core
    assert run.stop_reason == "released"
    assert core.max_core > 0 and core.n_join == core.n_leave and core.n_core[0] == 0


def _built_in_3d(monkeypatch):
    """Build the planar quilt in 3D from here on: capsules, the roof's hull, a ball at the ridge
    (the build decides it once, ``model.build``'s ``planar_quilt``)."""
    import importlib

    build_module = importlib.import_module("quiltroll.model.build")  # the module, not model.build()
    monkeypatch.setattr(build_module, "planar_quilt", lambda sc: False)


def _points_per_pair(sc, duration_s: float) -> float:
    r = Run(sc, duration_s=duration_s)
    pairs = points = 0
    end = r.n_steps
    while r.st.steps < end:
        r.n_steps = min(end, r.st.steps + 250)
        r.advance()
        con = r.st.d.contact[: r.st.d.ncon]
        pairs += len({(int(a), int(b)) for a, b in zip(con.geom1, con.geom2)})
        points += r.st.d.ncon
    return points / pairs


def test_the_planar_quilt_touches_once_a_pair(monkeypatch):
    """The planar quilt's spheres make one contact point for each pair that touches (the felt
    contacts then skip the count of points a pair); built in 3D the same quilt's capsules make two
    for most pairs. 5 s of the default on 35 graded rows, the laid quilt on the roof and apron."""
    from quiltroll.model.quilt import planar_quilt

    sc = scenario_io.default().replace(quilt={"rows": 35})
    assert planar_quilt(sc)
    assert _points_per_pair(sc, 5.0) == 1.0
    _built_in_3d(monkeypatch)
    assert _points_per_pair(sc, 5.0) > 1.5


@pytest.mark.slow
def test_the_planar_quilt_rolls_up_as_the_3d_capsules(monkeypatch):
    """The planar quilt (spheres in the middle section on facet plates, a hinge at the ridge) and
    the same quilt built in 3D are one mechanism in the cross-section: whole roll-ups of the
    default on 35 graded rows give the same 1 s peak, mean and time to wind within 1 %, a quarter
    of the 4 % the grid's last halving is claimed to (README). Measured: -0.5 % and -0.5 %, 116.93
    against 116.97 s; on 70 rows -0.4 % and -0.6 %."""
    sc = scenario_io.default().replace(quilt={"rows": 35})
    planar = engine_summary(sc)
    _built_in_3d(monkeypatch)
    in_3d = engine_summary(sc)
    for key in ("peak_1s_Nm", "mean_torque_Nm", "sim_s"):
        assert planar[key] == pytest.approx(in_3d[key], rel=0.01), key


def engine_summary(sc) -> dict:
    r = Run(sc)
    r.advance()
    assert r.stop_reason == "wound"
    return r.result().summary.to_dict()
