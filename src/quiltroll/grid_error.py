"""The discretisation error of a run's answer, from a companion run on a coarser grid.

Every torque figure of the rigid-fragment model moves with the fragments' size (README, "Which
discretisation to choose"). :func:`companion` is the run's scenario with half its rows (same
grading, columns and time-step rule), and :func:`estimate` compares each figure of the two runs.
The estimated error of the run's figure ``f_N`` is the change from the companion's,

.. math:: e = |f_N - f_{N/2}|,

which bounds the error ``|f_N - f_\\infty|`` wherever the figure converges monotonically at first
order or faster: with ``f_N - f_\\infty ~ C h^p``, ``p >= 1``, the error is
``|f_N - f_{N/2}| / (2^p - 1) <= e``. In the convergence tables (README) the mean's change falls
2-4.5x per doubling of graded rows, the 1 s peak's 1.2-10x (case 4's 1 s peak barely: a second-order
estimate, ``e / 3``, would have missed its next change), and every 70-row ``e`` bracketed the change
to 130-140 rows; the raw peak does not converge and its ``e`` bounds nothing. The companion runs in a worker process of its own, beside the run (``quiltroll run``,
:mod:`quiltroll.cli`), and costs about a quarter of the run on graded rows.
"""

from __future__ import annotations

from quiltroll.scenario import Scenario

FIGURES = ("peak_1s_Nm", "mean_torque_Nm", "max_torque_Nm")
"""The summary's torque figures [N m] whose grid error is estimated: the 1 s peak (which sizes a
motor), the mean after the start, and the raw peak (grid-dependent)."""

MIN_ROWS = 4
"""Fewest rows a run must have for a companion of half as many."""


def companion(sc: Scenario) -> Scenario | None:
    """The scenario on the coarser grid: half the rows (rounded down), all else the same; None if
    the run has fewer than :data:`MIN_ROWS` rows."""
    if sc.n_rows < MIN_ROWS:
        return None
    return sc.replace(quilt={"rows": sc.n_rows // 2})


def grid_name(sc: Scenario) -> str:
    """The grid in words: ``70 rows graded to the roll, reduced (one column of full width)``."""
    q = sc.quilt
    rows = f"{sc.n_rows} {'rows graded to the roll' if q.row_grading == 'roll' else 'uniform rows'}"
    if q.built_grid == "reduced":
        return f"{rows}, reduced (one column of full width)"
    return f"{rows} x {q.n_columns} columns"


def estimate(fine, coarse, rows_fine: int, rows_coarse: int) -> dict:
    """The grid error of the run's figures (summaries ``fine`` and ``coarse``,
    :class:`quiltroll.summary.RunSummary`, of the run and its
    companion, on ``rows_fine`` and ``rows_coarse`` rows): both runs' figures, their difference
    ``fine - coarse`` and the estimate ``|fine - coarse|`` [N m], per figure of :data:`FIGURES`
    (None where either run lacks it)."""
    out = {"available": True, "rows": rows_fine, "companion_rows": rows_coarse,
           "fine": {}, "coarse": {}, "difference": {}, "estimate": {}}
    for key in FIGURES:
        a, b = getattr(fine, key), getattr(coarse, key)
        out["fine"][key], out["coarse"][key] = a, b
        diff = None if a is None or b is None else a - b
        out["difference"][key] = diff
        out["estimate"][key] = None if diff is None else abs(diff)
    return out


def unavailable(reason: str) -> dict:
    """The grid error of a run that has none, and why."""
    return {"available": False, "reason": reason}


def run_companion(sc: Scenario, duration_s: float | None, stop_event) -> dict:
    """Run the companion ``sc`` (in a pool worker) and return its summary; stops at its next
    record once ``stop_event`` (a manager event) is set, or once the process that started the
    worker is gone (a run killed outright leaves no one to set the event)."""
    import os

    from quiltroll import engine
    from quiltroll.pool import POOL_POLL_S, PolledStop

    parent, polled = os.getppid(), PolledStop(stop_event, POOL_POLL_S)

    def should_stop() -> bool:
        return os.getppid() != parent or polled()

    return engine.simulate(sc, duration_s=duration_s, should_stop=should_stop).summary


class Companion:
    """A run's companion on half the rows (:func:`companion`), started in a worker process of its
    own beside the run (``quiltroll run``); :meth:`result` waits for it and gives the run's grid
    error, :meth:`close` stops it."""

    def __init__(self, sc: Scenario, duration_s: float | None):
        from quiltroll.pool import CasePool

        self.sc, self.coarse = sc, companion(sc)
        self.pool = self.future = None
        if self.coarse is not None:
            self.pool = CasePool(1)
            self.event = self.pool.event()
            self.future = self.pool.submit(run_companion, self.coarse, duration_s, self.event)

    def close(self) -> None:
        """Stop the companion at its next record and its worker."""
        if self.future is not None:
            self.event.set()
            self.pool.shutdown()

    def result(self, summary: dict, stop) -> dict:
        """The grid error of the run of ``summary``, once the companion has ended (it is stopped
        and none is given if the run did not end as it should, or ``stop`` turns true)."""
        from concurrent.futures import TimeoutError as FutureTimeout

        if self.future is None:
            return unavailable(f"the run has fewer than {MIN_ROWS} rows")
        try:
            while True:
                if stop() or not summary.stable or summary.stop_reason == "interrupted":
                    self.event.set()
                try:
                    coarse = self.future.result(timeout=0.5)
                    break
                except FutureTimeout:
                    continue
        except Exception as exc:  # noqa: BLE001 -- the run's results stand; say why there is no error bar
            return unavailable(f"the companion run failed: {type(exc).__name__}: {exc}")
        finally:
            self.pool.shutdown()
        if not summary.stable or summary.stop_reason == "interrupted":
            return unavailable(f"the run ended {summary.stop_reason}")
        if not coarse.stable or coarse.stop_reason == "interrupted":
            return unavailable(f"the companion run on {self.coarse.n_rows} rows ended "
                                          f"{coarse.stop_reason}")
        return estimate(summary, coarse, self.sc.n_rows, self.coarse.n_rows)
