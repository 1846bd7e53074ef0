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
