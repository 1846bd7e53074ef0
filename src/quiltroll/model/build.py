"""Build the soft-cover quilt and the roller shaft on the roof with :class:`mujoco.MjSpec`.

World axes: ``x`` along the shaft (greenhouse length), ``y`` across the span from the front foot
towards the ridge, ``z`` up. Elements are named ``frag_r03_c07``, ``hinge_r03_c07``,
``ridge_c07`` (ball joint of the top row), ``tie_c07`` (the bottom row's spherical attachment to
the shaft: a ``connect`` equality), ``shaft``, ``shaft_y``/``shaft_z``/``shaft_rot``, ``roof``,
``ground``, ``drive``.

Constraints of Table 1: top row -> ridge: ball joint; same column: hinges about the shaft axis;
bottom row -> shaft: connect (spherical); same row: bushings (computed in
:mod:`quiltroll.bushing`, not in the tree); contacts: fragment-roof/ground, fragment-shaft,
non-adjacent fragments of one column. The double layout adds shaft-motor revolutes, motor
frames on wheels and the wheel-track contacts (:func:`_add_double_machine`).
The shaft comes first in the tree (less fill-in in the factorisation).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from quiltroll.bushing import BushingSet, stiffness_diagonal
from quiltroll.felt_contact import face_compliance
from quiltroll.geometry import RoofProfile, build_profile, offset_path
from quiltroll.machine import HOUSING_MASS_FRACTION, GearMotor, TubeSection
from quiltroll.scenario import AUTO, Scenario

GAP_M = 1.0e-3
"""Clearance [m] between the laid quilt and the roof, and between shaft and quilt, at t = 0
(anchors kept ~1 mm off the contact surfaces so contact and equality do not fight)."""

DT_MAX_S = 2.0e-3
"""Largest automatic time step [s]."""

DT_SAFETY = 0.5
"""Fraction of an explicit element's stability limit ``2/omega`` admitted as time step."""

# Collision bits: world (roof, ground), shaft, even columns, odd columns. Neighbouring columns
# never collide (they are joined by bushings); columns two apart are a full width apart.
_WORLD, _SHAFT, _EVEN, _ODD = 1, 2, 4, 8
# wheels of the double layout's frames, and their rails (they touch nothing else)
_WHEEL, _RAIL = 16, 32

RAIL_SEGMENT_M = 0.02
"""Length [m] of the rails' box segments (0.4 deg of slope each on the 1:5 arc)."""

RAIL_EXTEND_M = 0.1
"""Rail continued straight past the ridge [m]."""

RAIL_WIDTH_M = 0.03
"""Width of rail and wheels [m] (no effect on the dynamics)."""

WHEEL_DROP_M = 5.0e-5
"""Gap [m] between the upper wheels and the rail at t = 0 (the frame settles onto the rail)."""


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

    def end_yz(self, data: mujoco.MjData, side: str) -> np.ndarray:
        """Position (y, z) [m] of a shaft end ("left"/"right"; "mid" in the single layout)."""
        kind, ref = self.ends[side]
        return data.qpos[list(ref)] + self.shaft_center0 if kind == "qpos" else data.site_xpos[ref, 1:].copy()

    def center_yz(self, data: mujoco.MjData) -> np.ndarray:
        """Shaft centre (y, z) [m]: the mean of its ends."""
        return np.mean([self.end_yz(data, side) for side in self.ends], axis=0)


def _walk_chain(profile: RoofProfile, offset_m: float, links_m: np.ndarray) -> np.ndarray:
    """Joint points (len(links_m) + 1, 2) on the roof's offset curve, link ``k`` ``links_m[k]`` [m]
    after the point before it."""
    links_m = np.asarray(links_m, dtype=float)
    u = np.linspace(0.0, profile.total_length_m, max(20000, 40 * len(links_m)))
    curve = profile.point(u) + offset_m * profile.normal(u)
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


ROOF_FACET_M = 0.1
"""Facet length [m] of the roof's collision hull (2.1 deg of slope per facet on the 1:5 arc).
Measured against 2.5 cm facets (bench/NOTES.md): the default 3D model 28 % faster with 24 % fewer
contacts, the mean torque of the first 6 s equal to 4 digits, the reduced roll-up's peak within
0.4 % and its mean within 0.02 %."""


def _roof_geom(spec: mujoco.MjSpec, profile: RoofProfile, half_len: float, sc: Scenario) -> None:
    """The roof as one convex body: the profile's hull extruded along the shaft, plus the ground."""
    body = spec.worldbody
    common = dict(contype=_WORLD, conaffinity=_SHAFT | _EVEN | _ODD, priority=1,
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
    body.add_geom(name="roof", type=mujoco.mjtGeom.mjGEOM_MESH, meshname="roof_mesh", **common)
    if profile.apron_m > 0:
        body.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1],
                      **(common | {"rgba": [0.45, 0.5, 0.4, 1]}))
    body.add_light(name="sun", pos=[0, -2.0, 4.0], dir=[0.2, 0.4, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                   diffuse=[0.8, 0.8, 0.8])


def _tube_inertial(body, sc: Scenario, length_m: float, mass_kg: float, centre: list[float]) -> None:
    """The shaft's mass and a tube's inertia (its axis along x) on ``body``: a cylinder geom would
    give a solid bar's, ``m R^2 / 2`` about the axis instead of ``m (R^2 + r^2) / 2``."""
    axial, transverse = TubeSection(sc.shaft.diameter_m, sc.shaft.inner_diameter_m).inertia_kgm2(mass_kg, length_m)
    body.mass = mass_kg
    body.ipos = centre
    body.inertia = [axial, transverse, transverse]
    body.explicitinertial = True


def _add_shaft(spec: mujoco.MjSpec, sc: Scenario, center0: np.ndarray, solref: list[float]) -> None:
    """Roller shaft: slides in the cross-section (y, z), turns about its axis x."""
    r0 = sc.shaft.radius_m
    shaft = spec.worldbody.add_body(name="shaft", pos=[0, center0[0], center0[1]])
    shaft.add_joint(name="shaft_y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
    shaft.add_joint(name="shaft_z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
    shaft.add_joint(name="shaft_rot", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[1, 0, 0])
    _tube_inertial(shaft, sc, sc.greenhouse.length_m, sc.shaft.mass_kg, [0.0, 0.0, 0.0])
    shaft.add_geom(name="shaft_geom", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                   size=[r0, 0.5 * sc.greenhouse.length_m, 0],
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
    """Torsional ``G J / l`` and bending ``E I / l`` stiffness [N m/rad] of one segment junction."""
    sh = sc.shaft
    sec = TubeSection(sh.diameter_m, sh.inner_diameter_m)
    _, seg = _shaft_segments(sc)
    return sh.shear_modulus_Pa * sec.polar_moment_m4 / seg, sh.youngs_modulus_Pa * sec.second_moment_m4 / seg


def _add_double_machine(spec: mujoco.MjSpec, sc: Scenario, profile: RoofProfile, u0: float, center0: np.ndarray,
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
    """
    sh, fr = sc.shaft, sc.frame
    n, seg = _shaft_segments(sc)
    half = 0.5 * sc.greenhouse.length_m
    k_t, k_b = shaft_joint_stiffness(sc)
    hinge, slide = mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE
    quat_x = [math.sqrt(0.5), 0, math.sqrt(0.5), 0]
    parent = spec.worldbody
    ends = {}
    for i in range(n):
        pos = [-half, center0[0], center0[1]] if i == 0 else [seg, 0, 0]
        body = parent.add_body(name=f"shaft_s{i:02d}", pos=pos)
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
        body.add_geom(name=f"shaft_geom_{i:02d}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                      size=[sh.radius_m, 0.5 * seg, 0], pos=[0.5 * seg, 0, 0], quat=quat_x, mass=0.0,
                      contype=_SHAFT, conaffinity=_WORLD | _EVEN | _ODD, priority=1,
                      friction=[sc.contact.friction_shaft, 0.005, 0.0001], solref=solref,
                      rgba=[0.6, 0.6, 0.65, 1] if i % 2 else [0.5, 0.5, 0.55, 1])
        parent = body
    motor = GearMotor.from_rating(sc.motor.rated_power_W, sc.motor.efficiency, math.radians(sc.drive.speed_deg_s),
                                  sc.motor.rated_slip, sc.motor.breakdown_factor)
    # frame axes at the start: x along the shaft, y up the track, z its outward normal
    up = -profile.downhill(u0)
    nrm = profile.normal(u0)
    quat = _quat(np.column_stack([[1.0, 0, 0], [0, up[0], up[1]], [0, nrm[0], nrm[1]]]))
    lift0 = fr.rail_offset_m - float(profile.project(center0)[1])
    r_w, t_r = fr.wheel_radius_m, fr.rail_thickness_m
    track = offset_path(profile, fr.rail_offset_m, RAIL_SEGMENT_M, extend_m=RAIL_EXTEND_M)
    for side, sign in (("left", -1.0), ("right", 1.0)):
        body, pos = ends[side]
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


def column_scales(q) -> tuple[np.ndarray, np.ndarray]:
    """Thickness and density multipliers of each column: linear across the width, from
    ``1 + g/2`` at the left (-x) column to ``1 - g/2`` at the right, g the quilt's gradients."""
    x = (np.arange(q.n_columns) + 0.5) / q.n_columns - 0.5  # -0.5 .. 0.5 across the width
    return 1.0 - q.thickness_gradient * x, 1.0 - q.density_gradient * x


def _add_quilt(spec: mujoco.MjSpec, sc: Scenario, profile: RoofProfile, solref: list[float]) -> np.ndarray:
    """Fragment columns: chains hanging from the ridge, each tied to the shaft. Returns names (rows, cols)."""
    q = sc.quilt
    lengths = sc.row_lengths_m
    nr, nc = len(lengths), q.n_columns
    lx = q.column_width_m
    h_scale, rho_scale = column_scales(q)
    names = np.empty((nr, nc), dtype=object)
    for c in range(nc):
        h = q.thickness_m * h_scale[c]
        joints = _walk_chain(profile, 0.5 * h + GAP_M, lengths)
        frames = [_frame(joints[r + 1] - joints[r]) for r in range(nr)]
        # bending rigidity of the quilt along the column, lumped into each hinge: a strip of width
        # lx bent over the distance of the two fragment centres, k = D lx / l [N m/rad]; at rest
        # flat (the laid quilt is bent to the roof's curvature by the angle between the chords)
        d_col = q.bending_rigidity_Nm * h_scale[c] ** 3
        x_c = -0.5 * q.width_m + (c + 0.5) * lx
        bits = _EVEN if c % 2 == 0 else _ODD
        parent = spec.worldbody
        for r in range(nr):
            ly = lengths[r]
            frag_mass = q.areal_density_kg_m2 * h_scale[c] * rho_scale[c] * lx * ly
            if r == 0:
                pos, quat = [x_c, joints[0][0], joints[0][1]], _quat(frames[0])
            else:
                rel = frames[r - 1].T @ frames[r]  # a turn about the hinge axis x
                pos, quat = [0.0, lengths[r - 1], 0.0], _quat(rel)
            body = parent.add_body(name=f"frag_r{r:02d}_c{c:02d}", pos=pos, quat=quat)
            if r == 0:
                body.add_joint(name=f"ridge_c{c:02d}", type=mujoco.mjtJoint.mjJNT_BALL,
                               damping=q.hinge_damping_Nms)
            else:
                body.add_joint(name=f"hinge_r{r:02d}_c{c:02d}", type=mujoco.mjtJoint.mjJNT_HINGE,
                               axis=[1, 0, 0], damping=q.hinge_damping_Nms,
                               stiffness=d_col * lx / (0.5 * (lengths[r - 1] + ly)),
                               springref=-math.atan2(rel[2, 1], rel[1, 1]))
            body.add_geom(name=f"geom_r{r:02d}_c{c:02d}", type=mujoco.mjtGeom.mjGEOM_BOX,
                          size=[0.5 * lx, 0.5 * ly, 0.5 * h], pos=[0, 0.5 * ly, 0], mass=frag_mass,
                          contype=bits, conaffinity=_WORLD | _SHAFT | bits, solref=solref,
                          friction=[sc.contact.friction_quilt, 0.005, 0.0001],
                          rgba=[0.85, 0.55, 0.2, 1] if (r + c) % 2 else [0.75, 0.45, 0.15, 1])
            names[r, c] = body.name
            parent = body
        if sc.machine.layout == "double":
            n_seg, seg = _shaft_segments(sc)
            shaft_body = f"shaft_s{min(int((x_c + 0.5 * sc.greenhouse.length_m) // seg), n_seg - 1):02d}"
        else:
            shaft_body = "shaft"
        eq = spec.add_equality(name=f"tie_c{c:02d}", type=mujoco.mjtEq.mjEQ_CONNECT,
                               objtype=mujoco.mjtObj.mjOBJ_BODY, name1=names[nr - 1, c], name2=shaft_body)
        eq.data[0:3] = [0.0, lengths[-1], 0.0]
    return names


def _add_drive(spec: mujoco.MjSpec, sc: Scenario) -> None:
    """Drive: position servo about the shaft axis tracking the speed ramp (engine sets ctrl)."""
    act = spec.add_actuator(name="drive", target="shaft_rot", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=sc.drive.servo_kp_Nm_rad, kv=sc.drive.servo_kv_Nms_rad)


def _bushing_jacobian(model: mujoco.MjModel, data: mujoco.MjData, body_i: np.ndarray,
                      body_j: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Jacobian ``J`` (6 n, nv) of the bushing coordinates (velocity of ``j``'s centre relative to
    the point of ``i`` there, and the relative angular velocity, in ``i``'s axes) and ``M^-1 J^T``
    (as rows, (6 n, nv)) from MuJoCo's mass matrix at the state in ``data`` (after
    :func:`mujoco.mj_forward`)."""
    nv = model.nv
    jac = np.zeros((len(body_i), 6, nv))
    jp_i, jr_i, jp_j, jr_j = (np.zeros((3, nv)) for _ in range(4))
    for k, (i, j) in enumerate(zip(body_i, body_j)):
        at = data.xipos[j]  # the bushing acts at j's COM (on j, and its reaction on i)
        mujoco.mj_jac(model, data, jp_i, jr_i, at, i)
        mujoco.mj_jac(model, data, jp_j, jr_j, at, j)
        rot_t = data.xmat[i].reshape(3, 3).T
        jac[k, :3] = rot_t @ (jp_j - jp_i)
        jac[k, 3:] = rot_t @ (jr_j - jr_i)
    rows = jac.reshape(-1, nv)
    minv_jt = np.zeros_like(rows)
    mujoco.mj_solveM(model, data, minv_jt, rows)
    return rows, minv_jt


def coordinate_inverse_mass(model: mujoco.MjModel, data: mujoco.MjData, body_i: np.ndarray,
                            body_j: np.ndarray) -> np.ndarray:
    """Effective inverse mass [1/kg, 1/(kg m^2)] of each bushing coordinate, (n, 6).

    The diagonal of ``J M^-1 J^T`` (:func:`_bushing_jacobian`): the hinges, ball joints and the
    tree of each column are in it, constraints and contacts are not (they only lower it, so the
    stability limit taken from it is on the safe side).
    """
    rows, minv_jt = _bushing_jacobian(model, data, body_i, body_j)
    return np.einsum("ij,ij->i", rows, minv_jt).reshape(len(body_i), 6)


def coupled_omega_max(model: mujoco.MjModel, data: mujoco.MjData, body_i: np.ndarray, body_j: np.ndarray,
                      k_diag: np.ndarray) -> float:
    """Highest natural frequency [rad/s] of all bushings together, ``sqrt(lambda_max)`` of
    ``K^1/2 J M^-1 J^T K^1/2``.

    A fragment inside a row carries two bushings, and neighbouring bushings load each other's
    bodies: in a row of equal fragments the fastest mode is ``sqrt(2)`` above a single
    coordinate's ``sqrt(K w)`` (a free chain's ``4 K/m`` against ``2 K/m``), and the lever arms
    couple the six components. The per-coordinate limit alone let the paper's material diverge on
    the 35 x 10 grid (issue 12). Lanczos (``scipy.sparse.linalg.eigsh``) on the operator, never
    forming the matrix.
    """
    from scipy.sparse.linalg import LinearOperator, eigsh

    rows, minv_jt = _bushing_jacobian(model, data, body_i, body_j)
    sk = np.sqrt(np.asarray(k_diag, dtype=float).reshape(-1))
    n = len(sk)
    if n == 0:
        return 0.0
    op = LinearOperator((n, n), matvec=lambda x: sk * (rows @ (minv_jt.T @ (sk * np.ravel(x)))), dtype=float)
    if n < 8:
        lam = np.linalg.eigvalsh((sk[:, None] * (rows @ minv_jt.T)) * sk[None, :]).max()
    else:
        lam = eigsh(op, k=1, which="LA", tol=1e-6, return_eigenvectors=False, v0=np.ones(n))[0]
    return float(np.sqrt(max(lam, 0.0)))


def _bushings(model: mujoco.MjModel, data: mujoco.MjData, sc: Scenario, frag_body: np.ndarray) -> BushingSet:
    """Lateral bushings between neighbouring columns of each row, at rest in the initial layout
    (``data``: the initial state after :func:`mujoco.mj_forward`)."""
    q = sc.quilt
    lx, h = q.column_width_m, q.thickness_m
    bi = frag_body[:, :-1].reshape(-1)
    bj = frag_body[:, 1:].reshape(-1)
    # each row's bushings on that row's section (bi, bj run row by row)
    k_row = np.array([stiffness_diagonal(q.stiffness_model, q.youngs_modulus_Pa, q.poisson_ratio, lx, ly, h,
                                         bending_modulus_Pa=12.0 * q.bending_rigidity_Nm / h**3)
                      for ly in sc.row_lengths_m])
    k_diag = np.repeat(k_row, frag_body.shape[1] - 1, axis=0)
    rest = np.einsum("nki,nk->ni", data.xmat[bi].reshape(-1, 3, 3), data.xipos[bj] - data.xipos[bi])
    w = coordinate_inverse_mass(model, data, bi, bj) if len(bi) else np.zeros((0, 6))
    omega = coupled_omega_max(model, data, bi, bj, k_diag) if len(bi) else 0.0
    return BushingSet(bi, bj, rest, k_diag, q.bushing_damping_s * k_diag, w,
                      root_i=model.body_rootid[bi], root_j=model.body_rootid[bj], coupled_omega_rad_s=omega)


def _implicit_hinge_springs(model: mujoco.MjModel, dt: float) -> None:
    """Add the damping ``dt k`` to every sprung quilt hinge: MuJoCo's ``implicitfast`` integrates
    dof damping implicitly, and a spring ``k`` stepped explicitly with the damping ``c + dt k``
    taken implicitly is exactly backward Euler for it, stable at any step (the hinge springs are
    stiff for short rows: ``omega`` grows as ``1 / l^2``). The statics are unchanged; the extra
    damping is ``zeta = omega dt / 2`` of a resolved bending mode."""
    hinge = mujoco.mjtJoint.mjJNT_HINGE
    for j in range(model.njnt):
        if model.jnt_type[j] == hinge and model.jnt_stiffness[j] > 0 and model.joint(j).name.startswith("hinge_"):
            model.dof_damping[model.jnt_dofadr[j]] += dt * model.jnt_stiffness[j]


def _timestep(sc: Scenario, bushings: BushingSet) -> tuple[float, dict[str, float], list[str]]:
    """Time step from the stiffest element; a warning if the user's step exceeds it."""
    # Largest admissible step of each element: explicit springs DT_SAFETY x 2/omega; soft
    # contacts timeconst/2 (below that MuJoCo silently stiffens them to 2 dt).
    shaft_inertia = TubeSection(sc.shaft.diameter_m, sc.shaft.inner_diameter_m).inertia_kgm2(
        sc.shaft.mass_kg, sc.greenhouse.length_m)[0]
    limits = {"contact (timeconst/2)": 0.5 * sc.contact.timeconst_s}
    if sc.machine.layout == "single":
        limits["drive servo"] = DT_SAFETY * 2.0 / math.sqrt(sc.drive.servo_kp_Nm_rad / shaft_inertia)
    else:
        limits["shaft joints (2 b/k)"] = 2.0 * SHAFT_DAMP_S
    if len(bushings):
        limits["bushing"] = DT_SAFETY * bushings.critical_dt()
        # all bushings together: the free linear system's own limit, with no further factor (the
        # constraints only slow its modes; measured margin to divergence 2.7-2.9x on the paper's
        # material, > 3x on the default felt: docs/numerics.md)
        limits["bushings together"] = bushings.coupled_critical_dt()
    dt_stable = min(limits.values())
    warnings = []
    if sc.numerics.timestep_s == AUTO:
        dt = min(DT_MAX_S, dt_stable)
    else:
        dt = float(sc.numerics.timestep_s)
        if dt > dt_stable:
            worst = min(limits, key=limits.get)
            warnings.append(
                f"numerics.timestep_s = {dt:g} s exceeds the stability limit {dt_stable:.3g} s "
                f"(set by the {worst}); the run may diverge")
    return dt, limits, warnings


def build(sc: Scenario, *, energy: bool = False) -> Built:
    """Compile the scenario into a MuJoCo model.

    ``energy`` enables MuJoCo's potential/kinetic energy computation (for energy-balance checks).
    """
    q = sc.quilt
    profile = build_profile(sc.greenhouse, sc.base_dir)
    spec = mujoco.MjSpec()
    spec.modelname = "quiltroll"
    opt = spec.option
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.gravity = [0, 0, -9.81]
    opt.iterations = sc.numerics.solver_iterations
    # libccd, not MuJoCo's native CCD: native CCD lets long box fragments sink through the large
    # roof cylinder where the roll sits on a gentle slope (measured: 11 mm penetration after 0.1 s
    # with a 1.0 m quilt; 1.4 mm with libccd)
    if energy:
        opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    # a bad qpos, qvel or qacc must stop the run as diverged (engine), not reset it silently
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
    spec.compiler.autolimits = True
    solref = [sc.contact.timeconst_s, sc.contact.dampratio]

    double = sc.machine.layout == "double"
    _roof_geom(spec, profile, 0.5 * sc.greenhouse.length_m + 0.05, sc)
    # Initial layout: joint points on the roof offset by half a thickness + gap; the shaft sits on
    # the quilt's lower end (the layer to be wound lies between roll and roof), on its thickest column.
    h_max = q.thickness_m * float(column_scales(q)[0].max())
    end = _walk_chain(profile, 0.5 * h_max + GAP_M, sc.row_lengths_m)[-1]
    u_end0 = float(profile.project(end)[0])
    center0 = end + (0.5 * h_max + GAP_M + sc.shaft.radius_m) * profile.normal(u_end0)
    if double:
        _add_double_machine(spec, sc, profile, u_end0, center0, solref)  # first in the tree
    else:
        _add_shaft(spec, sc, center0, solref)
    names = _add_quilt(spec, sc, profile, solref)
    if not double:
        _add_drive(spec, sc)
    model = spec.compile()

    frag_body = np.vectorize(lambda n: model.body(n).id)(names).astype(int)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    bushings = _bushings(model, data, sc, frag_body)
    dt, limits, warnings = _timestep(sc, bushings)
    model.opt.timestep = dt
    _implicit_hinge_springs(model, dt)
    if q.n_columns == 1:
        # one chain of fragments: its mass matrix and contact Jacobian are dense (each fragment
        # hangs from all those above it), and MuJoCo's sparse path (chosen from nv >= 60) is the
        # slower one: 140 rows 9.1 against 20.8 ms a step (bench/NOTES.md)
        model.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    model.eq_solref[:] = [max(2 * dt, 0.002), 1.0]
    def qadr(name):
        return int(model.jnt_qposadr[model.joint(name).id])

    def dadr(name):
        return int(model.jnt_dofadr[model.joint(name).id])

    if double:
        ends = {side: ("site", model.site(f"end_{side}").id) for side in ("left", "right")}
        drives = {side: (model.actuator(f"drive_{side}").id, 1.0) for side in ("left", "right")}
        n_seg = sc.machine.shaft_segments
        twist = [dadr(f"twist_{i:02d}") for i in range(1, n_seg)]
        bend = [(dadr(f"bend_y_{i:02d}"), dadr(f"bend_z_{i:02d}")) for i in range(1, n_seg)]
    else:
        ends = {"mid": ("qpos", (qadr("shaft_y"), qadr("shaft_z")))}
        drives = {"mid": (model.actuator("drive").id, -1.0)}
        twist, bend = [], []
    felt = None
    if q.compression_modulus_Pa > 0:
        geoms = np.array([model.geom(f"geom_r{r:02d}_c{c:02d}").id for r in range(frag_body.shape[0])
                          for c in range(frag_body.shape[1])])
        felt = face_compliance(model, geoms, q.compression_modulus_Pa)
    return Built(model=model, spec=spec, profile=profile, frag_body=frag_body, bushings=bushings,
                 dt_s=dt, dt_limits_s=limits, shaft_center0=center0, u_end0_m=u_end0, warnings=warnings,
                 ends=ends, drives=drives, twist_dofs=twist, bend_dofs=bend, felt_compliance=felt)
