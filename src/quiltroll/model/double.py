"""The double layout: a compliant shaft of segments, two gear motors on track-guided frames, their
wheels and rails."""

from __future__ import annotations

import itertools
import math

import mujoco
import numpy as np

from quiltroll.geometry import RoofProfile, offset_path
from quiltroll.machine import HOUSING_MASS_FRACTION, GearMotor
from quiltroll.model.bits import _EVEN, _ODD, _RAIL, _SHAFT, _WHEEL, _WORLD
from quiltroll.model.pose import _frame, _quat
from quiltroll.model.shaft import SHAFT_DAMP_S, _shaft_segments, _tube_inertial, shaft_joint_stiffness
from quiltroll.scenario import Scenario

RAIL_SEGMENT_M = 0.02
"""Length [m] of the rails' box segments (0.4 deg of slope each on the 1:5 arc)."""


RAIL_EXTEND_M = 0.1
"""Rail continued straight past the ridge [m]."""


RAIL_WIDTH_M = 0.03
"""Width of rail and wheels [m] (no effect on the dynamics)."""


WHEEL_DROP_M = 5.0e-5
"""Gap [m] between the upper wheels and the rail at t = 0 (the frame settles onto the rail)."""


def _add_double_machine(spec: mujoco.MjSpec, sc: Scenario, profile: RoofProfile,
                        axis_ends: tuple[np.ndarray, np.ndarray], foot_u: tuple[float, float],
                        solref: list[float]) -> None:
    """Two motors on track-guided frames and a compliant shaft of segments (``machine.layout = "double"``).

    Tree: ``shaft_s00`` (slides y, z; hinges about x, y, z: the shaft floats on the quilt) ->
    ``shaft_sNN`` (``twist_NN``, ``bend_y_NN``, ``bend_z_NN`` with the tube's stiffness). At each
    end (site ``end_left`` on the first segment, ``end_right`` on the last) a motor housing
    ``housing_<side>`` turns on the shaft end (hinge ``motor_<side>``: Table 1's shaft-motor
    revolute, driven by the gear motor ``drive_<side>``), and slides normal to the track on its
    mounting frame ``frame_<side>`` (slide ``lift_<side>``: the roll's radius grows). The frame
    runs on four wheels ``wheel_<side>_<k>`` (motor-wheel revolutes), two stations of a wheel above
    and a wheel below the rail, which clamp the rail: the wheel-track contacts take the motor's
    reaction torque and the frame's weight normal to the track; the shaft tows the frame along
    it. The rails ``rail_<side>_NNN`` are box segments along the roof at ``frame.rail_offset_m``.
    ``axis_ends``: the shaft axis's (y, z) [m] at its left and right end, ``foot_u`` the arc
    positions [m] of the roof below them; the shaft starts straight between them (skewed on the
    roof when they differ).
    """
    sh, fr = sc.shaft, sc.frame
    n, seg = _shaft_segments(sc)
    half = 0.5 * sc.greenhouse.length_m
    k_t, k_b = shaft_joint_stiffness(sc)
    hinge, slide = mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE
    quat_x = [math.sqrt(0.5), 0, math.sqrt(0.5), 0]
    parent = spec.worldbody
    ends = {}
    # the shaft's axes: x along the chord of its ends, y and z about as the world's
    e = np.array([2.0 * half, *(axis_ends[1] - axis_ends[0])])
    e /= np.linalg.norm(e)
    ey = np.cross([0.0, 0.0, 1.0], e)
    ey /= np.linalg.norm(ey)
    shaft_rot = np.column_stack([e, ey, np.cross(e, ey)])
    for i in range(n):
        if i == 0:
            body = parent.add_body(name="shaft_s00", pos=[-half, *axis_ends[0]], quat=_quat(shaft_rot))
        else:
            body = parent.add_body(name=f"shaft_s{i:02d}", pos=[seg, 0, 0])
        if i == 0:
            body.add_joint(name="shaft_y", type=slide, axis=[0, 1, 0])
            body.add_joint(name="shaft_z", type=slide, axis=[0, 0, 1])
            body.add_joint(name="shaft_rot", type=hinge, axis=[1, 0, 0])
            body.add_joint(name="shaft_pitch", type=hinge, axis=[0, 1, 0])
            body.add_joint(name="shaft_yaw", type=hinge, axis=[0, 0, 1])
            body.add_site(name="end_left", pos=[0, 0, 0], size=[0.005, 0, 0])
            ends["left"] = (body, [0.0, 0.0, 0.0])
        else:
            body.add_joint(name=f"twist_{i:02d}", type=hinge, axis=[1, 0, 0], stiffness=k_t, damping=k_t * SHAFT_DAMP_S)
            body.add_joint(name=f"bend_y_{i:02d}", type=hinge, axis=[0, 1, 0], stiffness=k_b, damping=k_b * SHAFT_DAMP_S)
            body.add_joint(name=f"bend_z_{i:02d}", type=hinge, axis=[0, 0, 1], stiffness=k_b, damping=k_b * SHAFT_DAMP_S)
        if i == n - 1:
            body.add_site(name="end_right", pos=[seg, 0, 0], size=[0.005, 0, 0])
            ends["right"] = (body, [seg, 0.0, 0.0])
        _tube_inertial(body, sc, seg, sh.mass_kg / n, [0.5 * seg, 0.0, 0.0])
        # capsules, not cylinders: neighbouring segments' round ends overlap at each junction, so
        # the tube is smooth there however it bends. At a cylinder's flat end and rim the
        # neighbouring column's fragments got spurious contacts from the convex collider (one
        # 106 mm deep along the radius, others with an axial normal against the tie) that kicked
        # the quilt's hinges to 1400 rad/s in one step: the full-scale double layout's
        # divergences (docs/machine.md). Box-capsule collisions are also MuJoCo's analytic ones.
        body.add_geom(name=f"shaft_geom_{i:02d}", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                      size=[sh.radius_m, 0.5 * seg, 0], pos=[0.5 * seg, 0, 0], quat=quat_x, mass=0.0,
                      contype=_SHAFT, conaffinity=_WORLD | _EVEN | _ODD, priority=1,
                      friction=[sc.contact.friction_shaft, 0.005, 0.0001], solref=solref,
                      rgba=[0.6, 0.6, 0.65, 1] if i % 2 else [0.5, 0.5, 0.55, 1])
        parent = body
    motor = GearMotor.from_rating(sc.motor.rated_power_W, sc.motor.efficiency, math.radians(sc.drive.speed_deg_s),
                                  sc.motor.rated_slip, sc.motor.breakdown_factor)

    r_w, t_r = fr.wheel_radius_m, fr.rail_thickness_m
    track = offset_path(profile, fr.rail_offset_m, RAIL_SEGMENT_M, extend_m=RAIL_EXTEND_M)
    for side, sign, end_yz, u_side in (("left", -1.0, axis_ends[0], foot_u[0]), ("right", 1.0, axis_ends[1], foot_u[1])):
        body, pos = ends[side]
        # housing axes at the start: x along the shaft, y up the track there, z its normal
        dist_side = float(profile.project(end_yz)[1])
        up = np.array([0.0, *-profile.downhill(u_side)])
        up -= (up @ e) * e
        up /= np.linalg.norm(up)
        quat = _quat(shaft_rot.T @ np.column_stack([e, up, np.cross(e, up)]))
        lift0 = fr.rail_offset_m - dist_side
        housing = body.add_body(name=f"housing_{side}", pos=pos, quat=quat)
        # the rotor's inertia reflected through the gearbox, J ratio^2, is the armature of the
        # motor's joint: it acts on the relative turn of shaft and housing, as a geared rotor does
        housing.add_joint(name=f"motor_{side}", type=hinge, axis=[1, 0, 0],
                          armature=sc.motor.rotor_inertia_kgm2 * sc.motor.gear_ratio**2)
        housing.add_geom(name=f"housing_geom_{side}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                         size=[1.2 * sh.radius_m, 0.5 * fr.rail_gap_m, 0], pos=[0.5 * sign * fr.rail_gap_m, 0, 0],
                         quat=quat_x, mass=HOUSING_MASS_FRACTION * fr.mass_kg, contype=0, conaffinity=0, rgba=[0.2, 0.3, 0.6, 1])
        frame = housing.add_body(name=f"frame_{side}", pos=[sign * fr.rail_gap_m, 0, lift0])
        frame.add_joint(name=f"lift_{side}", type=slide, axis=[0, 0, 1])
        frame.add_geom(name=f"frame_geom_{side}", type=mujoco.mjtGeom.mjGEOM_BOX,
                       size=[0.01, 0.5 * fr.wheelbase_m + r_w, 0.5 * t_r + 2 * r_w], pos=[sign * 0.03, 0, 0],
                       mass=(1 - HOUSING_MASS_FRACTION) * fr.mass_kg, contype=0, conaffinity=0, rgba=[0.2, 0.3, 0.6, 1])
        stations = (-0.5 * fr.wheelbase_m, 0.5 * fr.wheelbase_m)
        above_below = (0.5 * t_r + r_w + WHEEL_DROP_M, -(0.5 * t_r + r_w + fr.wheel_clearance_m))
        for k, (y_w, z_w) in enumerate(itertools.product(stations, above_below)):
            # a free-rolling wheel on a revolute: a frictionless contact (condim 1) carries its
            # normal load and nothing along the rail (the wheels' own inertia is neglected)
            frame.add_geom(name=f"wheel_{side}_{k}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                           size=[r_w, 0.5 * RAIL_WIDTH_M, 0], pos=[0, y_w, z_w], quat=quat_x,
                           mass=fr.wheel_mass_kg, contype=_WHEEL, conaffinity=_RAIL, condim=1,
                           solref=solref, rgba=[0.15, 0.15, 0.15, 1])
        x_rail = sign * (half + fr.rail_gap_m)
        for j, (a, b) in enumerate(zip(track[:-1], track[1:])):
            ln = float(np.hypot(*(b - a)))
            spec.worldbody.add_geom(name=f"rail_{side}_{j:03d}", type=mujoco.mjtGeom.mjGEOM_BOX,
                                    size=[0.5 * RAIL_WIDTH_M, 0.5 * ln, 0.5 * t_r],
                                    pos=[x_rail, *(0.5 * (a + b))], quat=_quat(_frame(b - a)),
                                    contype=_RAIL, conaffinity=_WHEEL, condim=1, solref=solref, rgba=[0.4, 0.4, 0.45, 1])
        act = spec.add_actuator(name=f"drive_{side}", target=f"motor_{side}", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        # housing about +x relative to the shaft: force and velocity winding-positive
        act.set_to_velocity(kv=motor.slope_Nms_rad)
        act.forcelimited = True
        act.forcerange = [-motor.max_torque_Nm, motor.max_torque_Nm]
