"""The drive's speed programme (no MuJoCo): ramp from rest, then the set speed."""

from __future__ import annotations

RAMP_S = 0.5
"""Time [s] over which the drive speed is ramped linearly from 0 to the set speed."""


def reference_angle_rad(t_s: float, speed_rad_s: float) -> float:
    """Drive angle set-point [rad] at time ``t_s``: linear speed ramp over :data:`RAMP_S`, then constant."""
    if t_s < RAMP_S:
        return 0.5 * speed_rad_s * t_s * t_s / RAMP_S
    return speed_rad_s * (t_s - 0.5 * RAMP_S)


class SpeedProgramme:
    """Winding-positive speed set-point [rad/s] and its integral: ramp up; for a release, on
    :meth:`reverse` ramp over ``2 RAMP_S`` to the reverse speed."""

    def __init__(self, speed_rad_s: float):
        self.speed = speed_rad_s
        self.t_rev: float | None = None
        self.angle_rev = 0.0

    def reverse(self, t_s: float) -> None:
        self.t_rev = t_s
        self.angle_rev = reference_angle_rad(t_s, self.speed)

    def omega(self, t_s: float) -> float:
        if self.t_rev is None:
            return self.speed * min(t_s / RAMP_S, 1.0)
        return self.speed * max(1.0 - (t_s - self.t_rev) / RAMP_S, -1.0)

    def angle(self, t_s: float) -> float:
        if self.t_rev is None:
            return reference_angle_rad(t_s, self.speed)
        tau = t_s - self.t_rev
        ramp = 2.0 * RAMP_S
        if tau < ramp:
            return self.angle_rev + self.speed * (tau - 0.5 * tau * tau / RAMP_S)
        return self.angle_rev + self.speed * (ramp - 0.5 * ramp * ramp / RAMP_S) - self.speed * (tau - ramp)
