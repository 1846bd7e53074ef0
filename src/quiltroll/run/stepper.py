"""The stepper: one MuJoCo step with the drive's command and the Python-side forces, nothing else.

Each step: the drive command (position servo of the single layout, speed commands with the
synchronisation correction of the double layout), ``mj_step1`` (positions, velocities), the felt
contacts' spring rates and the lateral bushing wrenches in numpy written to ``xfrc_applied``,
``mj_step2`` (forces, constraint solve, integration), and every
:data:`quiltroll.sleeping.CHECK_PERIOD_S` the sleepers' check (waking those the roll has come
near, and in a release putting the quilt laid back behind it to sleep again) and the roll core's
(:mod:`quiltroll.roll_core`, when ``numerics.core_turns`` > 0), on a cadence of its own, not the
record's. It accumulates the drive torque over the
record interval, the drive's work and, with an energy ledger, the energy booked per step.
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np

from quiltroll.drive import SpeedProgramme
from quiltroll.felt_contact import FeltContacts
from quiltroll.machine import SyncController
from quiltroll.model import Built
from quiltroll.run.ledger import EnergyLedger
from quiltroll.scenario import Scenario
from quiltroll.model.quilt import core_turns
from quiltroll.roll_core import RollCore
from quiltroll.sleeping import CHECK_PERIOD_S, LaidQuilt, sleep_ahead_m


class Stepper:
    """The model and data a run owns, the drive and the Python-side forces of scenario ``sc``."""

    def __init__(self, sc: Scenario, b: Built, energy: bool):
        self.sc, self.b = sc, b
        ahead_m = sleep_ahead_m(sc)
        energy_off = energy and not b.model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_ENERGY
        # the laid quilt's sleep changes model fields, and a model built without energies gets
        # them: on a copy the run owns
        m = copy.copy(b.model) if ahead_m > 0 or energy_off or core_turns(sc) > 0 else b.model
        if energy_off:
            m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
        self.m, self.d = m, mujoco.MjData(m)
        self.dt = m.opt.timestep
        self.double = sc.machine.layout == "double"
        self.prog = SpeedProgramme(math.radians(sc.drive.speed_deg_s))
        self.n_ctl = max(1, int(round(sc.control.period_s / self.dt)))
        self.bush = b.bushings
        self.has_bush = len(self.bush) > 0
        q = sc.quilt
        self.felt = (FeltContacts(*b.felt_compliance, q.compression_exponent, self.dt, sc.contact.dampratio)
                     if b.felt_compliance is not None else None)
        self.sides = list(b.drives)
        self.acts = np.array([b.drives[k][0] for k in self.sides])
        self.signs = np.array([b.drives[k][1] for k in self.sides])
        self.mismatch = (np.array([1 + 0.5 * sc.drive.speed_mismatch, 1 - 0.5 * sc.drive.speed_mismatch])
                         if self.double else np.ones(1))
        self.sync = SyncController(sc.control.kp_per_m, sc.control.ki_per_m_s, sc.control.max_correction,
                                   math.radians(sc.control.max_twist_deg))
        # the twist the correction's limit reads: the sum of the tube's junction twists
        self.twist_qadr = b.twist_qposadr()
        self.correction = 0.0
        self.ledger = EnergyLedger() if energy else None
        self._jv = np.zeros(0)
        if energy:
            mujoco.mj_forward(m, self.d)
            self.ledger.potential0_J, self.ledger.kinetic0_J = float(self.d.energy[0]), float(self.d.energy[1])
        self.laid = None
        if ahead_m > 0:
            self.laid = LaidQuilt(b, m, self.d, ahead_m)
            self.laid.start(min(self.end_position(k)[1] for k in b.ends))
            self.d.xfrc_applied[:] = self.laid.support
        self.ahead_m = ahead_m
        turns = core_turns(sc)
        self.core = RollCore(b, m, self.d, sc, turns) if turns > 0 else None
        self._x_ends = {"mid": 0.0, "left": -0.5 * sc.greenhouse.length_m, "right": 0.5 * sc.greenhouse.length_m}
        self.n_check = max(1, int(round(CHECK_PERIOD_S / self.dt)))
        self.steps = 0
        self.torque_acc = np.zeros(len(self.sides))
        self.n_acc = 0
        self.work_J = 0.0
        self.tau = np.zeros(len(self.sides))
        self.omega = np.zeros(len(self.sides))

    def end_position(self, side: str):
        """Position (y, z), arc position u [m], slope [rad] and roof distance of a shaft end."""
        yz = self.b.end_yz(self.d, side)
        u, _, slope, dist = self.b.profile.touch(yz)
        return yz, u, slope, dist

    def step(self) -> None:
        """One time step."""
        m, d, dt, sc = self.m, self.d, self.dt, self.sc
        self.steps += 1
        t_next = d.time + dt
        if self.double:
            if sc.control.enabled and d.time >= sc.control.start_s and (self.steps - 1) % self.n_ctl == 0:
                _, u_l, _, _ = self.end_position("left")
                _, u_r, _, _ = self.end_position("right")
                twist = -float(d.qpos[self.twist_qadr].sum())  # as the probe's twist_deg
                self.correction = self.sync.update(u_r - u_l, self.n_ctl * dt, twist)
            cmd = (self.prog.omega(t_next) * self.mismatch
                   * np.array([1 - 0.5 * self.correction, 1 + 0.5 * self.correction]))
            d.ctrl[self.acts] = self.signs * cmd
        else:
            d.ctrl[self.acts[0]] = self.signs[0] * self.prog.angle(t_next)
        mujoco.mj_step1(m, d)
        if self.felt is not None:
            self.felt.apply(m, d)
        xfrc = d.xfrc_applied
        if self.has_bush:
            self.bush.add_to(xfrc, d.xmat, d.xipos, d.cvel, d.subtree_com)
        mujoco.mj_step2(m, d)
        if self.has_bush:  # back to the sleepers' carried weight (or nothing) for the next step
            xfrc[:] = 0.0 if self.laid is None else self.laid.support
        self.tau = self.signs * d.actuator_force[self.acts]
        self.omega = self.signs * d.actuator_velocity[self.acts]
        self.torque_acc += self.tau
        self.n_acc += 1
        self.work_J += float(self.tau @ self.omega) * dt
        if self.ledger is not None:
            # live dof damping: the sleeping fragments' lock damping included
            self._jv = self.ledger.book_step(m, d, m.dof_damping, self.bush.power_W, dt, self._jv)
        if self.steps % self.n_check == 0 and (self.laid is not None or self.core is not None):
            u_ends = {k: self.end_position(k)[1] for k in self.b.ends}
            if self.laid is not None:
                self.wake_near(min(u_ends.values()))
            if self.core is not None:
                self.core.update(self.core.rolled_m(u_ends, self._x_ends), release=self.prog.t_rev is not None)

    def take_torque(self) -> np.ndarray:
        """Each side's drive torque [N m] averaged since the last call."""
        side_tq = self.torque_acc / self.n_acc
        self.torque_acc[:] = 0.0
        self.n_acc = 0
        return side_tq

    def wake_near(self, u_roll_m: float) -> None:
        """Wake the sleepers the roll (at ``u_roll_m``, its end farthest up the roof) has come near
        and, in a release (the drive reversed), put the quilt laid back far behind it to sleep."""
        if self.laid is not None:
            self.laid.track_creep()
            if self.laid.update(u_roll_m, release=self.prog.t_rev is not None):
                self.d.xfrc_applied[:] = self.laid.support
