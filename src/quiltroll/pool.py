"""A process pool for simulation cases that several callers can share.

:class:`CasePool` owns a :class:`~concurrent.futures.ProcessPoolExecutor` whose workers leave
SIGINT and SIGTERM to the parent (a Ctrl-C reaches every process of the terminal's group; the
parent stops the cases through their stop events), and a :mod:`multiprocessing` manager that makes
what a caller hands its cases: a stop event of its own and a progress queue. Manager objects can
travel in a submitted call's arguments; a plain ``ctx.Event`` cannot.

Callers in several threads may share one pool (the web app's jobs, :mod:`quiltroll.web.jobs`):
their calls wait in the executor's one first-in-first-out queue, so they queue rather than
overload the machine. :func:`quiltroll.sweep.run_many` uses a given pool or makes one per call.
"""

from __future__ import annotations

import multiprocessing
import signal
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool


POOL_POLL_S = 0.05
"""Wall time [s] between a pool case's reads of its stop event."""


def _init_worker() -> None:
    """Pool worker: leave SIGINT and SIGTERM to the parent, which stops the cases."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


class CasePool:
    """``workers`` worker processes started by ``context`` (a :mod:`multiprocessing` start method,
    None: the platform's default), and a manager for stop events and progress queues."""

    def __init__(self, workers: int, context: str | None = None):
        if workers < 1:
            raise ValueError(f"a pool needs at least one worker; got {workers}")
        self.workers = workers
        self._ctx = multiprocessing.get_context(context)
        self._manager = self._ctx.Manager()
        self._lock = threading.Lock()
        self._executor = self._new_executor()

    def _new_executor(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=self.workers, mp_context=self._ctx, initializer=_init_worker)

    def submit(self, fn, /, *args) -> Future:
        """Queue ``fn(*args)`` (picklable) behind the calls already queued."""
        with self._lock:
            try:
                return self._executor.submit(fn, *args)
            except BrokenProcessPool:  # a worker died (it said why on stderr): new workers for the rest
                self._executor = self._new_executor()
                return self._executor.submit(fn, *args)

    def event(self):
        """A new stop event that a submitted call can read (``is_set()``) and the caller set."""
        return self._manager.Event()

    def queue(self):
        """A new queue that submitted calls can ``put`` on and the caller read."""
        return self._manager.Queue()

    def shutdown(self) -> None:
        """Drop the calls still queued, wait for the running ones, stop the workers and the manager."""
        self._executor.shutdown(wait=True, cancel_futures=True)
        self._manager.shutdown()

    def __enter__(self) -> "CasePool":
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()


class PolledStop:
    """A case's ``should_stop``: ``is_set()`` of an event in another process (a manager's, or a Dask
    cluster's), read at most every ``every_s`` of wall time (each read is a round trip)."""

    def __init__(self, event, every_s: float):
        self.event, self.every_s = event, every_s
        self.last = 0.0
        self.set = False

    def __call__(self) -> bool:
        now = time.monotonic()
        if not self.set and now - self.last >= self.every_s:
            self.last = now
            self.set = self.event.is_set()
        return self.set
