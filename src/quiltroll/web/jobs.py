"""Jobs of the web app: runs and studies in one shared process pool, with live progress and cancel.

Every job, whichever tab or user started it, goes into the same :class:`JobQueue`, which owns one
:class:`quiltroll.pool.CasePool` of ``workers`` processes (one by default, ``quiltroll serve
--jobs``), so a second job waits in the pool's queue rather than overload the machine. A job
writes an ordinary run folder under ``--runs``:

- a run is one call in the pool through :func:`quiltroll.runfolder.run`, as ``quiltroll run``'s,
  so its folder (timeseries, summary, figures, report, states, snapshots) is the CLI's, and
  reports the records so far about every simulated half second (simulated time, torque so far);
- a study (``convergence``, ``table2``) or a sizing (``size``) runs its driver in a thread of the
  server, which calls :mod:`quiltroll.studies` / :mod:`quiltroll.sizing_study` with the shared
  pool: its cases queue in the pool with other jobs (at most one per worker at a time, so jobs
  take turns), and each running case reports its number, name, simulated time and torque so far
  (:class:`quiltroll.sweep.CaseProgress`); the driver writes the study's tables and report.

Cancel sets the job's stop event: the engine stops at its next record and the job writes its
results so far with ``stop_reason = "interrupted"``, as after Ctrl-C on the command line; a case
or run still waiting in the pool never starts. The job's state says so at once: a running job is
``stopping`` until its results are written, a job that has not started is ``cancelled`` there and
then (its run folder's note too), and what its pool call or driver says when it gets to it later
changes that only if the job did start after all. Other jobs go on. No UI here.
"""

from __future__ import annotations

import json
import queue
import threading
import time
import uuid
from concurrent.futures import Future
from dataclasses import dataclass, field
from pathlib import Path

from quiltroll import atomic
from quiltroll.errors import ScenarioError
from quiltroll.pool import CasePool
from quiltroll.web import safety

KINDS = {"run": "run", "convergence": "convergence study", "table2": "Table 2 study", "size": "sizing"}
"""Job kinds started from the scenario -> what the page calls them."""

ANIMATION = "animation_side.gif"
"""The side-view animation an ``animation`` job adds to a run folder (the roll close-up along the
shaft axis, one frame per saved state, time, torque and slope overlaid; :func:`quiltroll.render.video`)."""

INPUT = "input.toml"
"""The scenario a job was started with, as the editor gave it, in the job's run folder."""

BEFORE_START = "cancelled before it started"
"""The message of a job cancelled before it started."""

META = "web.json"
"""The web app's note in a run folder: kind, label, options, state (the folder lists after a restart)."""


@dataclass
class Job:
    """What the page shows of a job; updated from the pool's messages (a run) or its driver (a study)."""

    id: str
    kind: str
    name: str
    label: str
    status: str = "queued"  # queued, running, stopping (cancelled, writing its results), done, cancelled, failed
    t_s: float = 0.0
    total_s: float | None = None
    t_points: list[float] = field(default_factory=list)
    torque_points: list[float] = field(default_factory=list)
    case: int = 0
    """The case a study last reported on (1, 2, ...; 0 for a run)."""
    n_cases: int = 0
    case_name: str = ""
    torque_Nm: float | None = None
    """A study's case: drive torque at its last record [N m]."""
    peak_Nm: float | None = None
    """A study's case: largest drive torque so far [N m]."""
    cases_done: int = 0
    running: dict[str, float] = field(default_factory=dict)
    """A study's running cases: name -> fraction of its simulated time done (replaced, not changed)."""
    submitted: float = field(default_factory=time.time)
    started: float | None = None
    ended: float | None = None
    message: str = ""
    cancel_requested: bool = False

    @property
    def active(self) -> bool:
        """Not ended yet (queued, running or stopping)."""
        return self.status in ("queued", "running", "stopping")

    @property
    def cancellable(self) -> bool:
        """Queued or running, and not cancelled yet."""
        return self.status in ("queued", "running")

    @property
    def elapsed_s(self) -> float:
        if self.started is None:
            return 0.0
        return (self.ended or time.time()) - self.started

    @property
    def fraction(self) -> float:
        """How much of the job is done, 0 to 1: simulated time of total for a run; for a study, its
        cases done plus the running cases' fractions, of all its cases. A job done is whole (a run
        that wound its quilt ends before the 1.5x of the theory's time its total allows for)."""
        if self.status == "done":
            return 1.0
        if self.n_cases:
            return min((self.cases_done + sum(self.running.values())) / self.n_cases, 1.0)
        return min(self.t_s / self.total_s, 1.0) if self.total_s else 0.0

    @property
    def eta_s(self) -> float | None:
        """Wall seconds left, from the pace so far (None before the first progress)."""
        f = self.fraction
        if self.status != "running" or f <= 0:
            return None
        return self.elapsed_s * (1.0 - f) / f


class _EventStop:
    """``should_stop`` and stop request of a job: its cancel event (no signal behind it)."""

    def __init__(self, event):
        self.event = event

    def __call__(self) -> bool:
        return self.event.is_set()


def _work(job_id: str, kind: str, folder: str, duration_s: float | None, updates, stop_event) -> dict:
    """A run or an animation in a pool worker, into ``folder``; messages ``(job_id, what, ...)`` on ``updates``."""
    out = Path(folder)
    updates.put((job_id, "started", time.time()))
    stop = _EventStop(stop_event)
    if stop():  # cancelled while it waited (already handed to the pool, so not cancellable there)
        return {"status": "cancelled", "before_start": True}
    if kind == "animation":
        from quiltroll import render

        render.video(render.Replay.from_dir(out), out / ANIMATION, fps=5.0, width=480, height=360, view="side")
        return {"status": "done"}
    from quiltroll import runfolder, scenario_io

    sent = [0]

    def on_progress(t_s, total_s, rows):
        n = len(rows["t_s"])
        i = sent[0]
        updates.put((job_id, "progress", float(t_s), float(total_s), [float(v) for v in rows["t_s"][i:n]],
                     [float(v) for v in rows["torque_Nm"][i:n]]))
        sent[0] = n

    # no grid-error companion: it would be a process beside the shared pool's workers
    done = runfolder.run(scenario_io.load(out / INPUT), out, duration_s=duration_s, should_stop=stop,
                         on_progress=on_progress, with_grid_error=False)
    s = done.result.summary
    return {"status": "cancelled" if s.stop_reason == "interrupted" else "done", "code": 0 if s.stable else 1,
            "stop_reason": s.stop_reason}


def _drive_study(job: Job, folder: Path, duration_s, options: dict, stop, pool: CasePool) -> dict:
    """A study's driver, in a thread of the server: its cases go into ``pool``; it updates ``job``."""
    from quiltroll import scenario_io, sizing_study, studies, sweep

    def progress(p: sweep.CaseProgress) -> None:
        if job.started is None:
            job.started = time.time()
        if job.status == "queued":  # not "stopping": a cancel came first
            job.status = "running"
        job.case, job.n_cases, job.case_name = p.case, p.n_cases, ", ".join(p.names)
        job.t_s, job.total_s, job.torque_Nm, job.peak_Nm = p.t_s, p.total_s, p.torque_Nm, p.peak_Nm
        job.running = {**job.running, p.names[0]: min(p.t_s / p.total_s, 1.0)}

    def on_done(names, res, n_done, n_cases) -> None:
        job.cases_done, job.n_cases = n_done, n_cases
        job.running = {k: v for k, v in job.running.items() if k != names[0]}

    base, conds = scenario_io.load_conditions(folder / INPUT)
    quick = job.kind == "size" and bool(options.get("quick"))
    if quick:  # the semi-analytic roll, here and now: no pool
        job.started, job.status = time.time(), "running"
    run = {"duration_s": duration_s, "should_stop": stop, "on_done": on_done, "progress": progress, "pool": pool}
    if job.kind == "table2":
        res = studies.table2(folder, base.replace(quilt={"grid": options.get("grid", "reduced")}), **run)
    elif job.kind == "convergence":
        rows = tuple(int(r) for r in options.get("rows", (35, 70, 140)))
        res = studies.convergence(folder, base, rows=rows, timesteps=("auto",), gradings=("uniform", "roll"), **run)
    elif job.kind == "size":
        res = sizing_study.size(folder, base, sizing_study.chosen(conds), quick=quick, **run)
    else:
        raise ValueError(f"unknown job kind {job.kind!r}")
    if not res.results and not quick:  # a quick sizing simulates nothing
        return {"status": "cancelled", "before_start": True}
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
    """The server's one queue of jobs over one shared :class:`~quiltroll.pool.CasePool` of
    ``workers`` processes."""

    def __init__(self, runs_dir: str | Path, workers: int = 1):
        self.runs_dir = Path(runs_dir)
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        self.workers = workers
        self.pool = CasePool(workers, "spawn")  # no fork of the server's threads
        self._updates = self.pool.queue()
        self.jobs: dict[str, Job] = {}
        self._events: dict[str, object] = {}
        self._futures: dict[str, Future] = {}
        self._drivers: list[threading.Thread] = []
        self.last_house: tuple | None = None
        """The first page's last sizing on this server: its house, quick job and simulated job (or
        None), so that a reloaded page shows it again."""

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
        event = self.pool.event()
        self.jobs[job.id] = job
        self._events[job.id] = event
        if job.kind in ("run", "animation"):
            fut = self.pool.submit(_work, job.id, job.kind, str(folder), duration_s, self._updates, event)
        else:
            fut = Future()
            fut.set_running_or_notify_cancel()

            def drive() -> None:
                try:
                    fut.set_result(_drive_study(job, folder, duration_s, options, _EventStop(event), self.pool))
                except BaseException as exc:  # noqa: BLE001 -- shown as the job's failure
                    fut.set_exception(exc)

            driver = threading.Thread(target=drive, name=f"study {job.name}", daemon=True)
            self._drivers.append(driver)
            driver.start()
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
        if job.message == BEFORE_START and (fut.cancelled() or (fut.exception() is None
                                                                and fut.result().get("before_start"))):
            return  # cancelled before it started (cancel), and it did not start: already said and written
        job.ended = time.time()
        if fut.cancelled():
            job.status, job.message = "cancelled", BEFORE_START
        else:
            exc = fut.exception()
            if exc is None:
                got = fut.result()
                job.status = got["status"]
                if got.get("before_start"):
                    job.message = BEFORE_START
                elif job.kind == "run":
                    job.message = f"stopped: {got['stop_reason']}"
                elif got.get("interrupted") or got.get("not_run"):
                    job.message = (f"cut short: {', '.join(got['interrupted']) or 'none'}; "
                                   f"not run: {', '.join(got['not_run']) or 'none'}")
            else:
                job.status, job.message = "failed", safety.message(exc)
        self._note_state(job)

    def _note_state(self, job: Job) -> None:
        """Write ``job``'s state into its run folder's note (an animation leaves its run's alone)."""
        folder = self.runs_dir / job.name
        if folder.is_dir() and job.kind != "animation":
            write_meta(folder, status=job.status, message=job.message)

    def cancel(self, job_id: str) -> Job | None:
        """Stop a job: a queued one never starts and is ``cancelled`` at once (its run folder's
        note too); a running one is ``stopping`` at once, stops at its next record and keeps its
        results so far (``cancelled`` once they are written). Other jobs go on."""
        job = self.jobs.get(job_id)
        if job is None or not job.cancellable:
            return job
        job.cancel_requested = True
        self._events[job_id].set()  # first: a pool call or driver that gets to it now does nothing
        self._futures[job_id].cancel()  # only succeeds for a run waiting in the pool's queue
        if job.status == "running":
            job.status = "stopping"
        elif job.status == "queued" and not self._futures[job_id].done():
            # not started: the pool's call (or the study's first case) finds the stop set and
            # returns at once whenever the pool gets to it; _finished then leaves this be
            job.status, job.message, job.ended = "cancelled", BEFORE_START, time.time()
            self._note_state(job)
        return job

    def poll(self) -> None:
        """Apply the runs' messages from the pool to their jobs (call it often, from the server).
        Any error but an empty queue is raised: a dead manager must not freeze the cards silently."""
        while True:
            try:
                msg = self._updates.get_nowait()
            except queue.Empty:  # the manager's proxy raises the queue's own Empty
                return
            job = self.jobs.get(msg[0])
            if job is None:
                continue
            if msg[1] == "started":
                if job.status == "queued":
                    job.status = "running"
                if job.status in ("running", "stopping"):  # not a job cancelled before it started
                    job.started = msg[2]
            elif msg[1] == "progress":
                _, _, job.t_s, job.total_s, ts, tq = msg
                job.t_points.extend(ts)
                job.torque_points.extend(tq)

    def shutdown(self) -> None:
        """Stop every job (each keeps its results so far), let the studies write theirs, then stop
        the pool."""
        for job_id in list(self.jobs):
            self.cancel(job_id)
        for driver in self._drivers:
            driver.join()
        self.pool.shutdown()
