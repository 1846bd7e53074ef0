"""The roller shaft: a tube's mass and inertia, the single layout's rigid shaft and drive servo, the
compliant shaft's segments and joint stiffness."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from quiltroll.machine import TubeSection
from quiltroll.model.bits import _EVEN, _ODD, _SHAFT, _WORLD
from quiltroll.scenario import Scenario

def _tube_inertial(body, sc: Scenario, length_m: float, mass_kg: float, centre: list[float]) -> None:
    """The shaft's mass and a tube's inertia (its axis along x) on ``body``: a cylinder geom would
    give a solid bar's, ``m R^2 / 2`` about the axis instead of ``m (R^2 + r^2) / 2``."""
    axial, transverse = TubeSection(sc.shaft.diameter_m, sc.shaft.inner_diameter_m).inertia_kgm2(mass_kg, length_m)
    body.mass = mass_kg
    body.ipos = centre
    body.inertia = [axial, transverse, transverse]
    body.explicitinertial = True


def _add_shaft(spec: mujoco.MjSpec, sc: Scenario, center0: np.ndarray, solref: list[float],
               round_quilt: bool = False) -> None:
    """Roller shaft: slides in the cross-section (y, z), turns about its axis x. Against a quilt of
    rods (``round_quilt``) a capsule: MuJoCo gives a capsule on a cylinder one contact point, at
    an end, a capsule on a capsule two."""
    r0 = sc.shaft.radius_m
    shaft = spec.worldbody.add_body(name="shaft", pos=[0, center0[0], center0[1]])
    shaft.add_joint(name="shaft_y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
    shaft.add_joint(name="shaft_z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
    shaft.add_joint(name="shaft_rot", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[1, 0, 0])
    _tube_inertial(shaft, sc, sc.greenhouse.length_m, sc.shaft.mass_kg, [0.0, 0.0, 0.0])
    shaft.add_geom(name="shaft_geom", type=mujoco.mjtGeom.mjGEOM_CAPSULE if round_quilt else mujoco.mjtGeom.mjGEOM_CYLINDER,
                   size=[r0, 0.5 * sc.greenhouse.length_m - (r0 if round_quilt else 0.0), 0],
                   quat=[math.sqrt(0.5), 0, math.sqrt(0.5), 0], mass=0.0,
                   contype=_SHAFT, conaffinity=_WORLD | _EVEN | _ODD, priority=1,
                   friction=[sc.contact.friction_shaft, 0.005, 0.0001], solref=solref,
                   rgba=[0.6, 0.6, 0.65, 1])
    shaft.add_site(name="shaft_mark", pos=[0, 0, r0], size=[0.004, 0, 0])


SHAFT_DAMP_S = 4.0e-3
"""Damping time b/k [s] of the compliant shaft's twist and bend joints: the modes above
~40 Hz are over-damped (they are not resolved at a 2 ms step), which keeps the explicit joint
springs stable for any step below 2 b/k = 8 ms. Quasi-static twist and bending are exact."""


def _shaft_segments(sc: Scenario) -> tuple[int, float]:
    n = sc.machine.shaft_segments
    return n, sc.greenhouse.length_m / n


def shaft_joint_stiffness(sc: Scenario) -> tuple[float, float]:
    """Torsional ``G J / l`` and bending ``E I / l`` stiffness [N m/rad] of one segment junction,
    ``l = L / (n - 1)``: the ``n - 1`` junctions of ``n`` rigid segments in series carry the whole
    tube's compliance ``L / (G J)`` (with ``l = L / n``, until issue 13, the shaft was
    ``n / (n - 1)`` too stiff: 11 % for 10 segments)."""
    sh = sc.shaft
    sec = TubeSection(sh.diameter_m, sh.inner_diameter_m)
    n, _ = _shaft_segments(sc)
    per_junction = sc.greenhouse.length_m / (n - 1)
    return (sh.shear_modulus_Pa * sec.polar_moment_m4 / per_junction,
            sh.youngs_modulus_Pa * sec.second_moment_m4 / per_junction)


def _add_drive(spec: mujoco.MjSpec, sc: Scenario) -> None:
    """Drive: position servo about the shaft axis tracking the speed ramp (engine sets ctrl)."""
    act = spec.add_actuator(name="drive", target="shaft_rot", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=sc.drive.servo_kp_Nm_rad, kv=sc.drive.servo_kv_Nms_rad)
