"""Validation: current -> torque, calibration, alignment, error metrics, fitted k, bad files."""


import numpy as np
import pandas as pd
import pytest

from quiltroll import cli, validation
from quiltroll.errors import ScenarioError


def _write(tmp_path, text, name="m.csv"):
    f = tmp_path / name
    f.write_text(text)
    return f


def test_torque_from_current_is_paper_formula_with_no_load_offset():
    c = validation.MotorConstants(k_Nm_A=20.0, i0_A=0.25)
    # T = K (I - I0) = 20 * (0.5 - 0.25) = 5 N m
    assert c.torque_Nm(0.5) == pytest.approx(5.0)
    # with I0 = 0 it is the paper's T = C_T Phi I cos(phi) with K = C_T Phi cos(phi)
    assert validation.MotorConstants(12.5).torque_Nm(0.8) == pytest.approx(10.0)


def test_calibration_recovers_motor_constant_from_synthetic_logs():
    rng = np.random.default_rng(1)
    k_true, i0_true, t_known = 18.0, 0.31, 6.0
    no_load = i0_true + rng.normal(0, 0.004, 600)
    known = i0_true + t_known / k_true + rng.normal(0, 0.004, 600)
    c = validation.calibrate(no_load, t_known, known)
    # the means of 600 samples with 4 mA noise are good to ~0.2 mA: K to ~0.1 %
    assert c.k_Nm_A == pytest.approx(k_true, rel=5e-3)
    assert c.i0_A == pytest.approx(i0_true, abs=1e-3)
    with pytest.raises(ScenarioError, match="must exceed"):
        validation.calibrate(0.5, 5.0, 0.4)


def test_metrics_on_known_offset_and_gain():
    sim = np.linspace(2.0, 12.0, 501)
    m = validation.metrics(sim + 0.7, sim)
    assert m["bias_Nm"] == pytest.approx(0.7) and m["rms_Nm"] == pytest.approx(0.7)
    assert m["max_abs_err_Nm"] == pytest.approx(0.7) and m["criterion_2Nm"] and m["within_2Nm"] == 1.0
    assert m["gain"] == pytest.approx(1.0) and m["offset_Nm"] == pytest.approx(0.7)
    g = validation.metrics(1.25 * sim - 0.5, sim)
    assert g["gain"] == pytest.approx(1.25) and g["offset_Nm"] == pytest.approx(-0.5)
    # error 0.25 s - 0.5 on s in [2, 12]: from 0 to 2.5, mean |e| = mean(0.25 s - 0.5) = 1.25
    assert g["mean_abs_err_Nm"] == pytest.approx(1.25, rel=1e-3)
    assert g["max_abs_err_Nm"] == pytest.approx(2.5) and not g["criterion_2Nm"]
    # within 2 N m where 0.25 s - 0.5 <= 2, i.e. s <= 10: 8 of the 10 N m range
    assert g["within_2Nm"] == pytest.approx(0.8, abs=0.01)


def test_alignment_recovers_a_known_clock_shift():
    t_sim = np.arange(0.0, 60.0, 0.01)
    tq_sim = 5 + np.sin(t_sim / 3.0) + 0.3 * np.sin(t_sim * 1.7)
    t_meas = np.arange(0.0, 55.0, 0.1)
    tq_meas = np.interp(t_meas + 2.37, t_sim, tq_sim)  # measurement clock started 2.37 s late
    assert validation.best_shift_s(t_meas, tq_meas, t_sim, tq_sim, 10.0, 0.01) == pytest.approx(2.37, abs=0.011)


def test_fitted_k_from_torques_computed_by_hand(default_scenario):
    """fit_k against torques worked out by hand (not by Eq. 13's code) at two points of the roll
    path, for the default (L = 3 m, rho_A = 100 kg/m^3 x 0.015 m = 1.5 kg/m^2, m0 = 16.08 kg,
    r0 = 0.033 m, delta = 0.015 m) and a true k = 0.12:

    S = 1 m, alpha = 30 deg: G = (16.08 + 3 x 1 x 1.5) 9.81 = 201.8898 N,
    r = sqrt(0.033^2 + 1 x 0.015/pi) = 0.0765745 m, k cos a + sin a = 0.1039230 + 0.5 = 0.6039230,
    M = 201.8898 x 0.0765745 x 0.6039230 = 9.336411 N m;
    S = 2 m, alpha = 50 deg: G = (16.08 + 9) 9.81 = 246.0348 N, r = sqrt(0.001089 + 0.0095493) =
    0.1031421 m, 0.12 x 0.6427876 + 0.7660444 = 0.8431790, M = 21.39697 N m.
    (7 digits: k to ~1e-7, dM/dk = G r cos a = 13.4 and 16.3 N m.)"""
    s, a = np.array([1.0, 2.0]), np.radians([30.0, 50.0])
    assert validation.fit_k([9.336411, 21.39697], s, a, default_scenario) == pytest.approx(0.12, rel=1e-5)
    # no rolling resistance: only the slope term, M = G r sin a = 7.729801 and 19.43957 N m
    assert validation.fit_k([7.729801, 19.43957], s, a, default_scenario) == pytest.approx(0.0, abs=1e-6)
    # the double layout: the flanges hang on the shaft (5 % of each 4 kg frame: + 0.4 kg to m0) and
    # the frames are towed on their rails (2 x (3.8 + 4 x 0.1) = 8.4 kg, slope component only):
    # S = 1 m: G = 20.98 x 9.81 = 205.8138 N, towed 8.4 x 9.81 x 0.5 = 41.202 N,
    # M = 0.0765745 (205.8138 x 0.6039230 + 41.202) = 12.67290 N m; S = 2 m: G = 249.9588 N,
    # towed 8.4 x 9.81 x 0.7660444 = 63.12513 N, M = 0.1031421 (249.9588 x 0.8431790 + 63.12513) = 28.24909 N m
    double = default_scenario.replace(machine={"layout": "double"})
    assert validation.fit_k([12.67290, 28.24909], s, a, double) == pytest.approx(0.12, rel=1e-5)


def _fake_run(tmp_path, default_scenario):
    """A run directory whose torque is a known curve (no simulation needed)."""
    t = np.arange(0.0, 40.0, 0.01)
    sim = pd.DataFrame({"t_s": t, "torque_Nm": 6 + 2 * np.sin(t / 4), "rolled_length_m": 0.02 * t,
                        "slope_deg": 50 - 0.5 * t})
    d = tmp_path / "run"
    d.mkdir()
    sim.to_csv(d / "timeseries.csv", index=False)
    (d / "scenario.toml").write_text(default_scenario.dumps())
    return d, sim


def test_validate_end_to_end_on_hand_made_tests(tmp_path, default_scenario, capsys):
    run, sim = _fake_run(tmp_path, default_scenario)
    k, i0 = 20.0, 0.25
    lines = ["# hand-made: two tests, offsets +0.4 and -0.4 N m, shifts 1.0 and -0.5 s", "test,t_s,left_A,right_A"]
    for tid, shift, off in (("a", 1.0, 0.4), ("b", -0.5, -0.4)):
        tm = np.arange(0.0, 35.0, 0.1)
        tq = np.interp(tm + shift, sim["t_s"], sim["torque_Nm"]) + off
        lines += [f"{tid},{a:.2f},{i0 + 0.5 * b / k:.6f},{i0 + 0.5 * b / k:.6f}" for a, b in zip(tm, tq)]
    f = _write(tmp_path, "\n".join(lines) + "\n")
    out = tmp_path / "val"
    rc = cli.main(["validate", str(f), "--run", str(run), "--torque-constant", "20", "--no-load-current", "0.25",
                   "--out", str(out)])
    assert rc == 0
    import json

    s = json.loads((out / "validation.json").read_text())
    assert s["tests"]["a"]["shift_s"] == pytest.approx(1.0, abs=0.011)
    assert s["tests"]["b"]["shift_s"] == pytest.approx(-0.5, abs=0.011)
    assert s["tests"]["a"]["bias_Nm"] == pytest.approx(0.4, abs=0.02)
    assert s["tests"]["b"]["bias_Nm"] == pytest.approx(-0.4, abs=0.02)
    # the offsets cancel in the mean curve
    assert abs(s["mean"]["bias_Nm"]) < 0.02 and s["mean"]["criterion_2Nm"]
    assert {p.name for p in out.iterdir()} >= {"report.md", "validation.png", "aligned.csv", "validation.json"}


@pytest.mark.parametrize("text, match", [
    ("", "is empty"),
    ("t_s,left_A\n", "no data rows"),
    ("time,left_A\n0,1\n1,2\n", "missing the time column"),
    ("t_s,left\n0,1\n1,2\n", "unknown unit"),
    ("t_s,test\n0,1\n1,1\n", "missing current columns"),
    ("t_s,left_A\n0,1\n2,1\n1,1\n", "time must increase"),
    ("t_s,left_A\n0,1\n1,x\n", "must be numeric"),
    # an empty test id (found by the fuzz test: it dropped the row's test and left no test at all)
    ("t_s,test,left_A\n0.0,,0.0\n", "must name the test on every line"),
    ("t_s,test,left_A\n0,a,1\n1,a,1\n2, ,1\n", "empty on line 4"),
])
def test_bad_measurement_files(tmp_path, text, match):
    with pytest.raises(ScenarioError, match=match):
        validation.read_measured(_write(tmp_path, text))


def test_milliamps_and_milliseconds_are_converted(tmp_path):
    m = validation.read_measured(_write(tmp_path, "t_ms,left_mA\n0,250\n100,500\n"))
    df = m.tests["1"]
    np.testing.assert_allclose(df["t_s"], [0.0, 0.1])
    np.testing.assert_allclose(df["left"], [0.25, 0.5])


def test_cli_bad_file_exit_2_one_line(tmp_path, capsys):
    f = _write(tmp_path, "t_s,left\n0,1\n")
    rc = cli.main(["validate", str(f), "--torque-constant", "20", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "unknown unit" in err and err.strip().count("\n") == 0
