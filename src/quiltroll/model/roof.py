"""The roof and the ground: the profile extruded along the shaft, as one convex collision body or,
for the planar quilt, a plate under each facet."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from quiltroll.geometry import RoofProfile
from quiltroll.model.bits import _EVEN, _ODD, _SHAFT, _WORLD
from quiltroll.scenario import Scenario

ROOF_FACET_M = 0.1
"""Facet length [m] of the roof's collision hull (2.1 deg of slope per facet on the 1:5 arc).
Measured against 2.5 cm facets (bench/NOTES.md): the default 3D model 28 % faster with 24 % fewer
contacts, the mean torque of the first 6 s equal to 4 digits, the reduced roll-up's peak within
0.4 % and its mean within 0.02 %."""


FACET_PLATE_M = 0.05
"""Thickness [m] of each facet's plate (``facets``): they meet at the profile's vertices, where a
convex roof's plates leave a wedge below the surface, never above it."""


def _roof_geom(spec: mujoco.MjSpec, profile: RoofProfile, half_len: float, sc: Scenario,
               solref: list[float], facets: bool = False) -> None:
    """The roof as one convex body: the profile's hull extruded along the shaft, plus the ground;
    with ``facets`` a thin box under each facet of the same hull instead (the first one named
    ``roof``).

    The facet plates are for the planar quilt's spheres (:func:`quiltroll.model.quilt.planar_quilt`):
    the hull's bounding box holds every awake sphere, so MuJoCo tested each against the hull
    (a support-function search) every step, and the plates are each tested only against the
    spheres that reach them, analytically. Measured on the default's 70 rows, back to back: the
    collisions' narrow phase 0.14 -> 0.07 ms a step, the roll-up 0.89x the wall time, its peak, 1 s
    peak and mean within 0.03 % of the hull's (bench/NOTES.md).

    Their ``solref`` is the scenario's contact (``contact.timeconst_s``, ``dampratio``): the roof's
    ``priority`` makes its parameters those of every fragment-roof contact, so a geom left at
    MuJoCo's default (0.02 s) would set them instead (it did until issue 24)."""
    body = spec.worldbody
    common = dict(contype=_WORLD, conaffinity=_SHAFT | _EVEN | _ODD, priority=1, solref=solref,
                  friction=[sc.contact.friction_roof, 0.005, 0.0001], rgba=[0.55, 0.75, 0.85, 0.6])
    # A convex hull of the profile sampled every ROOF_FACET_M, extruded along the shaft. (A
    # cylinder primitive for arc roofs ran 30 % faster, but MuJoCo's native CCD let long box
    # fragments sink through it where the roll sits on a gentle slope: 11 mm after 0.1 s with a
    # 1.0 m quilt; the hull keeps contacts under 1.5 mm.)
    u = np.linspace(0.0, profile.roof_length_m, max(2, int(math.ceil(profile.roof_length_m / ROOF_FACET_M)) + 1))
    yz = profile.point(u)
    low = -0.01  # the hull's base just below the ground: the roof body reads as the greenhouse
    sect = np.vstack([yz, [[yz[-1, 0], low], [yz[0, 0], low]]])
    verts = np.concatenate([np.column_stack([np.full(len(sect), s * half_len), sect]) for s in (-1, 1)])
    spec.add_mesh(name="roof_mesh", uservert=verts.reshape(-1).tolist())
    if facets:  # the plates collide (group 3, not drawn); the hull is drawn
        t = FACET_PLATE_M
        for i, (a, b) in enumerate(zip(yz[:-1], yz[1:])):
            chord = b - a
            length = float(np.hypot(*chord))
            angle = math.atan2(chord[1], chord[0])
            normal = np.array([-chord[1], chord[0]]) / length
            normal *= np.sign(normal[1])  # up, out of the roof
            centre = 0.5 * (a + b) - 0.5 * t * normal
            body.add_geom(name="roof" if i == 0 else f"roof_{i:03d}", type=mujoco.mjtGeom.mjGEOM_BOX,
                          size=[half_len, 0.5 * length, 0.5 * t], pos=[0.0, *centre],
                          quat=[math.cos(0.5 * angle), math.sin(0.5 * angle), 0, 0], group=3, **common)
        body.add_geom(name="roof_look", type=mujoco.mjtGeom.mjGEOM_MESH, meshname="roof_mesh", contype=0,
                      conaffinity=0, rgba=common["rgba"])
    else:
        body.add_geom(name="roof", type=mujoco.mjtGeom.mjGEOM_MESH, meshname="roof_mesh", **common)
    if profile.apron_m > 0:
        body.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1],
                      **(common | {"rgba": [0.45, 0.5, 0.4, 1]}))
    body.add_light(name="sun", pos=[0, -2.0, 4.0], dir=[0.2, 0.4, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                   diffuse=[0.8, 0.8, 0.8])
