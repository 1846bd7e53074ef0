"""Collision bits and the initial clearance shared by the model's parts."""

from __future__ import annotations


# Collision bits: world (roof, ground), shaft, even columns, odd columns. Neighbouring columns
# never collide (they are joined by bushings); columns two apart are a full width apart.
_WORLD, _SHAFT, _EVEN, _ODD = 1, 2, 4, 8


# wheels of the double layout's frames, and their rails (they touch nothing else)
_WHEEL, _RAIL = 16, 32


GAP_M = 1.0e-3
"""Clearance [m] between the laid quilt and the roof, and between shaft and quilt, at t = 0
(anchors kept ~1 mm off the contact surfaces so contact and equality do not fight)."""
