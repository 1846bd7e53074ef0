"""Energy bookkeeping of a run (``simulate(..., energy=True)``)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass
class EnergyLedger:
    """Energy bookkeeping [J] of a run.

    ``motor_J`` work of the drive; ``constraint_J`` work of contact and equality forces (negative:
    dissipated by friction and soft contacts); ``hinge_damping_J``, ``bushing_damping_J``
    dissipated by joint and bushing damping; ``bushing_elastic_J`` stored in the bushings;
    ``potential_J``, ``kinetic_J`` MuJoCo's gravitational potential and kinetic energy.
    """

    motor_J: float = 0.0
    constraint_J: float = 0.0
    hinge_damping_J: float = 0.0
    bushing_damping_J: float = 0.0
    bushing_elastic_J: float = 0.0
    potential_J: float = 0.0
    kinetic_J: float = 0.0
    potential0_J: float = 0.0
    kinetic0_J: float = 0.0

    @property
    def residual_J(self) -> float:
        """Motor work not accounted for by energy gained or dissipated (0 for a perfect balance)."""
        gained = (self.potential_J - self.potential0_J) + (self.kinetic_J - self.kinetic0_J) + self.bushing_elastic_J
        lost = -self.constraint_J + self.hinge_damping_J + self.bushing_damping_J
        return self.motor_J - gained - lost

    def book_step(self, m: mujoco.MjModel, d: mujoco.MjData, damping: np.ndarray, bushing_power_W: float,
                  dt: float, jv: np.ndarray) -> np.ndarray:
        """Add one step's constraint work and damping losses; returns the (reused) buffer ``J v``."""
        if jv.shape[0] != d.nefc:
            jv = np.zeros(d.nefc)
        mujoco.mj_mulJacVec(m, d, jv, d.qvel)
        self.constraint_J += float(d.efc_force @ jv) * dt
        self.hinge_damping_J += float(damping @ (d.qvel * d.qvel)) * dt
        self.bushing_damping_J += bushing_power_W * dt
        return jv

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__} | {"residual_J": self.residual_J}
