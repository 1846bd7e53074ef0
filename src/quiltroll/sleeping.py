"""The laid quilt far ahead of the roll sleeps: held still, without contacts, until the roll nears.

During a roll-up most fragments lie still on the roof between the ridge and the roll, held by
static friction, and they carry most of the contacts (two to four each, of four constraint rows
each): the constraint solver's cost. MuJoCo's own sleeping cannot take them out, since every
column is one island with the shaft through its tie. So the engine puts them to sleep itself
(``numerics.sleep_ahead_m``): a fragment whose arc position ``u`` is more than ``ahead_m`` up
the roof from the roll's contact sleeps. A sleeping fragment

- has no contacts (its geom's collision bits are cleared),
- carries its own weight: a force ``m g`` up at its centre of mass (what the roof does), and
- is held still by a lock damping ``LOCK_DAMPING_NMS_RAD`` on its joint's dofs: no
  constraint rows, and implicit in ``implicitfast`` (stable at any step).

The damping acts after the constraint solve (``implicitfast`` integrates it implicitly), so the
solver still treats the sleeping fragments as mobile when it computes the contact forces of the
awake fragments that hang from them, and the laid quilt keeps the give it has when awake. A
lock that the solver sees (a large armature) made the anchor rigid: on the default 3D model
the torque chattered (window maxima 10-40 % above the awake model's) and contacts went 9 mm
deep (2.6 mm awake). With the damping lock, over the first 40 s: peak +0.5 %, mean +0.1 %,
1 s-averaged torque within 0.15 N m, deepest contact 1.0 mm (bench/NOTES.md).

Fragments go to sleep at the start (1 mm above the roof, where the quilt is laid), and wake as
soon as the roll comes within ``ahead_m`` (the roll's own radius is well inside it), with their
bits, weight and joint damping restored; the stepper checks every :data:`CHECK_PERIOD_S`. Once
the drive has reversed (a release), the same distance mirrored puts the quilt laid back behind
the roll to sleep again: a fragment whose centre lies more than ``ahead_m`` (plus
:data:`RESLEEP_MARGIN` of it) up the roof from the roll's contact sleeps where it lies (until
issue 24 a release never did, and the whole quilt stayed awake while it unwound). By then it has
lain still for the ``ahead_m / (omega r)`` the roll took to move that far (over ``2 / omega``,
7 s at 16.8 deg/s).

The lock creeps under the torque on it, which grows with the quilt: on the 60 m template (a
reduced column 60 m wide) the tension that the laid quilt passes to the sleepers, ridge-wards,
straightens their chain, which sinks into the convex roof (no contacts: nothing pushes back).
Measured in its dry roll-up and release: 3.1 mm in the roll-up, 12 mm by the end of the release,
half-way down the roof; the release's torques stay within 0.3 % of the awake release's
(bench/NOTES.md).
"""

from __future__ import annotations

import mujoco
import numpy as np

from quiltroll.model import Built
from quiltroll.scenario import AUTO, Scenario
from quiltroll import theory

LOCK_DAMPING_NMS_RAD = 1.0e9
"""Damping [N m s/rad] of a sleeping fragment's dofs: under the ~0.01-10 N m that the quilt's
tension puts on the sleeping joints it creeps at most 1e-8 rad/s (measured: 1 um over 4 s)."""

CHECK_PERIOD_S = 0.01
"""Simulated time [s] between two checks of the sleepers (waking those the roll has come near):
the stepper's own cadence, a whole number of steps (at least one), independent of
``numerics.record_interval_s`` (until issue 24 the probe woke them at each record, so an output
setting changed the trajectory; the templates' 0.5 s records woke them every 0.5 s). 10 ms is the
default record interval, the cadence the roll-up's sleeping was measured with, so a default run
is unchanged bit for bit. Safe: the roll reaches its radius ``r`` up the roof from its contact,
and ``ahead_m`` (``"auto"``) is at least ``2 r + 2`` rows, a margin of more than ``r``; between two
checks the contact moves ``omega r CHECK_PERIOD_S``, 0.3 % of ``r`` at 16.8 deg/s (0.0029 rad),
6 % at the largest allowed speed, 360 deg/s."""

RESLEEP_MARGIN = 0.1
"""In a release a fragment sleeps again this fraction of ``ahead_m`` farther from the roll than
where it would wake: a roll that moves back a little (its contact is not monotonic as it steps
off a layer's end) does not wake and re-sleep the same fragment over and over."""

WAKE_ROWS = 2
"""Fragment lengths added to twice the roll's final radius for ``sleep_ahead_m = "auto"``."""


def sleep_ahead_m(sc: Scenario) -> float:
    """Distance [m] up the roof from the roll's contact beyond which laid fragments sleep (0: never).

    ``"auto"``: twice the theory's radius of the finished roll (Eq. 13) plus ``WAKE_ROWS``
    fragment lengths, so every fragment the roll can touch is awake; 0 (never) for the double
    layout. There the start-up (each motor's reflected rotor inertia, 62.5 kg m^2 by default,
    brought to speed within the ramp) presses the roll into the roof, and a sleeping laid quilt
    gives less: with frames of 2 kg the deepest contact was 9.8 mm asleep against 3.4 mm
    awake, and 1 kg frames diverged (6.6 mm awake; 4 kg, the default: 3.8 against 3.4 mm). Set a distance to
    sleep it anyway.
    """
    value = sc.numerics.sleep_ahead_m
    if value != AUTO:
        return float(value)
    if sc.machine.layout == "double":
        return 0.0
    q = sc.quilt
    r_end = float(theory.spiral_radius_m(q.length_m, sc.shaft.radius_m, q.thickness_m))
    return 2.0 * r_end + WAKE_ROWS * float(sc.row_lengths_m.max())


class LaidQuilt:
    """Puts the laid fragments of ``built`` to sleep in ``model`` (a copy the run owns) and wakes them.

    ``support`` (nbody, 6) is the wrench the engine adds to ``xfrc_applied`` every step (the
    weight of the sleeping fragments, carried). ``n_resleep`` counts the fragments a release put
    back to sleep, ``max_resleep_speed`` the fastest joint speed [rad/s or m/s] it stopped.
    """

    def __init__(self, built: Built, model: mujoco.MjModel, data: mujoco.MjData, ahead_m: float):
        self.model = model
        self.ahead_m = ahead_m
        self.profile = built.profile
        mujoco.mj_kinematics(model, data)
        bodies = built.frag_body.reshape(-1)
        self.body = bodies
        self.u_m, _ = built.profile.project(data.xipos[bodies, 1:])
        self.geoms = [np.flatnonzero(model.geom_bodyid == b) for b in bodies]
        self.dofs = [np.arange(model.body_dofadr[b], model.body_dofadr[b] + model.body_dofnum[b]) for b in bodies]
        self.bits = [(model.geom_contype[g].copy(), model.geom_conaffinity[g].copy()) for g in self.geoms]
        self.damping = [model.dof_damping[k].copy() for k in self.dofs]
        self.data = data
        self.weight = -np.asarray(model.opt.gravity) * model.body_mass[bodies, None]
        self.support = np.zeros((model.nbody, 6))
        self.asleep = np.zeros(len(bodies), dtype=bool)
        self.n_at_start = 0
        self.n_resleep = 0
        self.max_resleep_speed = 0.0
        self.xipos0 = data.xipos[bodies].copy()
        self.max_creep_m = 0.0

    def _set(self, k: int, asleep: bool) -> None:
        """Put fragment ``k`` to sleep or wake it: collision bits, joint damping, carried weight."""
        m, g, dofs = self.model, self.geoms[k], self.dofs[k]
        m.geom_contype[g] = 0 if asleep else self.bits[k][0]
        m.geom_conaffinity[g] = 0 if asleep else self.bits[k][1]
        m.dof_damping[dofs] = LOCK_DAMPING_NMS_RAD if asleep else self.damping[k]
        self.support[self.body[k], :3] = self.weight[k] if asleep else 0.0
        self.asleep[k] = asleep

    def start(self, u_roll_m: float) -> None:
        """Put every fragment farther than ``ahead_m`` up the roof from ``u_roll_m`` to sleep."""
        for k in np.flatnonzero(self.u_m < u_roll_m - self.ahead_m):
            self._set(k, True)
            self.data.qvel[self.dofs[k]] = 0.0
        self.n_at_start = self.n_asleep
        self.xipos0 = self.data.xipos[self.body].copy()

    def update(self, u_roll_m: float, release: bool = False) -> bool:
        """Wake the sleepers the roll (at ``u_roll_m``, the end farthest up) has come near and,
        once the drive has reversed (``release``), put to sleep the fragments laid back far
        enough behind it; True if any changed."""
        wake = np.flatnonzero(self.asleep & (self.u_m >= u_roll_m - self.ahead_m))
        for k in wake:
            self._set(k, False)
        changed = len(wake) > 0
        if release:
            # candidates: the awake fragments whose last known place (where they slept, or the
            # start) is beyond the wake distance; where each lies now decides (a projection on the
            # roof costs 57 us a fragment on the templates' 4000 segments, 1.6 ms a step for all)
            awake = np.flatnonzero(~self.asleep & (self.u_m < u_roll_m - self.ahead_m))
            if len(awake):
                xipos = self.data.xipos[self.body[awake]]
                u_now, _ = self.profile.project(xipos[:, 1:])
                far = u_now < u_roll_m - (1.0 + RESLEEP_MARGIN) * self.ahead_m
                for k, u, x in zip(awake[far], u_now[far], xipos[far]):
                    self._set(k, True)
                    # held still, as at the start: without it the 2 m quilt's release diverged
                    # (a bad acceleration at the ridge joint) as its second fragment re-slept;
                    # the joints it stops move little (measured: at most 1.5e-5 rad/s on the
                    # 2 m quilt, 0.31 rad/s on the 60 m template, 1.5 cm/s at the end of a 5 cm
                    # fragment lying on the roof; what moves them there was not looked into)
                    dofs = self.dofs[k]
                    self.max_resleep_speed = max(self.max_resleep_speed, float(np.abs(self.data.qvel[dofs]).max()))
                    self.data.qvel[dofs] = 0.0
                    self.u_m[k] = u  # where it sleeps now: the wake test reads it
                    self.xipos0[k] = x  # and its creep is measured from here
                self.n_resleep += int(far.sum())
                changed = changed or bool(far.any())
        return changed

    def track_creep(self) -> None:
        """Update :attr:`max_creep_m`, the largest drift [m] of a sleeping fragment's centre of mass
        from where it went to sleep (the lock's error)."""
        k = self.asleep
        if k.any():
            drift = self.data.xipos[self.body[k]] - self.xipos0[k]
            self.max_creep_m = max(self.max_creep_m, float(np.sqrt((drift * drift).sum(axis=1).max())))

    @property
    def n_asleep(self) -> int:
        return int(self.asleep.sum())

