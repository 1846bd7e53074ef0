"""Deviation of a double-side roll (issue 14): the causes as scenario options, the skew, twist and
bow channels, and the correction, on small grids against hand values; the full-scale examples."""

import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from quiltroll import deviation_study, engine, scenario_io
from quiltroll.errors import ScenarioError
from quiltroll.model import build

EXAMPLES = Path(__file__).parent.parent / "examples"

# the 1:5 double-side machine on a 2 m quilt that ends on the roof, 6 columns of 0.5 m, one per
# shaft segment (every segment carries its column's tie)
SMALL = {"machine": {"layout": "double", "shaft_segments": 6}, "quilt": {"length_m": 2.0, "columns": 6, "rows": 16},
         "greenhouse": {"apron_m": 0.0}, "numerics": {"record_interval_s": 0.25}}
# its tube 1000 times softer in torsion (G J / L = 18 N m/rad instead of 1.8e4): the ends can turn apart
SOFT = {"shaft": {"shear_modulus_Pa": 7.93e7}}


def small(*overlays):
    data = {k: dict(v) for k, v in SMALL.items()}
    for ov in overlays:
        for sec, vals in ov.items():
            data.setdefault(sec, {}).update(vals)
    return scenario_io.load(None, data)


def test_quilt_hung_longer_at_one_end_starts_the_shaft_skewed_by_hand():
    """A quilt 10 cm longer at the left end than at the right ties the shaft's left end 10 cm
    lower down the roof: the shaft (3 m, as wide as the quilt) starts skewed by atan(0.1 / 3) in
    the roof plane, the left end behind (negative)."""
    sc = small({"quilt": {"length_difference_m": 0.1}})
    res = engine.simulate(sc, duration_s=0.05)
    ch = res.channels
    hand_deg = -math.degrees(math.atan2(0.1, 3.0))  # -1.909 deg
    assert ch["skew_deg"][0] == pytest.approx(hand_deg, rel=0.01)
    assert ch["deviation_m"][0] == pytest.approx(-0.1, rel=0.01)
    # the shaft starts straight (no twist, no bow) and its two ends lie on the roof at the same height above it
    assert abs(ch["twist_deg"][0]) < 0.05 and abs(ch["bow_m"][0]) < 1e-3
    # a uniform quilt starts the shaft square to the roof
    even = engine.simulate(small(), duration_s=0.05).channels
    assert abs(even["skew_deg"][0]) < 0.01


def test_the_longer_columns_are_built_longer():
    """With length_difference_m = 0.3 each column's fragments add up to 2.0 - 0.3 x, x its
    centre across the width (-5/12 at the left ... 5/12 at the right); all hang from the ridge."""
    b = build(small({"quilt": {"length_difference_m": 0.3}}))
    m = b.model
    x = (np.arange(6) + 0.5) / 6 - 0.5
    # each fragment's body starts where the one above ends; the last is tied to the shaft at its end
    lengths = [m.body_pos[b.frag_body[1:, c], 1].sum() + m.eq_data[m.equality(f"tie_c{c:02d}").id, 1]
               for c in range(6)]
    assert lengths == pytest.approx(2.0 - 0.3 * x, rel=1e-12)
    assert lengths[0] - lengths[-1] == pytest.approx(0.3 * 5 / 6)
    ridge = [tuple(m.body(f"frag_r00_c{c:02d}").pos[1:]) for c in range(6)]
    assert len(set(ridge)) == 1


def test_patch_adds_its_mass_to_its_columns():
    base = small()
    sc = small({"quilt": {"patch_load_kg_m2": 4.0, "patch_from_m": 0.25, "patch_to_m": 1.0}})
    m0, m1 = build(base).model, build(sc).model
    frag = [i for i in range(m1.nbody) if m1.body(i).name.startswith("frag_")]
    added = sum(m1.body_mass[i] - m0.body_mass[i] for i in frag)
    # 4 kg/m^2 over 0.75 m of the width and the 2 m length
    assert added == pytest.approx(4.0 * 0.75 * 2.0, rel=1e-9)
    # column 0 (0-0.5 m) half inside, column 1 (0.5-1 m) wholly, the rest not at all
    per_col = [sum(m1.body_mass[m1.body(f"frag_r{r:02d}_c{c:02d}").id] - m0.body_mass[m0.body(f"frag_r{r:02d}_c{c:02d}").id]
                   for r in range(16)) for c in range(6)]
    assert per_col == pytest.approx([1.0 * 2.0, 2.0 * 2.0, 0, 0, 0, 0], abs=1e-9)


@pytest.mark.parametrize("overlay, field", [
    ({"quilt": {"length_difference_m": 0.1}, "machine": {"layout": "single"}}, "quilt.length_difference_m"),
    ({"quilt": {"length_difference_m": 5.0}}, "quilt.length_difference_m"),
    ({"quilt": {"patch_load_kg_m2": 5.0, "patch_from_m": 2.0, "patch_to_m": 1.0}}, "quilt.patch_to_m"),
    ({"quilt": {"patch_load_kg_m2": 5.0, "patch_to_m": 3.5}}, "quilt.patch_to_m"),
    ({"quilt": {"patch_load_kg_m2": 5.0, "patch_to_m": 1.0, "grid": "reduced"}}, "quilt.patch_load_kg_m2"),
])
def test_bad_causes_name_their_field(overlay, field):
    with pytest.raises(ScenarioError) as err:
        small(overlay)
    assert err.value.field == field


def test_ends_turned_apart_part_by_r_dphi():
    """On a torsionally soft tube with the motors 30 % apart in speed, the left end turns further
    than the right; each end winds its own quilt, so the ends part by the roll's lever radius times
    the relative turn, r dphi, less what the quilt's in-plane stiffness and the roof hold back.
    Read over the first 2 s, before the roll's first full turn."""
    ch = engine.simulate(small(SOFT, {"drive": {"speed_mismatch": 0.3}}), duration_s=2.0).channels
    dphi = np.radians(ch["twist_deg"] - ch["twist_deg"][0])  # right end's turn less the left's: < 0
    r_dphi = -np.cumsum(np.r_[0.0, 0.5 * (ch["roll_radius_m"][1:] + ch["roll_radius_m"][:-1]) * np.diff(dphi)])
    apart = ch["deviation_m"] - ch["deviation_m"][0]  # > 0: the left end leads
    assert dphi[-1] < -0.1  # the ends turned 6 deg or more apart
    ratio = apart[-1] / r_dphi[-1]
    assert 0.5 < ratio <= 1.3, ratio
    assert ch["skew_deg"][-1] > 0  # the faster left end leads


def test_the_correction_speeds_the_lagging_end_and_reduces_the_skew(tmp_path):
    """The quilt hung 10 cm longer at the left end (skew -1.9 deg): with the position-detection
    correction the left motor runs faster than the right, and on the soft tube the skew shrinks
    faster than without it. Run through the deviation study (both cases, its table)."""
    res = deviation_study.deviation(tmp_path, small(SOFT), causes=("length",), duration_s=3.5)
    off, on = res.results["length"].channels, res.results["length+pi"].channels
    assert np.all(on["correction"][1:] < 0)  # negative: left (1 - c/2) faster, right (1 + c/2) slower
    assert np.all(np.diff(on["twist_deg"]) <= 1e-6)  # so the left end turns ahead of the right
    assert abs(on["skew_deg"][-1]) < abs(off["skew_deg"][-1]) - 0.05
    assert (tmp_path / "report.md").exists() and (tmp_path / "length+pi" / "fig7.png").exists()
    table = res.table.set_index("case")
    assert table.loc["length", "skew_deg_30s"] is None  # the runs ended before 30 s: not read


def test_the_twist_limit_stops_the_correction_winding_the_tube_further():
    """The crooked quilt on the soft tube: the correction twists it to -6.4 deg in 2 s. With
    ``control.max_twist_deg`` = 1 it is held at zero from 1 deg on, and the twist stops within
    0.5 deg past the limit (measured -1.2 deg: what the last detection period and the quilt add);
    the skew is then barely reduced (-1.84 against -1.86 deg without correction)."""
    pi = {"control": {"enabled": True}}
    free = engine.simulate(small(SOFT, {"quilt": {"length_difference_m": 0.1}}, pi), duration_s=2.0).channels
    held = engine.simulate(small(SOFT, {"quilt": {"length_difference_m": 0.1}}, pi,
                                 {"control": {"enabled": True, "max_twist_deg": 1.0}}), duration_s=2.0).channels
    off = engine.simulate(small(SOFT, {"quilt": {"length_difference_m": 0.1}}), duration_s=2.0).channels
    assert free["twist_deg"].min() < -4.0
    assert held["twist_deg"].min() > -1.5
    assert np.any(held["correction"] == 0.0) and np.any(held["correction"] < 0.0)
    assert abs(held["skew_deg"][-1]) < abs(off["skew_deg"][-1])


def test_study_refuses_a_single_layout(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "quiltroll", "study", "deviation", "--out", str(tmp_path / "x")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "--scenario" in proc.stderr and "double" in proc.stderr


def test_study_refuses_an_unknown_cause(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "quiltroll", "study", "deviation", "--scenario",
                           str(EXAMPLES / "fullscale_double.toml"), "--causes", "none,wind", "--out", str(tmp_path / "x")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "--causes" in proc.stderr and "wind" in proc.stderr


@pytest.mark.parametrize("cause", [c for c in deviation_study.CAUSES if c != "none"])
def test_each_cause_example_is_the_base_plus_its_cause(cause):
    """examples/deviation_CAUSE.toml is examples/fullscale_double.toml with the study's overlay."""
    example = scenario_io.load(EXAMPLES / f"deviation_{cause}.toml")
    study_case = deviation_study.cases(scenario_io.load(EXAMPLES / "fullscale_double.toml"), (cause,))[cause]
    assert example.to_dict() == study_case.to_dict()
    text = (EXAMPLES / f"deviation_{cause}.toml").read_text()
    assert tomllib.loads(text)  # plain TOML, runnable on its own


def test_full_scale_length_example_starts_skewed_by_hand():
    """The 60 m example hung 10 cm lower at the left: skew atan(0.1 / 60) = -0.0955 deg."""
    res = engine.simulate(scenario_io.load(EXAMPLES / "deviation_length.toml"), duration_s=0.004)
    assert res.channels["skew_deg"][0] == pytest.approx(-math.degrees(math.atan2(0.1, 60.0)), rel=0.02)


def test_halved_at_reads_when_the_correction_halves_the_skew():
    t = np.arange(0.0, 20.0, 0.5)
    off = {"t_s": t, "skew_deg": np.full_like(t, -0.1)}
    on = {"t_s": t, "skew_deg": -0.1 * np.exp(-t / 8.0)}  # halved at 8 ln 2 = 5.55 s: the next record
    assert deviation_study.halved_at_s(off, on) == 6.0
    assert deviation_study.halved_at_s(off, off) is None
    # halved early, then back above half: from when it stays halved
    back = {"t_s": t, "skew_deg": np.where((t > 9) & (t < 12), -0.08, -0.01)}
    assert deviation_study.halved_at_s(off, back) == 12.0


@pytest.mark.slow
def test_full_scale_mismatch_runs_past_where_cylinder_segments_diverged():
    """The 60 m double layout with the 2 % speed mismatch at the automatic 2 ms step. With
    cylinder segments it diverged at 16.7 s: at a junction the convex collider gave a fragment of
    the neighbouring column a contact 106 mm deep, which kicked the quilt's hinges to 1400 rad/s
    in one step. The capsules are smooth there: 20 s without a bad state, every contact shallower
    than the felt's thickness (30 mm). On the grid it diverged on: 6 columns and segments."""
    # (on the paper's rigid fragments, as measured: issue 26's felt has not been run at full scale)
    sc = scenario_io.load(EXAMPLES / "deviation_mismatch.toml").replace(
        quilt={"columns": 6, "fragment_shape": "box", "compression_modulus_Pa": 0.0, "clamp_length_m": 0.0},
        machine={"shaft_segments": 6})
    assert sc.numerics.timestep_s == "auto"
    res = engine.simulate(sc, duration_s=20.0)
    assert res.summary.stable, res.summary.stop_reason
    assert res.summary.sim_s == pytest.approx(20.0)
    assert res.summary.dt_s == pytest.approx(0.002)
    assert np.max(res.channels["max_penetration_m"]) < sc.quilt.thickness_m


@pytest.mark.slow
def test_full_scale_crooked_quilt_on_12_columns_runs_through_its_start():
    """The 60 m quilt hung 10 cm crooked (the example: 12 columns) at the study's 0.5 ms step. At
    1 ms the edge column at the long end, its wound layers pressed on the tube with up to 27 kN
    on two contacts, fluttered from 4.5 s on and the run diverged at 5.95 s. 8 s without a bad
    state, past the tube's bow (largest near 6 s), every contact shallower than the felt (30 mm)."""
    # (on the paper's rigid fragments, as measured: issue 26's felt has not been run at full scale)
    sc = scenario_io.load(EXAMPLES / "deviation_length.toml").replace(
        quilt={"fragment_shape": "box", "compression_modulus_Pa": 0.0, "clamp_length_m": 0.0})
    assert sc.quilt.n_columns == 12 and sc.numerics.timestep_s == deviation_study.MAX_STEP_S["length"]
    res = engine.simulate(sc, duration_s=8.0)
    assert res.summary.stable, res.summary.stop_reason
    assert res.summary.sim_s == pytest.approx(8.0)
    assert np.max(res.channels["max_penetration_m"]) < sc.quilt.thickness_m
