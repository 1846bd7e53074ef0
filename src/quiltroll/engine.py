"""A run of a scenario -> :class:`~quiltroll.result.Result`: the glue of :mod:`quiltroll.run`.

:class:`Run` owns a run's whole state: the stepper (MuJoCo model and data, drive, Python-side
forces, sleepers, controller, energy ledger), the layout's probe and its records, and the stop
conditions. :meth:`Run.advance` is the loop: it only steps, and at each record interval records,
checks the stop conditions and, if asked, writes a checkpoint. The summary is computed afterwards
from the records (:meth:`Run.result`). The drive is a position servo following the speed ramp
``theta_ref(t)`` (single layout), so ``actuator_force`` is the motor torque the roll-up needs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from quiltroll import roll_figures, roll_model, theory
from quiltroll.drive import RAMP_S
from quiltroll.model import Built, build
from quiltroll.provenance import versions
from quiltroll.result import Result
from quiltroll.run import stops
from quiltroll.run.ledger import EnergyLedger
from quiltroll.run.probes import probe_for
from quiltroll.run.stepper import Stepper
from quiltroll.run.summary import IN_STEP_DEG, roll_summary, summarize_double, summarize_release
from quiltroll.scenario import AUTO, Scenario
from quiltroll.summary import DoubleFigures, RunSummary

__all__ = ["EnergyLedger", "IN_STEP_DEG", "Run", "auto_duration_s", "simulate"]

RELEASED_M = stops.RELEASED_M


def auto_duration_s(sc: Scenario) -> float:
    """1.5x the theory's time to wind all but ``stop_margin_m`` of the quilt (Eq. 11) [s];
    twice that for a release (wind, then unwind)."""
    q = sc.quilt
    angle = theory.spiral_angle_rad(q.length_m - sc.numerics.stop_margin_m, sc.shaft.radius_m, q.thickness_m)
    one_way = 1.5 * (float(angle) / math.radians(sc.drive.speed_deg_s) + RAMP_S)
    return 2.0 * one_way if sc.drive.direction == "release" else one_way


class Run:
    """The state of one run of scenario ``sc`` (see :func:`simulate` for the arguments)."""

    def __init__(self, sc: Scenario, *, duration_s: float | None = None, energy: bool = False,
                 keep_states: bool | float = False, built: Built | None = None):
        wall0 = time.perf_counter()
        self.sc = sc
        b = built or build(sc, energy=energy)
        self.st = Stepper(sc, b, energy)
        self.probe = probe_for(self.st)
        self.phases = stops.RollPhases(sc.quilt.length_m - sc.numerics.stop_margin_m, sc.drive.direction == "release")
        self.set_duration(duration_s)
        dt = self.st.dt
        self.n_rec = max(1, int(round(sc.numerics.record_interval_s / dt)))
        self.n_state = (1 if keep_states is True else max(1, int(round(float(keep_states) / (self.n_rec * dt))))
                        if keep_states else 0)
        self.states: list[np.ndarray] = []
        self.state_rows: list[int] = []
        self.stop_reason = "duration"
        self.stable = True
        self.next_progress_s = 0.0
        self.wall_s = time.perf_counter() - wall0

    def set_duration(self, duration_s: float | None) -> None:
        """Simulated time [s] to run to (None: ``numerics.duration_s``, ``"auto"``: until wound)."""
        sc = self.sc
        if duration_s is None:
            duration_s = auto_duration_s(sc) if sc.numerics.duration_s == AUTO else float(sc.numerics.duration_s)
        self.duration_s = duration_s
        self.n_steps = int(round(duration_s / self.st.dt))

    @property
    def finished(self) -> bool:
        """True once a stop condition ended the run (not merely its duration or an interrupt)."""
        return self.stop_reason not in ("duration", "interrupted")

    def advance(self, progress: Callable[[float, float], None] | None = None,
                should_stop: Callable[[], bool] | None = None, checkpoint=None) -> None:
        """Step until a stop condition or ``n_steps``; ``checkpoint`` (a
        :class:`quiltroll.run.checkpoint.Checkpointer`) is offered the run after every record."""
        wall0 = time.perf_counter()
        st = self.st
        self.stop_reason = "duration"
        while st.steps < self.n_steps:
            st.step()
            bad = stops.went_bad(st.d)
            if st.steps % self.n_rec and st.steps != self.n_steps and not bad:
                continue
            if checkpoint is not None and st.steps % self.n_rec and not bad:
                # the last step, off the record grid: a resumed run goes on from before this
                # record, as if it had never been taken (the same records as one long run)
                checkpoint.save(self, off_grid=True)
            reason = self._record(progress, should_stop)
            if reason is not None:
                self.stop_reason = reason
                break
            if checkpoint is not None:
                self.wall_s += time.perf_counter() - wall0
                wall0 = time.perf_counter()
                checkpoint.offer(self)
        if progress is not None:
            progress(min(st.d.time, self.duration_s), self.duration_s)
        self.wall_s += time.perf_counter() - wall0

    def _record(self, progress, should_stop) -> str | None:
        """Record the state (unless it went bad) and check the stop conditions; the stop reason."""
        st, d = self.st, self.st.d
        reason = stops.bad_state(d)
        if reason is not None:
            self.stable = False
            return reason
        rec = self.probe.record(st, self.phases.phase, st.take_torque())
        last = len(self.probe.rows["t_s"]) - 1
        if self.n_state and last % self.n_state == 0:
            self.states.append(d.qpos.copy())
            self.state_rows.append(last)
        if progress is not None and d.time >= self.next_progress_s:
            progress(d.time, self.duration_s)
            self.next_progress_s = d.time + 0.5
        if should_stop is not None and should_stop():  # SIGINT / SIGTERM: keep this record, stop
            return "interrupted"
        reason = stops.too_deep(rec["pen"], self.sc.max_penetration_m, d.time)
        if reason is not None:
            self.stable = False
            return reason
        return self.phases.check(rec["rolled"], d.time, st.prog)

    def result(self) -> Result:
        """The channels, and the summary computed from them and from the run's own figures."""
        st, sc, d = self.st, self.sc, self.st.d
        rows = self.probe.rows
        last = len(rows["t_s"]) - 1
        states, state_rows = list(self.states), list(self.state_rows)
        if self.n_state and last >= 0 and state_rows[-1] != last and rows["t_s"][last] == d.time:
            states.append(d.qpos.copy())  # always keep the final state
            state_rows.append(last)
        channels = theory.with_bending({k: np.asarray(v, dtype=float) for k, v in rows.items()}, sc)
        channels = roll_model.on_records(channels, sc)
        summary = RunSummary(**roll_summary(channels, sc.numerics.record_interval_s), **self._run_figures(channels))
        try:  # the second method must not cost a finished run its results
            summary.roll_model = roll_figures.compared(roll_model.figures(sc), summary)
        except Exception as exc:  # noqa: BLE001 -- reported, the run's own figures kept
            summary.roll_model = None
            summary.warnings.append(f"the semi-analytic roll failed ({type(exc).__name__}: {exc})")
        if sc.drive.direction == "release":
            summary.release = summarize_release(channels)
        if st.double and len(channels["t_s"]):
            sh = sc.shaft
            summary.double = dbl = DoubleFigures(**summarize_double(channels, sh.yield_strength_Pa))
            if dbl.min_safety_factor < sh.min_safety_factor:
                summary.warnings.append(
                    f"shaft safety factor {dbl.min_safety_factor:.2f} at t = {dbl.t_at_min_safety_s:.1f} s "
                    f"is below shaft.min_safety_factor = {sh.min_safety_factor}")
        if st.ledger is not None:
            led = st.ledger
            led.bushing_elastic_J = st.bush.energy_J
            led.potential_J, led.kinetic_J = float(d.energy[0]), float(d.energy[1])
            led.motor_J = st.work_J
            summary.energy = led.as_dict()
        out_states = ({"qpos": np.array(states), "record": np.array(state_rows, dtype=int),
                       "t_s": channels["t_s"][state_rows]} if self.n_state else {})
        return Result(channels=channels, summary=summary, scenario_toml=sc.dumps(), states=out_states)

    def _run_figures(self, channels: dict[str, np.ndarray]) -> dict:
        st, sc, b, d = self.st, self.sc, self.st.b, self.st.d
        dt, felt, laid, q = st.dt, st.felt, st.laid, sc.quilt
        figures = {
            "sim_s": float(d.time),
            "wall_s": self.wall_s,
            "dt_s": dt,
            "dt_limits_s": b.dt_limits_s,
            "steps": int(round(d.time / dt)),
            "stable": self.stable,
            "stop_reason": self.stop_reason,
            "layout": sc.machine.layout,
            "fragments": int(sc.n_rows * q.n_columns),
            "bushings": len(st.bush),
            "bushing_stiffness": st.bush.stiffness_summary(),
            "felt_contacts": ({"compression_modulus_Pa": q.compression_modulus_Pa, "points_per_step":
                               felt.points / max(1, int(round(d.time / dt))),
                               "capped_fraction": felt.capped / felt.points if felt.points else 0.0}
                              if felt is not None else None),
            "mean_contacts": float(channels["contacts"].mean()) if len(channels["contacts"]) else 0.0,
            "final_rolled_length_m": float(channels["rolled_length_m"][-1]) if len(channels["t_s"]) else 0.0,
            "motor_work_J": st.work_J,
            "warnings": list(b.warnings),
            "versions": versions(),
            "sleep": ({"ahead_m": st.ahead_m, "asleep_at_start": laid.n_at_start, "asleep_at_end": laid.n_asleep,
                       "max_creep_m": laid.max_creep_m}
                      if laid is not None else {"ahead_m": 0.0}),
            "core": st.core.summary() if st.core is not None else None,
        }
        figures["wall_s_per_sim_s"] = figures["wall_s"] / figures["sim_s"] if figures["sim_s"] > 0 else None
        return figures


def simulate(sc: Scenario, *, duration_s: float | None = None,
             progress: Callable[[float, float], None] | None = None,
             should_stop: Callable[[], bool] | None = None,
             energy: bool = False, keep_states: bool | float = False, built: Built | None = None,
             checkpoint=None) -> Result:
    """Run the roll-up (or roll-up and release) of scenario ``sc`` and return its :class:`Result`.

    ``duration_s`` overrides ``numerics.duration_s``; ``progress(t_s, duration_s)`` is called
    about every simulated half second; ``energy`` fills ``summary.energy`` with the energy
    ledger; ``keep_states`` stores ``qpos`` in ``result.states`` (``t_s``, ``qpos``, ``record``: the
    row of the channels it belongs to), at every record if ``True`` or about every
    ``keep_states`` seconds if a number (for replay and rendering); ``checkpoint`` a
    :class:`quiltroll.run.checkpoint.Checkpointer` that saves the run as it goes.
    A run stops when the quilt is wound (``stop_reason = "wound"``; with ``direction =
    "release"`` the drive then reverses and the run stops when it is unwound, ``"released"``),
    at the duration (``"duration"``), on divergence (``"diverged: ..."``, ``stable = false``), or
    at the first record after ``should_stop()`` turns true (``"interrupted"``, e.g. a
    :class:`quiltroll.interrupt.StopRequest`), keeping what was recorded up to then.
    """
    run = Run(sc, duration_s=duration_s, energy=energy, keep_states=keep_states, built=built)
    run.advance(progress, should_stop, checkpoint)
    if checkpoint is not None:
        checkpoint.final(run)
    return run.result()
