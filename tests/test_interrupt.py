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


def _wait_for(path, proc, limit_s: float = 600.0) -> None:
    """Wait until ``path`` exists (a run's first checkpoint, written atomically), while ``proc``
    still runs; ``limit_s`` only guards against a hang."""
    deadline = time.monotonic() + limit_s
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f"no {path.name} after {limit_s} s"
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_run_writes_its_results_and_exits_with_the_signal_code(tmp_path, sig, code):
    out = tmp_path / "run"
    # the default, 60 s simulated; signalled once its first checkpoint (1 s simulated) is written,
    # however long a loaded machine takes to get there (the default ran 60 s in about 20-60 s wall)
    proc = subprocess.Popen([sys.executable, "-m", "quiltroll", "run", "--out", str(out), "--duration", "60",
                             "--quiet", "--checkpoint-every", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env={**os.environ, "MUJOCO_GL": "egl"})
    _wait_for(out / "checkpoint.pkl", proc)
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


def test_stopped_dask_sweep_keeps_finished_cases_and_stops_the_rest():
    """On a local Dask cluster of one worker: a stop request after the first case finishes stops
    the running one at its next record ("interrupted", kept) and starts none of the rest."""
    distributed = pytest.importorskip("distributed")
    from quiltroll import scenario_io, sweep

    # c0 is short (1 s simulated); the others wind a 2.8-3.0 m quilt (about 90 s simulated, 15-20 s
    # wall each): the stop, 1 s after c0 is done, finds c1 running whatever the machine's speed
    scs = {f"c{i}": scenario_io.default().replace(quilt={"columns": 1, "length_m": 3.1 - 0.1 * i},
                                              greenhouse={"apron_m": 1.0},
                                              numerics={"duration_s": 1.0 if i == 0 else 300.0})
           for i in range(4)}
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster.scheduler_address) as client:
            # stop once the first case is done and the second has run a while
            t_first = []

            def should_stop():
                done = [k for k, v in client.who_has().items() if v]
                if done and not t_first:
                    t_first.append(time.monotonic())
                return bool(t_first) and time.monotonic() - t_first[0] > 1.0

            results = sweep.run_many(scs, scheduler=cluster.scheduler_address, should_stop=should_stop)
    stopped, not_run = sweep.cut_short(scs, results)
    assert results["c0"].summary.stop_reason == "duration"
    assert stopped == ["c1"] and 0 < results["c1"].summary.sim_s < 300.0
    assert not_run == ["c2", "c3"]


def test_interrupted_checkpointed_run_resumes_where_it_stopped(tmp_path):
    """SIGINT of a run with --checkpoint-every: it checkpoints where it stopped and says how to go
    on; --resume goes on from there to the end of the run's duration, 15 s (the records before the
    stop are kept as they were). (To the end of the roll-up it took 292 s of the suite.)"""
    out = tmp_path / "run"
    sc = tmp_path / "s.toml"
    sc.write_text("[quilt]\ncolumns = 3\ngrid = \"full\"\nlength_m = 2.0\n[greenhouse]\napron_m = 0.0\n")
    # (the grid error's companion run is left out: this is about the run's own state)
    proc = subprocess.Popen([sys.executable, "-m", "quiltroll", "run", str(sc), "--out", str(out),
                             "--quiet", "--duration", "15", "--checkpoint-every", "5", "--no-grid-error"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, "MUJOCO_GL": "egl"})
    _wait_for(out / "checkpoint.pkl", proc)  # its first checkpoint, at 5 s simulated
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=240)
    assert proc.returncode == 130, stderr
    assert f"quiltroll run --resume {out}" in stderr
    before = pd.read_csv(out / "timeseries.csv")
    t_stop = json.loads((out / "summary.json").read_text())["sim_s"]
    done = subprocess.run([sys.executable, "-m", "quiltroll", "run", "--resume", str(out), "--quiet", "--no-grid-error"],
                          capture_output=True, text=True, timeout=600, env={**os.environ, "MUJOCO_GL": "egl"})
    assert done.returncode == 0, done.stderr
    after = pd.read_csv(out / "timeseries.csv")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stop_reason"] == "duration" and t_stop < 15.0
    assert summary["sim_s"] == pytest.approx(15.0, abs=0.01)
    pd.testing.assert_frame_equal(after.iloc[: len(before)], before)


def test_interrupted_render_of_a_scenario_renders_what_ran(tmp_path):
    out = tmp_path / "render"
    proc = subprocess.Popen([sys.executable, "-m", "quiltroll", "render", "examples/thick_quilt.toml", "--out",
                             str(out), "--duration", "60"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env={**os.environ, "MUJOCO_GL": "egl"})
    time.sleep(8.0)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=240)
    assert proc.returncode == 143, stderr
    assert "interrupted by SIGTERM" in stdout and "Traceback" not in stderr
    assert json.loads((out / "summary.json").read_text())["stop_reason"] == "interrupted"
    assert (out / "sideview.png").exists()
