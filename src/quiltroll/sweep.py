"""Sweeps: many scenarios run serially, in a process pool or on a Dask cluster, with progress and stop.

:func:`run_many` runs a study's cases serially, in a :class:`quiltroll.pool.CasePool` (its own, or
one shared with other callers such as the web app's jobs) or on a Dask cluster, with a stop
request, a call as each case ends and per-case progress (:class:`CaseProgress`: simulated time,
torque so far). The studies (:mod:`quiltroll.studies`, :mod:`quiltroll.sizing_study`,
:mod:`quiltroll.deviation_study`) define their cases and tables, and pass ``jobs``, ``pool``,
``scheduler``, ``should_stop``, ``on_done`` and ``progress`` on to it.
"""

from __future__ import annotations

import uuid
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass

import numpy as np

from quiltroll.errors import ScenarioError
from quiltroll.pool import POOL_POLL_S, CasePool, PolledStop
from quiltroll.result import Result
from quiltroll.scenario import Scenario

STATE_INTERVAL_S = 0.5
"""Each case keeps its state about every 0.5 s (``CASE/states.npz``) for its pictures."""

DASK_POLL_S = 0.5
"""Wall time [s] between a Dask task's reads of the cluster-wide stop event."""

@dataclass(frozen=True)
class CaseProgress:
    """Where a running case of :func:`run_many` stands (its ``progress`` callback's argument)."""

    names: list[str]
    """The case's names (those sharing its scenario)."""
    case: int
    """Its number among the distinct scenarios, 1 to ``n_cases``, in the order given."""
    n_cases: int
    t_s: float
    """Simulated time so far [s]."""
    total_s: float
    """Simulated time it runs to at most [s]."""
    torque_Nm: float | None
    """Drive torque at the last record [N m] (None before the first)."""
    peak_Nm: float | None
    """Largest drive torque of the roll-up so far [N m]: after the drive's speed ramp, as the
    summary's ``max_torque_Nm`` (None before)."""


def _simulate(args: tuple[Scenario, float | None, bool], should_stop=None, report=None):
    """One case; ``report(t_s, total_s, torque_Nm, peak_Nm)`` about every simulated half second
    (:class:`CaseProgress`). Its :class:`Result`, or, if the third argument is true, the result
    and the case's built model (for its pictures)."""
    from quiltroll import engine
    from quiltroll.run.summary import rolling_up

    sc, duration, with_model = args
    run = engine.Run(sc, duration_s=duration, keep_states=STATE_INTERVAL_S)
    progress = None
    if report is not None:
        seen = {"n": 0, "peak": None}

        def progress(t_s, total_s):
            rows = run.probe.rows
            n, tq = len(rows["t_s"]), rows["torque_Nm"]
            new = {k: np.asarray(rows[k][seen["n"]:n]) for k in ("t_s", "phase", "torque_Nm")}
            up = new["torque_Nm"][rolling_up(new, sc.numerics.record_interval_s)]
            if len(up):
                seen["peak"] = float(up.max()) if seen["peak"] is None else max(seen["peak"], float(up.max()))
            seen["n"] = n
            report(float(t_s), float(total_s), float(tq[-1]) if n else None, seen["peak"])

    run.advance(progress, should_stop)
    return (run.result(), run.st.b) if with_model else run.result()


def _pool_case(key: str, args, stop_event, progress_queue):
    """A case in a pool worker: None (not run) if its caller was stopped while it waited."""
    if stop_event.is_set():
        return None
    report = None if progress_queue is None else lambda *p: progress_queue.put((key, *p))
    return _simulate(args, PolledStop(stop_event, POOL_POLL_S), report)


def run_many(scenarios: dict[str, Scenario], jobs: int = 1, duration_s: float | None = None,
             scheduler: str | None = None, should_stop=None, on_done=None, progress=None,
             pool: CasePool | None = None, models: dict | None = None) -> dict[str, Result]:
    """Simulate each named scenario; identical scenarios run once.

    ``jobs > 1`` runs them in a :class:`quiltroll.pool.CasePool` of that many workers (the
    platform's default start method) made for this call; ``pool`` runs them in that pool instead,
    shared with other callers (``jobs`` is then ignored). Either way this call has at most one case
    per worker queued or running, and hands out the next as one ends, so the cases of callers sharing
    a pool take turns. ``scheduler`` (a Dask scheduler address, ``tcp://host:8786``) runs them on
    that Dask cluster instead (``pip install distributed``; the workers need quiltroll installed).
    Results are identical to a serial run either way (MuJoCo is deterministic).

    ``should_stop()`` turning true (a :class:`quiltroll.interrupt.StopRequest`) stops this call's
    running cases at their next record (``stop_reason = "interrupted"``) and starts no more (a
    case waiting in a shared pool's queue never starts): the returned dict then holds only the
    cases that ran (not on Dask). Other callers of a shared pool go on.

    ``on_done(names, result, n_done, n_cases)`` is called as each case ends (the names sharing
    that scenario; on Dask once all have ended), and ``progress(p)`` (a :class:`CaseProgress`)
    about every simulated half second of each running case (not on Dask): a study's progress.
    Both are called in the caller's thread.

    ``models``, a dict, receives each case's built model (name -> :class:`quiltroll.model.Built`,
    from the worker that ran it, without its MjSpec): a study draws its pictures with it instead of
    building the model again.
    """
    unique: dict[str, Scenario] = {}
    key_of: dict[str, str] = {}
    for name, sc in scenarios.items():
        key = sc.dumps()
        key_of[name] = key
        unique.setdefault(key, sc)
    keys = list(unique)
    work = {k: (unique[k], duration_s, models is not None) for k in keys}
    names_of = {k: [n for n in scenarios if key_of[n] == k] for k in keys}
    by_key: dict[str, Result] = {}
    built_of: dict = {}

    def finished(k: str, got) -> None:
        res = got
        if models is not None:
            res, built_of[k] = got
        by_key[k] = res
        if on_done is not None:
            on_done(names_of[k], res, len(by_key), len(keys))

    def reporter(k: str):
        if progress is None:
            return None
        return lambda *p: progress(CaseProgress(names_of[k], keys.index(k) + 1, len(keys), *p))

    if scheduler is not None:
        got = _run_on_dask(scheduler, list(work.values()), should_stop)
        for k, r in zip(keys, got):
            if r is not None:
                finished(k, r)
    elif pool is None and (jobs <= 1 or len(work) == 1):
        for k in keys:
            if should_stop is not None and should_stop():
                break
            finished(k, _simulate(work[k], should_stop, reporter(k)))
    elif pool is None:
        with CasePool(min(jobs, len(work))) as own:
            _run_in_pool(own, work, should_stop, finished, reporter)
    else:
        _run_in_pool(pool, work, should_stop, finished, reporter)
    if models is not None:
        models.update({name: built_of[key_of[name]] for name in scenarios if key_of[name] in built_of})
    return {name: by_key[key_of[name]] for name in scenarios if key_of[name] in by_key}


def _run_in_pool(pool: CasePool, work: dict, should_stop, finished, reporter) -> None:
    """:func:`run_many`'s cases ``work`` (key -> arguments) in ``pool``, at most one per worker at a
    time; its wait loop wakes every 0.2 s to pass on progress and look at ``should_stop``."""
    stop_event = pool.event()
    reports = {k: reporter(k) for k in work}
    updates = pool.queue() if any(reports.values()) else None
    queued, running, stopped = list(work), {}, False
    try:
        while queued or running:
            stopped = stopped or (should_stop is not None and should_stop())
            if stopped:
                stop_event.set()  # the running cases stop at their next record
                for f in running:
                    f.cancel()  # succeeds for a case still waiting in the pool's queue
            # hand out a case only when a worker is free: a stop then starts none of the rest
            while queued and len(running) < pool.workers and not stopped:
                k = queued.pop(0)
                running[pool.submit(_pool_case, k, work[k], stop_event, updates)] = k
            if not running:
                break
            done, _ = wait(running, timeout=0.2, return_when=FIRST_COMPLETED)
            while updates is not None and not updates.empty():  # a case's last report comes before its end
                k, *p = updates.get()
                reports[k](*p)
            for f in done:
                k = running.pop(f)
                res = None if f.cancelled() else f.result()
                if res is not None:
                    finished(k, res)
    except BaseException:
        stop_event.set()  # a case failed (or the caller was interrupted): stop this call's other cases
        raise


def workers(jobs: int, pool: CasePool | None) -> int:
    """How many workers :func:`run_many` gives the cases (for a study's report; 1: serial)."""
    return pool.workers if pool is not None else max(jobs, 1)


def cut_short(scenarios: dict[str, Scenario], results: dict[str, Result]) -> tuple[list[str], list[str]]:
    """Cases ``interrupted`` while running, and cases never run."""
    stopped = [n for n, r in results.items() if r.summary.stop_reason == "interrupted"]
    return stopped, [n for n in scenarios if n not in results]


def _simulate_on_dask(args, stop_name: str) -> Result | None:
    """A Dask task: None (not run) if the study was stopped before it started."""
    from distributed import Event

    event = Event(stop_name)
    if event.is_set():
        return None
    return _simulate(args, PolledStop(event, DASK_POLL_S))


def _run_on_dask(address: str, work: list, should_stop=None) -> list[Result | None]:
    """Each case as a task on the Dask cluster at ``address``. On ``should_stop()`` a cluster-wide
    event stops the running tasks at their next record; the tasks not started return None."""
    try:
        from distributed import Client, Event, wait as dask_wait
    except ImportError:
        raise ScenarioError("--scheduler", "needs Dask's distributed package: pip install distributed") from None
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise ScenarioError("--scheduler", f"cannot connect to the Dask scheduler at {address}: {exc}") from None
    with client:
        name = f"quiltroll-stop-{uuid.uuid4().hex}"
        stop = Event(name, client=client)
        futures = [client.submit(_simulate_on_dask, w, name, pure=False) for w in work]
        while not all(f.done() for f in futures):
            try:
                dask_wait(futures, timeout=0.2, return_when="FIRST_COMPLETED")
            except TimeoutError:
                pass
            if should_stop is not None and should_stop() and not stop.is_set():
                stop.set()
        return client.gather(futures)


def cut_short_text(stopped, not_run) -> str:
    """A sentence naming the cases a stop request cut short (empty if none)."""
    parts = ([f"interrupted while running: {', '.join(stopped)}"] if stopped else []) + (
        [f"not run: {', '.join(not_run)}"] if not_run else [])
    return f" **The study was stopped** ({'; '.join(parts)}); its figures cover what ran." if parts else ""
