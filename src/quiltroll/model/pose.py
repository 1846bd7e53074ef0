"""Placing bodies: joint points along the roof, body axes, quaternions."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from quiltroll.geometry import RoofProfile, offset_path

def _walk_chain(profile: RoofProfile, offset_m: float, links_m: np.ndarray) -> np.ndarray:
    """Joint points (len(links_m) + 1, 2) on the roof's offset curve, link ``k`` ``links_m[k]`` [m]
    after the point before it.

    The curve is :func:`quiltroll.geometry.offset_path`'s, trimmed at the concave corner of the
    foot (until issue 26 the points ``offset`` along each normal, whose loop there caught links
    shorter than a third of a thickness: 280 rows of 0.5 cm on the default ended 40 cm short)."""
    links_m = np.asarray(links_m, dtype=float)
    curve = offset_path(profile, offset_m, profile.total_length_m / max(20000, 40 * len(links_m)))
    pts = [curve[0]]
    k = 0
    for link_m in links_m:
        p = pts[-1]
        dist = np.hypot(*(curve[k:] - p).T)
        idx = np.nonzero(dist >= link_m)[0]
        if len(idx) == 0:  # beyond the end of the profile: continue straight
            t = curve[-1] - curve[-2]
            pts.append(p + link_m * t / np.hypot(*t))
            continue
        j = k + idx[0]
        a, b = curve[j - 1], curve[j]
        # solve |a + s (b - a) - p| = link_m for s in [0, 1]
        d, f = b - a, a - p
        qa, qb, qc = d @ d, 2 * f @ d, f @ f - link_m**2
        s = (-qb + math.sqrt(max(qb * qb - 4 * qa * qc, 0.0))) / (2 * qa)
        pts.append(a + s * d)
        k = j - 1
    return np.array(pts)


def _frame(down_yz: np.ndarray) -> np.ndarray:
    """Rotation matrix with local y = downhill chord direction, local z = outward normal."""
    y = np.array([0.0, down_yz[0], down_yz[1]])
    y /= np.linalg.norm(y)
    z = np.array([0.0, -y[2], y[1]])
    if z[2] < 0:
        z = -z
    x = np.cross(y, z)
    return np.column_stack([x, y, z])


def _quat(mat: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, mat.reshape(-1))
    return q
