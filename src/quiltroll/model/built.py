"""What the model builder hands the engine: :class:`Built`."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from quiltroll.bushing import BushingSet
from quiltroll.geometry import RoofProfile

@dataclass
class Built:
    """A compiled model and what the engine needs to run it.

    ``frag_body`` (rows, columns) body ids; ``bushings`` the lateral bushings;
    ``dt_s`` the time step used and ``dt_limits_s`` the stability limit of each element
    considered; ``shaft_center0`` initial shaft centre ``(y, z)`` [m]; ``u_end0_m`` arc position
    of the quilt's lower end. ``ends`` maps "left"/"right" (single layout: "mid") to where that
    shaft end's position is read: ``("qpos", (iy, iz))`` offsets from ``shaft_center0`` or
    ``("site", id)``; ``drives`` maps each side to ``(actuator id, sign)``, the sign converting
    the actuator force and velocity to winding-positive; ``twist_dofs``, ``bend_dofs`` (pairs y, z) the compliant shaft's junction
    dofs (double layout); ``felt_compliance`` each fragment face's compliance and depth (ngeom,)
    for :class:`quiltroll.felt_contact.FeltContacts` (None: MuJoCo's contacts).
    """

    model: mujoco.MjModel
    spec: mujoco.MjSpec
    profile: RoofProfile
    frag_body: np.ndarray
    bushings: BushingSet
    dt_s: float
    dt_limits_s: dict[str, float]
    shaft_center0: np.ndarray
    u_end0_m: float
    warnings: list[str]
    ends: dict[str, tuple[str, object]]
    drives: dict[str, tuple[int, float]]
    twist_dofs: list[int]
    bend_dofs: list[tuple[int, int]]
    felt_compliance: tuple[np.ndarray, np.ndarray] | None = None

    def __getstate__(self) -> dict:
        """Pickled without its MjSpec (not picklable; a run never needs it): checkpoints."""
        return self.__dict__ | {"spec": None}

    def twist_qposadr(self) -> np.ndarray:
        """``qpos`` addresses of the shaft's junction twists (empty in the single layout): minus their
        sum is the tube's twist, the right end's winding angle less the left's."""
        m = self.model
        return m.jnt_qposadr[m.dof_jntid[np.array(self.twist_dofs, dtype=int)]]

    def end_yz(self, data: mujoco.MjData, side: str) -> np.ndarray:
        """Position (y, z) [m] of a shaft end ("left"/"right"; "mid" in the single layout)."""
        kind, ref = self.ends[side]
        return data.qpos[list(ref)] + self.shaft_center0 if kind == "qpos" else data.site_xpos[ref, 1:].copy()

    def center_yz(self, data: mujoco.MjData) -> np.ndarray:
        """Shaft centre (y, z) [m]: the mean of its ends."""
        return np.mean([self.end_yz(data, side) for side in self.ends], axis=0)
