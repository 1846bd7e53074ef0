"""Short MuJoCo runs on small grids: stability, determinism, invariants, convergence.

The roof-only scenario below is Table 2 case 4 (quilt 200 cm, fits on the 2.59 m roof, no apron):
the roll starts on the steep lower roof, so a short run exercises the loaded part of the curve.
"""

import numpy as np
import pytest

from quiltroll import cli, engine, scenario_io
from quiltroll.drive import RAMP_S


def _roof_only(**quilt):
    # the paper's 35 uniform rows on the full grid, as these tests were written for (before issue 24
    # the default); columns = 1 is the reduced model
    return scenario_io.default().replace(quilt={"length_m": 2.0, "rows": 35, "row_grading": "uniform", "grid": "full",
                                            **quilt}, greenhouse={"apron_m": 0.0})


@pytest.fixture(scope="module")
def small_grid_run():
    """3 columns x 35 rows for 12 s, with the energy ledger."""
    return engine.simulate(_roof_only(columns=3), duration_s=12.0, energy=True)


def test_small_grid_is_stable_and_deterministic(small_grid_run):
    again = engine.simulate(_roof_only(columns=3), duration_s=12.0, energy=True)
    assert small_grid_run.summary.stable and small_grid_run.summary.stop_reason == "duration"
    for name, values in small_grid_run.channels.items():
        np.testing.assert_array_equal(values, again.channels[name], err_msg=name)


def test_energy_balance(small_grid_run):
    # motor work = gain in potential + kinetic + bushing elastic energy + dissipation (friction and
    # soft contacts through the constraint forces, joint and bushing damping). Tolerance 1 % of the
    # motor work: the residual is the integrator's own error (measured 0.4 % at dt = 2 ms).
    e = small_grid_run.summary.energy
    assert e["motor_J"] > 10.0
    assert abs(e["residual_J"]) < 0.01 * e["motor_J"]
    # the roll-up lifts the shaft and quilt: most of the work goes into potential energy
    assert e["potential_J"] - e["potential0_J"] > 0.8 * e["motor_J"]


RIGID = {"fragment_shape": "box", "compression_modulus_Pa": 0.0, "clamp_length_m": 0.0}
"""The paper's rigid-fragment model (the default until issue 26): box fragments on MuJoCo's
contacts, the ball tie."""


def test_no_interpenetration(small_grid_run):
    # the felt's contacts: the depth is the felt's compression, under half the thickness (measured
    # 3.5 mm of 15 mm, the shaft pressing the laid quilt at the start)
    assert small_grid_run.channels["max_penetration_m"].max() < 0.5 * 0.015
    # MuJoCo's rigid contacts: the deepest contact stays under 20 % of the thickness (3 mm of 15 mm)
    rigid = engine.simulate(_roof_only(columns=3, **RIGID), duration_s=12.0)
    assert rigid.channels["max_penetration_m"].max() < 0.2 * 0.015


def test_reduced_model_equals_the_full_grid(small_grid_run):
    # uniform quilt and drive across the width: the reduced model (quilt.grid = "reduced", one
    # column of full width) carries the same load as the 3-column grid. Issue 6's bound: peak and
    # mean torque within 2 % (the mean agrees to 0.5 %, measured 0.01 %); instants within 5 % of
    # the peak
    sc = _roof_only(columns=3, grid="reduced")
    one = engine.simulate(sc, duration_s=12.0)
    assert one.summary.fragments == 35
    a, b = small_grid_run.channels["torque_Nm"], one.channels["torque_Nm"]
    assert a.mean() == pytest.approx(b.mean(), rel=5e-3)
    assert a.max() == pytest.approx(b.max(), rel=0.02)
    assert np.abs(a - b).max() < 0.05 * b.max()


def test_sleep_distance_auto():
    """"auto": twice the theory's final roll radius (Eq. 12 at the whole quilt length) plus two
    fragment lengths (the longest), by hand. The paper's grid (3 m, 1.5 cm, 35 uniform rows): r = sqrt(0.033^2 + 3.0 x 0.015/pi)
    = sqrt(0.001089 + 0.0143239) = 0.1241489 m, 2 r + 2 x 3.0/35 = 0.2482978 + 0.1714286 =
    0.4197264 m. A 2 m quilt of 2 cm in 40 rows: r = sqrt(0.001089 + 2.0 x 0.02/pi) = 0.1175644 m,
    2 r + 2 x 0.05 = 0.3351289 m. The double layout keeps the quilt awake (docstring of
    quiltroll.sleeping.sleep_ahead_m); a distance given is used as it is."""
    from quiltroll.sleeping import sleep_ahead_m

    sc = scenario_io.default().replace(quilt={"rows": 35, "row_grading": "uniform"})
    assert sleep_ahead_m(sc) == pytest.approx(0.4197264, abs=1e-7)
    other = sc.replace(quilt={"length_m": 2.0, "thickness_m": 0.02, "rows": 40})
    assert sleep_ahead_m(other) == pytest.approx(0.3351289, abs=1e-7)
    assert sleep_ahead_m(sc.replace(machine={"layout": "double"})) == 0.0
    assert sleep_ahead_m(sc.replace(numerics={"sleep_ahead_m": 0.3})) == 0.3


def test_sleeping_laid_quilt_carries_the_same_load(small_grid_run):
    # the laid quilt far up the roof sleeps (numerics.sleep_ahead_m, quiltroll.sleeping): most of
    # the 2 m quilt for these 12 s. Against the whole quilt awake, after the start-up (the awake
    # quilt's drop onto the roof at t = 0, which the summary reports apart): mean torque within
    # 0.5 %, peak within 2 % (issue 6's bound for a cheaper model), 1 s averages within 2 % of
    # the peak (measured: equal to 3 digits); the sleepers stay put (under 0.05 mm; measured
    # 3 um) and the contacts halve
    sleep = small_grid_run.summary.sleep
    assert sleep["asleep_at_start"] >= 60 and sleep["asleep_at_end"] >= 60  # of 105 fragments
    assert sleep["max_creep_m"] < 5e-5
    awake = engine.simulate(_roof_only(columns=3).replace(numerics={"sleep_ahead_m": 0}), duration_s=12.0)
    on = small_grid_run.channels["t_s"] > RAMP_S + 0.01
    a, b = small_grid_run.channels["torque_Nm"][on], awake.channels["torque_Nm"][on]
    assert a.mean() == pytest.approx(b.mean(), rel=5e-3)
    assert a.max() == pytest.approx(b.max(), rel=0.02)
    per_s = int(round(1.0 / 0.01))
    avg_a = a[: len(a) // per_s * per_s].reshape(-1, per_s).mean(axis=1)
    avg_b = b[: len(b) // per_s * per_s].reshape(-1, per_s).mean(axis=1)
    assert np.abs(avg_a - avg_b).max() < 0.02 * b.max()
    assert small_grid_run.channels["contacts"].mean() < 0.6 * awake.channels["contacts"].mean()


@pytest.fixture(scope="module")
def refinement():
    """Single-column quilt of the paper's rigid fragments at 35, 70 and 120 rows (5.7, 2.9 and 1.7 cm),
    the first 40 s of the roll-up (rigid layers: Eq. 12's nominal thickness; the felt's compressed
    roll is smaller)."""
    return {rows: engine.simulate(_roof_only(columns=1, rows=rows, **RIGID), duration_s=40.0)
            for rows in (35, 70, 120)}


def _after_start(res):
    return res.channels["t_s"] > 3.0


def test_torque_approaches_theory_as_rows_refine(refinement):
    # coarse fragments wind a polygon whose lever arm exceeds the spiral radius: the mean torque is
    # above the quasi-static theory and the excess shrinks with refinement (full roll-up measured:
    # 1.24x at 35 rows, 1.10x at 70 rows)
    ratios = {}
    for rows, res in refinement.items():
        on = _after_start(res)
        ratios[rows] = res.channels["torque_Nm"][on].mean() / res.channels["theory_torque_Nm"][on].mean()
    assert 1.0 < ratios[70] < ratios[35]
    assert ratios[70] < 1.2


def test_roll_radius_follows_eq12(refinement):
    # Lever radius of the simulated roll (shaft axis to the midline of the layer entering it) vs
    # Eq. 12 for the simulated rolled length. A real roll grows in steps of one thickness per turn
    # (the layer steps over the quilt's start), which Eq. 12 averages: the instantaneous radius
    # stays within -delta/2 .. +delta/2 of the spiral, plus the polygon excess l^2/(8 r) of flat
    # fragments of length l, plus 1 mm for contact compliance and the initial 1 mm clearance.
    # Over the run the mean error is below the mean polygon excess (measured on friction that
    # holds: 1.4 of 2.2 mm at 70 rows, 0.17 of 0.74 mm at 120). The 35-row polygon is too coarse
    # for the small-l bound at the start (fragment 5.7 cm on a 6.6 cm shaft). On friction that holds
    # (issue 37) a 2.9 cm block of 70 rows bridges the step of the first turn, held on its corner
    # rather than sliding down behind it: 2.5 mm beyond the band at 22.3-22.6 s (2.6 mm at impratio
    # 1000, 0.4 mm at 10; on the old creeping friction 0.07 mm inside); a 1.7 cm block of 120 rows,
    # about as long as the quilt is thick, stays 1.6 mm inside it. So the band is checked at 120.
    delta = 0.015
    mean_err = {}
    for rows, res in refinement.items():
        on = _after_start(res)
        r_sim, r_th = res.channels["roll_radius_m"][on], res.channels["theory_radius_m"][on]
        poly = (2.0 / rows) ** 2 / (8 * r_th)
        err = r_sim - r_th
        assert abs(err.mean()) < poly.mean(), rows
        mean_err[rows] = np.abs(err).mean()
        if rows == 120:
            assert np.all(err > -delta / 2 - 1e-3)
            assert np.all(err < delta / 2 + poly + 1e-3)
    assert mean_err[120] < mean_err[70] < mean_err[35]


def test_rolled_length_from_angle_converges_to_travel(refinement):
    # Eq. 10 (tight spiral) vs the roll's travel along the roof: agree better with finer rows
    gaps = {rows: abs(res.channels["rolled_length_m"][-1] - res.channels["rolled_length_angle_m"][-1])
            for rows, res in refinement.items()}
    assert gaps[70] < gaps[35]


def test_user_timestep_beyond_limit_warns_and_divergence_keeps_partial_results(tmp_path, capsys):
    # bushings 128x stiffer than the default felt (E = 320 MPa) at 2 ms are 6x beyond their
    # 0.34 ms limit: the state blows up within 0.05 s. MuJoCo would reset it silently (clock back
    # to 0, "stable") unless its auto-reset is off: the run must stop as diverged with the records
    # up to then (the penetration check is lifted: it may stop the blow-up first)
    sc = _roof_only(columns=3, youngs_modulus_Pa=3.2e8).replace(numerics={"timestep_s": 0.002,
                                                                        "max_penetration_m": 1.0})
    res = engine.simulate(sc, duration_s=5.0)
    assert any("exceeds the stability limit" in w for w in res.summary.warnings)
    assert not res.summary.stable and res.summary.stop_reason.startswith("diverged: bad")
    t = res.channels["t_s"]
    assert len(t) > 0 and res.summary.sim_s < 5.0
    assert np.all(np.diff(t) > 0) and res.summary.sim_s >= t[-1]  # the clock never restarted
    # the CLI says so, writes what it has and exits with 1
    f = tmp_path / "explicit.toml"
    f.write_text(sc.dumps())
    out = tmp_path / "out"
    assert cli.main(["run", str(f), "--out", str(out), "--duration", "5", "--quiet"]) == 1
    assert (out / "timeseries.csv").exists() and (out / "summary.json").exists()
    assert "diverged" in capsys.readouterr().err


def test_a_divergence_stops_the_run_at_its_step_not_at_the_next_record():
    # the same blow-up (within 0.05 s) with records every 0.5 s: the run stops at the step MuJoCo
    # flagged, not 0.5 s later after stepping non-finite positions through the colliders (the
    # full-scale double layout segfaulted so)
    sc = _roof_only(columns=3, youngs_modulus_Pa=3.2e8).replace(numerics={"timestep_s": 0.002,
                                                                        "max_penetration_m": 1.0,
                                                                        "record_interval_s": 0.5})
    res = engine.simulate(sc, duration_s=5.0)
    assert res.summary.stop_reason.startswith("diverged: bad")
    assert res.summary.sim_s < 0.1 and len(res.channels["t_s"]) == 0


def test_short_quilt_on_gentle_slope_does_not_sink_into_roof():
    # regression: with a cylinder roof and MuJoCo's native CCD the lowest fragment sank 11 mm into
    # the roof within 0.1 s for a 1.0 m quilt (roll on a 31 deg slope); the convex hull roof holds
    # (MuJoCo's rigid contacts, the paper's boxes: on the felt the depth is its compression)
    sc = scenario_io.default().replace(quilt={"length_m": 1.0, "columns": 1, "rows": 35, "row_grading": "uniform", **RIGID},
                                   greenhouse={"apron_m": 0.0})
    res = engine.simulate(sc, duration_s=3.0)
    assert res.summary.stable
    assert res.channels["max_penetration_m"].max() < 0.2 * sc.quilt.thickness_m


def test_energies_with_a_model_built_without_them():
    """``simulate(built=...)`` of a model built without the energy flag still books MuJoCo's
    potential and kinetic energy: the same ledger as a run that builds its own (before issue 12
    both read zero), and the caller's model is left as it was."""
    from quiltroll.model import build

    sc = _roof_only(columns=1)
    b = build(sc)
    flags = b.model.opt.enableflags
    given = engine.simulate(sc, duration_s=1.0, energy=True, built=b).summary.energy
    own = engine.simulate(sc, duration_s=1.0, energy=True).summary.energy
    assert given["potential0_J"] != 0.0 and given["kinetic_J"] != 0.0
    for key in ("potential0_J", "potential_J", "kinetic_J", "motor_J"):
        assert given[key] == own[key], key
    assert b.model.opt.enableflags == flags


def test_roof_contacts_take_the_scenarios_time_constant():
    """Every fragment-roof contact's solref is ``contact.timeconst_s`` and ``dampratio``, as
    documented. (The roof geom has the higher priority, so its own solref wins the mix; until
    issue 24 it was left at MuJoCo's default 0.02 s, five times softer than the preset's 4 ms.)"""
    import mujoco

    from quiltroll.model import build

    sc = _roof_only(columns=1, rows=20).replace(contact={"timeconst_s": 0.006, "dampratio": 0.8})
    b = build(sc)
    d = mujoco.MjData(b.model)
    # the roof's geoms: one hull, or the planar quilt's facet plates (roof, roof_001, ...)
    roof = [g for g in range(b.model.ngeom) if b.model.geom(g).name.startswith("roof")]
    for _ in range(50):
        mujoco.mj_step(b.model, d)
    con = d.contact[: d.ncon]
    on_roof = np.isin(con.geom1, roof) | np.isin(con.geom2, roof)
    assert on_roof.sum() >= 5  # the laid quilt lies on it
    np.testing.assert_allclose(con.solref[on_roof], np.tile([0.006, 0.8], (int(on_roof.sum()), 1)))


def test_record_interval_does_not_change_the_trajectory():
    """``numerics.record_interval_s`` is an output setting: the sleepers wake on a cadence of their
    own (quiltroll.sleeping.CHECK_PERIOD_S), so records every 10 and every 20 ms see the same run.
    Until issue 24 the probe woke them at each record: the 2 m quilt's first 4 s on the reduced
    grid of 20 rows, with a fragment woken on the way (measured: 16 asleep at the start, 15 at
    the end), differed from the first wake on (theory_torque_Nm in 44 of 200 records). Every
    instantaneous channel is equal bit for bit at the common times; the torque, an average over
    the record interval, is the mean of the two 10 ms averages (to round-off)."""
    sc = _roof_only(grid="reduced", rows=20, row_grading="uniform")
    fine = engine.simulate(sc.replace(numerics={"record_interval_s": 0.01}), duration_s=4.0)
    coarse = engine.simulate(sc.replace(numerics={"record_interval_s": 0.02}), duration_s=4.0)
    sleep = fine.summary.sleep
    assert sleep["asleep_at_start"] > sleep["asleep_at_end"] > 0  # a wake happened
    n = len(coarse.channels["t_s"])
    assert n == 200 and len(fine.channels["t_s"]) == 2 * n
    for name, values in coarse.channels.items():
        if name != "torque_Nm":
            np.testing.assert_array_equal(values, fine.channels[name][1::2], err_msg=name)
    tq = fine.channels["torque_Nm"].reshape(-1, 2).mean(axis=1)
    np.testing.assert_allclose(coarse.channels["torque_Nm"], tq, rtol=1e-12, atol=1e-12 * np.abs(tq).max())
    assert coarse.summary.sleep == sleep  # the sleepers' creep too


def test_a_release_puts_the_relaid_quilt_back_to_sleep():
    """A release: the quilt laid back far behind the roll sleeps again (quiltroll.sleeping: the
    sleep distance mirrored, plus a tenth of it). The 2 m quilt on 20 rows of 10 cm (reduced
    grid): 0.406 m ahead at the start, so the rows whose centres (0.05 + 0.1 k m from the ridge
    end) lie above 2.0 - 0.406 = 1.594 m sleep: k <= 15, 16 fragments. The release ends with 5 cm
    on the roll, its contact 1.95 m down the quilt; more than 1.1 x 0.406 = 0.447 m above it, up to
    1.503 m: k <= 14, 15 fragments asleep again (until issue 24: none, the whole quilt awake while
    it unwound). Against the whole quilt awake, over the release (the drive reversed, from its
    own start in each run) the same standard as the roll-up's sleeping: mean torque within 0.5 %,
    peak within 2 %, 1 s averages (the holding torque among them) within 2 % of the peak
    (measured: mean -0.007 %, peak equal to 5 digits, 1 s averages within 0.4 %); the sleepers
    stay put (under 0.05 mm; measured 6 um)."""
    sc = _roof_only(grid="reduced", rows=20, row_grading="uniform").replace(drive={"direction": "release"})
    res = engine.simulate(sc)
    awake = engine.simulate(sc.replace(numerics={"sleep_ahead_m": 0}))
    for r in (res, awake):
        assert r.summary.stop_reason == "released"
    sleep = res.summary.sleep
    assert sleep["asleep_at_start"] == 16 and sleep["asleep_at_end"] == 15
    assert sleep["max_creep_m"] < 5e-5
    a = res.channels["torque_Nm"][res.channels["phase"] == 1]
    b = awake.channels["torque_Nm"][awake.channels["phase"] == 1]
    n = min(len(a), len(b))
    assert n > 5000  # over 50 s of release
    a, b = a[:n], b[:n]
    peak = np.abs(b).max()
    assert a.mean() == pytest.approx(b.mean(), rel=5e-3)
    assert a.max() == pytest.approx(b.max(), rel=0.02)
    per_s = int(round(1.0 / 0.01))
    twin = engine.simulate(sc.replace(numerics={"sleep_ahead_m": 0},
                                      greenhouse={"ridge_height_m": sc.greenhouse.ridge_height_m * (1 + 1e-12)}))
    c = twin.channels["torque_Nm"][twin.channels["phase"] == 1]
    m = min(n, len(c))
    seconds = m // per_s
    avg_a, avg_b, avg_c = (x[: seconds * per_s].reshape(-1, per_s).mean(axis=1) for x in (a, b, c))
    assert np.abs(avg_a - avg_b).max() < 0.02 * peak + np.abs(avg_c - avg_b).max()
    hold_a, hold_b = res.summary.release["holding_1s_Nm"], awake.summary.release["holding_1s_Nm"]
    assert abs(hold_a - hold_b) < 0.02 * peak
