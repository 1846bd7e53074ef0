"""Jobs of the web app: runs and studies in one process pool, with live progress and cancel.

Every job, whichever tab or user started it, goes into the same :class:`JobQueue`: a process pool
of ``workers`` processes (one by default), so a second job waits in the queue rather than
overload the machine. A job's worker writes an ordinary run folder under ``--runs``:

- a run goes through ``quiltroll run``'s own code (:func:`quiltroll.cli._run`), so its folder
  (timeseries, summary, figures, report, states, snapshots) is the CLI's, and reports the records
  so far about every simulated half second (simulated time, torque so far);
- a study (``convergence``, ``table2``) or a sizing (``size``) goes through
  :mod:`quiltroll.studies` / :mod:`quiltroll.sizing_study` with ``jobs=1`` (its cases one after
  the other in this worker); each case reports its number and simulated time (:class:`_CaseProgress`),
  not its torque.

Cancel sets the job's stop event: the engine stops at its next record and the job writes its
results so far with ``stop_reason = "interrupted"``, as after Ctrl-C on the command line. A job
still queued is taken off the queue. No UI here.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import signal
import threading
import time
import uuid
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

from quiltroll import atomic
from quiltroll.errors import ScenarioError
from quiltroll.web import safety

KINDS = {"run": "run", "convergence": "convergence study", "table2": "Table 2 study", "size": "sizing"}
"""Job kinds started from the scenario -> what the page calls them."""

ANIMATION = "animation_side.gif"
"""The side-view animation an ``animation`` job adds to a run folder (the roll close-up along the
shaft axis, one frame per saved state, time, torque and slope overlaid; :func:`quiltroll.render.video`)."""

INPUT = "input.toml"
"""The scenario a job was started with, as the editor gave it, in the job's run folder."""

META = "web.json"
"""The web app's note in a run folder: kind, label, options, state (the folder lists after a restart)."""


@dataclass
class Job:
    """What the page shows of a job; updated from the worker's messages."""

    id: str
    kind: str
    name: str
    label: str
    status: str = "queued"  # queued, running, done, cancelled, failed
    t_s: float = 0.0
    total_s: float | None = None
    t_points: list[float] = field(default_factory=list)
    torque_points: list[float] = field(default_factory=list)
    case: int = 0
    """The case a study is running (1, 2, ...; 0 for a run)."""
    submitted: float = field(default_factory=time.time)
    started: float | None = None
    ended: float | None = None
    message: str = ""
    cancel_requested: bool = False

    @property
    def active(self) -> bool:
        return self.status in ("queued", "running")

    @property
    def elapsed_s(self) -> float:
        if self.started is None:
            return 0.0
        return (self.ended or time.time()) - self.started

    @property
    def eta_s(self) -> float | None:
        """Wall seconds left, from the pace so far (None before the first progress)."""
        if self.status != "running" or not self.total_s or self.t_s <= 0:
            return None
        return self.elapsed_s * max(self.total_s - self.t_s, 0.0) / self.t_s


class _EventStop:
    """``should_stop`` and stop request of a job: its cancel event (no signal behind it)."""

    requested = None
    exit_code = 0

    def __init__(self, event):
        self.event = event

    def __call__(self) -> bool:
        return self.event.is_set()


def _init_worker() -> None:
    """Pool worker: Ctrl-C on ``quiltroll serve`` goes to the server, which cancels its jobs."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _work(job_id: str, kind: str, folder: str, duration_s: float | None, options: dict, updates, stop_event) -> dict:
    """A job in a pool worker: run it into ``folder``; messages ``(job_id, what, ...)`` on ``updates``."""
    out = Path(folder)
    updates.put((job_id, "started", time.time()))
    stop = _EventStop(stop_event)
    if stop():  # cancelled while it waited (already handed to the pool, so not cancellable there)
        return {"status": "cancelled", "before_start": True}
    if kind == "animation":
        from quiltroll import render

        render.video(render.Replay.from_dir(out), out / ANIMATION, fps=5.0, width=480, height=360, view="side")
        return {"status": "done"}
    if kind == "run":
        from quiltroll import cli

        sent = [0]

        def on_progress(t_s, total_s, rows):
            n = len(rows["t_s"])
            i = sent[0]
            updates.put((job_id, "progress", float(t_s), float(total_s), [float(v) for v in rows["t_s"][i:n]],
                         [float(v) for v in rows["torque_Nm"][i:n]]))
            sent[0] = n

        args = argparse.Namespace(scenario=str(out / INPUT), out=str(out), duration=duration_s, quiet=True,
                                  checkpoint_every=None, resume=None)
        code = cli._run(args, stop, on_progress)
        summary = json.loads((out / "summary.json").read_text())
        return {"status": "cancelled" if summary["stop_reason"] == "interrupted" else "done", "code": code,
                "stop_reason": summary["stop_reason"]}
    from quiltroll import scenario

    base, conds = scenario.load_conditions(out / INPUT)
    with _CaseProgress(job_id, updates):
        return _study(kind, out, base, conds, duration_s, options, stop)


class _CaseProgress:
    """While a study runs its cases one after the other in this worker (``jobs=1``), each case's
    ``engine.simulate`` reports its simulated time: ``(job_id, "case", k, t_s, total_s)``. The
    studies call ``engine.simulate`` with no progress of their own; this worker process only
    runs this job, and the engine's function is put back after it."""

    def __init__(self, job_id, updates):
        self.job_id, self.updates, self.case, self.orig = job_id, updates, 0, None

    def __enter__(self):
        from quiltroll import engine

        self.orig = engine.simulate

        def simulate(sc, **kw):
            self.case += 1
            k = self.case

            def progress(t_s, total_s):
                self.updates.put((self.job_id, "case", k, float(t_s), float(total_s)))

            if kw.get("progress") is None:
                kw["progress"] = progress
            return self.orig(sc, **kw)

        engine.simulate = simulate
        return self

    def __exit__(self, *exc):
        from quiltroll import engine

        engine.simulate = self.orig


def _study(kind, out, base, conds, duration_s, options, stop) -> dict:
    from quiltroll import conditions, sizing_study, studies

    if kind == "table2":
        res = studies.table2(out, base.replace(quilt={"grid": options.get("grid", "reduced")}), jobs=1,
                             duration_s=duration_s, should_stop=stop)
    elif kind == "convergence":
        rows = tuple(int(r) for r in options.get("rows", (35, 70, 140)))
        res = studies.convergence(out, base, rows=rows, timesteps=("auto",), gradings=("uniform", "roll"),
                                  jobs=1, duration_s=duration_s, should_stop=stop)
    elif kind == "size":
        res = sizing_study.size(out, base, conds or list(conditions.DEFAULTS.values()), jobs=1,
                                duration_s=duration_s, should_stop=stop)
    else:
        raise ValueError(f"unknown job kind {kind!r}")
    cut = bool(res.interrupted or res.not_run)
    return {"status": "cancelled" if cut else "done", "interrupted": list(res.interrupted),
            "not_run": list(res.not_run)}


def new_name(kind: str) -> str:
    """A fresh run folder name: time, kind and a random tag (``20261217-071502-run-3fa2c1``)."""
    return f"{time.strftime('%Y%m%d-%H%M%S')}-{kind}-{uuid.uuid4().hex[:6]}"


def write_meta(folder: Path, **values) -> None:
    path = folder / META
    meta = json.loads(path.read_text()) if path.exists() else {}
    meta.update(values)
    atomic.write_text(path, json.dumps(meta, indent=2) + "\n")


class JobQueue:
    """The server's one queue of jobs over a process pool of ``workers`` processes."""

    def __init__(self, runs_dir: str | Path, workers: int = 1):
        self.runs_dir = Path(runs_dir)
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        self.workers = workers
        self._ctx = multiprocessing.get_context("spawn")  # no fork of the server's threads
        self._manager = self._ctx.Manager()
        self._updates = self._manager.Queue()
        self._pool = self._new_pool()
        self._lock = threading.Lock()
        self.jobs: dict[str, Job] = {}
        self._events: dict[str, object] = {}
        self._futures: dict[str, object] = {}

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=self.workers, mp_context=self._ctx, initializer=_init_worker)

    def submit(self, kind: str, toml_text: str, profile_csv: Path | None = None, duration_s: float | None = None,
               options: dict | None = None, label: str = "") -> Job:
        """Queue a job of ``kind`` on the scenario ``toml_text`` (checked by the caller); its run
        folder is new, under the runs folder, with the scenario (and roof CSV) beside the results."""
        if kind not in KINDS:
            raise ValueError(f"unknown job kind {kind!r}")
        name = new_name(kind)
        folder = safety.run_folder(self.runs_dir, name)
        folder.mkdir()
        atomic.write_text(folder / INPUT, toml_text)
        if profile_csv is not None:
            (folder / profile_csv.name).write_bytes(profile_csv.read_bytes())
        options = dict(options or {})
        job = Job(id=uuid.uuid4().hex, kind=kind, name=name, label=label or KINDS[kind])
        write_meta(folder, kind=kind, label=job.label, duration_s=duration_s, options=options, status="queued",
                   submitted=job.submitted)
        return self._enqueue(job, folder, duration_s, options)

    def _enqueue(self, job: Job, folder: Path, duration_s: float | None, options: dict) -> Job:
        event = self._manager.Event()
        args = (_work, job.id, job.kind, str(folder), duration_s, options, self._updates, event)
        with self._lock:
            self.jobs[job.id] = job
            self._events[job.id] = event
            try:
                fut = self._pool.submit(*args)
            except BrokenProcessPool:  # a worker died (it would have said why in the server's log)
                self._pool = self._new_pool()
                fut = self._pool.submit(*args)
            self._futures[job.id] = fut
        fut.add_done_callback(lambda f, j=job: self._finished(j, f))
        return job

    def animate(self, name: str) -> Job:
        """Queue the side-view animation of run folder ``name`` (a name under the runs folder)."""
        folder = safety.run_folder(self.runs_dir, name)
        if not (folder / "states.npz").exists():
            raise ScenarioError("run", f"{name} has no saved states (states.npz) to animate")
        job = Job(id=uuid.uuid4().hex, kind="animation", name=name, label="side-view animation")
        return self._enqueue(job, folder, None, {})

    def _finished(self, job: Job, fut) -> None:
        job.ended = time.time()
        if fut.cancelled():
            job.status, job.message = "cancelled", "cancelled before it started"
        else:
            exc = fut.exception()
            if exc is None:
                got = fut.result()
                job.status = got["status"]
                if got.get("before_start"):
                    job.message = "cancelled before it started"
                elif job.kind == "run":
                    job.message = f"stopped: {got['stop_reason']}"
                elif got.get("interrupted") or got.get("not_run"):
                    job.message = (f"cut short: {', '.join(got['interrupted']) or 'none'}; "
                                   f"not run: {', '.join(got['not_run']) or 'none'}")
            else:
                job.status, job.message = "failed", safety.message(exc)
                if isinstance(exc, BrokenProcessPool):
                    with self._lock:
                        self._pool = self._new_pool()
        folder = self.runs_dir / job.name
        if folder.is_dir() and job.kind != "animation":  # an animation leaves its run's state alone
            write_meta(folder, status=job.status, message=job.message)

    def cancel(self, job_id: str) -> Job | None:
        """Stop a job: a queued one never starts, a running one stops at its next record and
        keeps its results so far."""
        job = self.jobs.get(job_id)
        if job is None or not job.active:
            return job
        job.cancel_requested = True
        self._events[job_id].set()
        fut = self._futures.get(job_id)
        if fut is not None:
            fut.cancel()  # only succeeds while it waits in the queue
        return job

    def poll(self) -> None:
        """Apply the workers' messages to the jobs (call it often, from the server)."""
        while True:
            try:
                msg = self._updates.get_nowait()
            except Exception:  # noqa: BLE001 -- queue.Empty through the manager's proxy
                return
            job = self.jobs.get(msg[0])
            if job is None:
                continue
            if msg[1] == "started":
                if job.status == "queued":
                    job.status = "running"
                job.started = msg[2]
            elif msg[1] == "case":
                _, _, job.case, job.t_s, job.total_s = msg
            elif msg[1] == "progress":
                _, _, job.t_s, job.total_s, ts, tq = msg
                job.t_points.extend(ts)
                job.torque_points.extend(tq)

    def shutdown(self) -> None:
        """Stop every job (each keeps its results so far), then the pool and the manager."""
        for job_id in list(self.jobs):
            self.cancel(job_id)
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._manager.shutdown()
