"""Stop conditions of a run, each a small check on the state or on the latest record.

A run stops when the state went bad (before recording it), then, after each record, when it was
asked to (SIGINT / SIGTERM), when a contact is deeper than ``numerics.max_penetration_m``, or when
the roll-up (and release) is complete. Each check returns the stop reason, or None.
"""

from __future__ import annotations

import mujoco
import numpy as np

RELEASED_M = 0.05
"""A release stops when less than this much quilt [m] is left on the roll."""

_BAD_STATE = {mujoco.mjtWarning.mjWARN_BADQPOS: "position", mujoco.mjtWarning.mjWARN_BADQVEL: "velocity",
              mujoco.mjtWarning.mjWARN_BADQACC: "acceleration"}


def went_bad(d: mujoco.MjData) -> bool:
    """True once MuJoCo flagged a bad acceleration, velocity or position: cheap enough for every
    step, so that a diverging run stops at the step it diverged, before the next step's collision
    detection meets non-finite positions (which can crash MuJoCo's colliders)."""
    return any(d.warning[w].number for w in _BAD_STATE)


def bad_state(d: mujoco.MjData) -> str | None:
    """``"diverged: bad ..."`` if MuJoCo flagged a bad position, velocity or acceleration (its
    auto-reset is off, so the state is the diverged one) or a position is not finite."""
    bad = [what for w, what in _BAD_STATE.items() if d.warning[w].number > 0]
    if bad or not np.all(np.isfinite(d.qpos)):
        return f"diverged: bad {' and '.join(bad or ['position'])} at t = {d.time:.3f} s"
    return None


def too_deep(pen_m: float, max_pen_m: float, t_s: float) -> str | None:
    """``"diverged: penetration ..."`` if the deepest contact exceeds ``max_pen_m``."""
    if pen_m > max_pen_m:
        return f"diverged: penetration {pen_m * 1e3:.1f} mm > numerics.max_penetration_m at t = {t_s:.3f} s"
    return None


class RollPhases:
    """Roll-up, then (``release``) the drive reversed: ``phase`` 0 while rolling up, 1 after.

    :meth:`check` returns ``"wound"`` when ``wound_at_m`` of quilt is rolled (a roll-up), or
    reverses the drive there (a release) and returns ``"released"`` once less than
    :data:`RELEASED_M` is left on the roll."""

    def __init__(self, wound_at_m: float, release: bool):
        self.wound_at_m = wound_at_m
        self.release = release
        self.phase = 0

    def check(self, rolled_m: float, t_s: float, prog) -> str | None:
        if self.phase == 0 and rolled_m >= self.wound_at_m:
            if not self.release:
                return "wound"
            self.phase = 1
            prog.reverse(t_s)
        elif self.phase == 1 and rolled_m <= RELEASED_M:
            return "released"
        return None
