"""The tight-roll core: wound layers covered by the next turns become part of the roll body.

A wound layer under the roll's outer turn no longer moves relative to the shaft, but left awake
it keeps every contact with the shaft and the layers around it: on a full-scale roll most of the
contacts and most of the solver's rows. Once a row of fragments lies ``numerics.core_turns``
turns under the roll's surface (its edge nearer the ridge more than that many turns of the roll,
``2 pi r`` each with Eq. 9's radius ``r`` at the rolled length, inside the rolled length), the
engine makes it part of the core:

- its hinge to the row below is held at its angle by a joint equality (``core_lock_rRR_cCC``,
  one constraint row, built inactive and switched on here): the core rows and the clamped rows
  under them, which the clamp welds to the shaft, form one rigid body turning with the shaft; the
  hinge between the core and the free outer turn stays free. (A lock damping, as the sleeping
  laid quilt's, diverged at once: the constraint solver takes a damped dof as free, and in the
  loop that the clamp's welds close through the core the corrections it asked for grew each step.)
- its geoms touch only the awake fragments of their own column (the outer turn lies on them), not
  the shaft, the roof or each other.

Rows join the core in order from the quilt's end (the rolled length only grows while winding), so
the core is always the rows below one boundary. Once the drive has reversed (a release) rows
leave it again, from the outside in, when they come within ``core_turns`` +
:data:`RELEASE_MARGIN_TURNS` of the surface, with their hinge locks switched off and collision bits
restored (their hinges were locked, so they wake at rest relative to the roll).

The core needs the clamp (``quilt.clamp_length_m > 0``): through the paper's spherical tie alone a
rigid core could turn about the tie, so without a clamp there is none. Measured against the
all-awake model on the same grid in docs/numerics.md (it fails a 2 % bar, hence off by default);
tests/test_quilt_model.py checks that it holds its rows and empties in a release.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from quiltroll import theory
from quiltroll.grid import column_lengths_m
from quiltroll.model import Built
from quiltroll.model.quilt import clamped_rows
from quiltroll.scenario import Scenario

RELEASE_MARGIN_TURNS = 0.5
"""In a release a core row wakes this many turns before it would have joined the core (its
surface is then still ``core_turns`` under the outer turn)."""


class RollCore:
    """Makes the covered rows of ``built`` part of the roll in ``model`` (a copy the run owns).

    ``n_core`` (columns,) the rows in each column's core now; ``max_core`` the most at once over the run.
    """

    def __init__(self, built: Built, model: mujoco.MjModel, data: mujoco.MjData, sc: Scenario, turns: float):
        self.model, self.data, self.turns = model, data, turns
        lengths = column_lengths_m(sc)
        nr, nc = lengths.shape
        # from the quilt's end to each row's edge nearer the ridge [m]
        self.s_far = np.cumsum(lengths[::-1], axis=0)[::-1]
        self.first_clamped = np.array([nr - clamped_rows(lengths[:, c], sc.quilt.clamp_length_m) for c in range(nc)])
        self.u_end0 = built.u_end0_m
        q = sc.quilt
        self.x_c = np.array(q.column_centres_m)
        self.r0, self.h = sc.shaft.radius_m, q.thickness_m
        body = built.frag_body
        self.geoms = [[np.flatnonzero(model.geom_bodyid == body[r, c]) for c in range(nc)] for r in range(nr)]
        # the collision bits as built: the run's model may already have put the laid quilt to sleep
        # (bits 0), and a row that slept at the start joins the core later, awake (with the bits
        # read here, until 25 December 2026, it joined colliding with nothing: the outer turns sank
        # through it and the roll's radius fell from 75 to 60 mm while it wound)
        built_m = built.model
        self.bits = [[(built_m.geom_contype[g].copy(), built_m.geom_conaffinity[g].copy()) for g in row]
                     for row in self.geoms]
        # each hinge's lock: (equality id, qpos address of the hinge) by (row, column); row 0 hangs
        # from the ridge's ball joint and has none
        self.lock = [[None] * nc] + [[(model.equality(f"core_lock_r{r:02d}_c{c:02d}").id,
                                      int(model.jnt_qposadr[model.joint(f"hinge_r{r:02d}_c{c:02d}").id]))
                                     for c in range(nc)] for r in range(1, nr)]
        # the first core row of each column (rows at and below it are the core): none yet
        self.boundary = self.first_clamped.copy()
        self.max_core = 0
        self.n_join = 0
        self.n_leave = 0

    @property
    def n_core(self) -> np.ndarray:
        return self.first_clamped - self.boundary

    def _set(self, r: int, c: int, core: bool) -> None:
        """Row ``r`` of column ``c`` into the core or out of it: its collision bits and the lock of
        its hinge to the row below (``r + 1``'s hinge, which joins it to ``r``)."""
        m = self.model
        g = self.geoms[r][c]
        contype, conaffinity = self.bits[r][c]
        m.geom_contype[g] = 0 if core else contype
        # the core touches the awake fragments of its column only: their contype is the column's bit
        m.geom_conaffinity[g] = contype if core else conaffinity
        eq, qadr = self.lock[r + 1][c]
        if core:
            # held where it is: MuJoCo's joint equality holds q - q0 (q0 the reference qpos0)
            m.eq_data[eq, :5] = [self.data.qpos[qadr] - m.qpos0[qadr], 0.0, 0.0, 0.0, 0.0]
        self.data.eq_active[eq] = core

    def rolled_m(self, u_ends: dict[str, float], x_ends: dict[str, float]) -> np.ndarray:
        """Rolled length [m] at each column: the roll's travel up the roof, between its ends."""
        if len(u_ends) == 1:
            return np.full(len(self.x_c), self.u_end0 - next(iter(u_ends.values())))
        (xl, ul), (xr, ur) = sorted((x_ends[k], u_ends[k]) for k in u_ends)
        return self.u_end0 - (ul + (self.x_c - xl) / (xr - xl) * (ur - ul))

    def update(self, rolled_m: np.ndarray, release: bool) -> bool:
        """Rows into the core where ``rolled_m`` (per column) has covered them by ``turns`` turns or,
        in a release, out of it within ``turns`` + :data:`RELEASE_MARGIN_TURNS`; True if any changed."""
        changed = False
        for c, rolled in enumerate(rolled_m):
            turn = 2.0 * math.pi * float(theory.spiral_radius_m(max(rolled, 0.0), self.r0, self.h))
            if not release:
                depth = rolled - self.turns * turn
                while self.boundary[c] > 1 and self.s_far[self.boundary[c] - 1, c] < depth:
                    self.boundary[c] -= 1
                    self._set(self.boundary[c], c, True)
                    self.n_join += 1
                    changed = True
            else:
                depth = rolled - (self.turns + RELEASE_MARGIN_TURNS) * turn
                while self.boundary[c] < self.first_clamped[c] and self.s_far[self.boundary[c], c] >= depth:
                    self._set(self.boundary[c], c, False)
                    self.boundary[c] += 1
                    self.n_leave += 1
                    changed = True
        self.max_core = max(self.max_core, int(self.n_core.max()))
        return changed

    def summary(self) -> dict:
        return {"turns": self.turns, "rows_at_end": self.n_core.tolist(), "most_rows": self.max_core,
                "joined": self.n_join, "left": self.n_leave}
