"""A run stopped by Ctrl-C (SIGINT) or SIGTERM keeps its work: it stops at the next record, writes
every output with stop_reason "interrupted", prints one line and exits 130 or 143."""

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_run_writes_its_results_and_exits_with_the_signal_code(tmp_path, sig, code):
    out = tmp_path / "run"
    # the default 3D grid runs at about 1 wall s per simulated s: 60 s cannot finish in the wait
    proc = subprocess.Popen([sys.executable, "-m", "quiltroll", "run", "--out", str(out), "--duration", "60",
                             "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "MUJOCO_GL": "egl"})
    time.sleep(8.0)  # imports, build and a few simulated seconds
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=240)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr
    assert f"interrupted by {signal.Signals(sig).name}" in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stop_reason"] == "interrupted" and summary["stable"]
    ts = pd.read_csv(out / "timeseries.csv")
    assert len(ts) > 10 and 0 < ts["t_s"].iloc[-1] < 60.0
    assert summary["sim_s"] == pytest.approx(ts["t_s"].iloc[-1], abs=1e-4)  # the CSV keeps 6 digits
    for name in ("scenario.toml", "torque.png", "states.npz", "report.md"):
        assert (out / name).exists(), name


def test_interrupted_study_keeps_its_cases_and_says_which_were_cut_short(tmp_path):
    out = tmp_path / "study"
    # four 3D cases of 40 s simulated on 2 workers (about 40 s wall each): two run, two wait
    proc = subprocess.Popen([sys.executable, "-m", "quiltroll", "study", "convergence", "--rows", "30,31,32,33",
                             "--grading", "uniform", "--columns", "10", "--duration", "40", "--jobs", "2",
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "MUJOCO_GL": "egl"})
    time.sleep(12.0)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted by SIGINT" in stderr
    report = (out / "report.md").read_text()
    assert "The study was stopped" in report
    ran = [json.loads((out / case / "summary.json").read_text()) for case in
           ("uniform_rows030_dtauto", "uniform_rows031_dtauto")]
    assert all(s["stop_reason"] == "interrupted" and 0 < s["sim_s"] < 40.0 for s in ran)
    # a case is handed out only to a free worker: the two waiting ones never started
    assert "not run: uniform_rows032_dtauto, uniform_rows033_dtauto" in report
    assert not (out / "uniform_rows032_dtauto").exists()
