"""The drive's speed programme (no MuJoCo): ramp from rest, then the set speed."""

from __future__ import annotations

RAMP_S = 0.5
"""Time [s] over which the drive speed is ramped linearly from 0 to the set speed."""


def reference_angle_rad(t_s: float, speed_rad_s: float) -> float:
    """Drive angle set-point [rad] at time ``t_s``: linear speed ramp over :data:`RAMP_S`, then constant."""
    if t_s < RAMP_S:
        return 0.5 * speed_rad_s * t_s * t_s / RAMP_S
    return speed_rad_s * (t_s - 0.5 * RAMP_S)
