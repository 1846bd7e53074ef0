"""The quilt: the grid of fragments, hinged down each column, hung from the ridge, tied to the shaft;
the hinges' bending springs made implicit."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from quiltroll.geometry import RoofProfile
from quiltroll.model.bits import _EVEN, _ODD, _SHAFT, _WORLD, GAP_M
from quiltroll.model.pose import _frame, _quat, _walk_chain
from quiltroll.model.shaft import _shaft_segments
from quiltroll.grid import column_lengths_m, column_patch_kg_m2, column_scales
from quiltroll.scenario import Scenario

HARD_SOLIMP = [0.9999, 0.9999, 0.001, 0.5, 2.0]
"""Impedance of the roll core's hinge locks: near 1, so that the solver gives them the force the
load needs (MuJoCo's soft equalities are mass-normalised: at its default 0.9-0.95 the locks of light
fragments under the outer turn's pressure gave way by 0.1-0.37 rad, and the roll slipped)."""


def clamped_rows(lengths: np.ndarray, clamp_m: float) -> int:
    """Rows at the quilt's lower end (the last of ``lengths``) that lie wholly within ``clamp_m`` [m]
    of it: the clamp holds them on the shaft."""
    return int(np.searchsorted(np.cumsum(lengths[::-1]), clamp_m + 1e-12, side="right"))


def core_turns(sc: Scenario) -> float:
    """Turns under the roll's surface at which a wound row joins the roll's rigid core
    (:mod:`quiltroll.roll_core`; 0: no core): ``numerics.core_turns``, 0 where the clamp holds no
    whole row of some column (through the spherical tie alone a rigid core could turn about it)."""
    lengths = column_lengths_m(sc)
    if not all(clamped_rows(lengths[:, c], sc.quilt.clamp_length_m) for c in range(lengths.shape[1])):
        return 0.0
    return float(sc.numerics.core_turns)


def free_end(profile: RoofProfile, lengths: np.ndarray, n_clamp: int, offset_m: float) -> np.ndarray:
    """Where the laid part of a column (all but its ``n_clamp`` clamped rows) ends, at ``offset_m``
    above the roof: the shaft starts above it."""
    return _walk_chain(profile, offset_m, lengths[:len(lengths) - n_clamp])[-1]


def column_joints(profile: RoofProfile, lengths: np.ndarray, n_clamp: int, offset_m: float,
                  axis_yz: np.ndarray) -> np.ndarray:
    """Joint points (rows + 1, 2) of one column: the laid rows on the roof ``offset_m`` above it, then
    the ``n_clamp`` clamped rows as chords of the circle about the shaft's axis ``axis_yz`` through
    the laid part's end, wrapped the way the quilt winds (from the bottom round the downhill side)."""
    laid = _walk_chain(profile, offset_m, lengths[:len(lengths) - n_clamp])
    if n_clamp == 0:
        return laid
    start = laid[-1] - axis_yz
    rho = float(np.hypot(*start))
    theta0 = math.atan2(start[1], start[0])
    # the winding sense: the downhill tangent at the bottom of the shaft
    down = profile.downhill(float(profile.project(laid[-1])[0]))
    sense = 1.0 if start[0] * down[1] - start[1] * down[0] > 0 else -1.0
    turn = np.cumsum(2.0 * np.arcsin(np.minimum(lengths[len(lengths) - n_clamp:] / (2.0 * rho), 1.0)))
    angles = theta0 + sense * turn
    wrapped = axis_yz + rho * np.column_stack([np.cos(angles), np.sin(angles)])
    return np.vstack([laid, wrapped])


def _frame_facing(chord_yz: np.ndarray, centre_yz: np.ndarray, mid_yz: np.ndarray) -> np.ndarray:
    """Rotation matrix with local y along ``chord_yz`` and local z towards ``centre_yz`` (a clamped
    row: its upper face, the face the roll lies on, on the shaft), x = y x z."""
    y = np.array([0.0, chord_yz[0], chord_yz[1]])
    y /= np.linalg.norm(y)
    z = np.array([0.0, -y[2], y[1]])
    if z[1:] @ (centre_yz - mid_yz) < 0:
        z = -z
    return np.column_stack([np.cross(y, z), y, z])


def _add_quilt(spec: mujoco.MjSpec, sc: Scenario, profile: RoofProfile, solref: list[float],
               axis_yz: list[np.ndarray], planar: bool) -> tuple[np.ndarray, list]:
    """Fragment columns: chains hanging from the ridge, each tied to the shaft, its lowest
    ``quilt.clamp_length_m`` held on it (``axis_yz[c]``: the shaft's axis above column ``c``'s laid
    end); ``planar`` (:func:`planar_quilt`, decided once by the build): a hinge at the ridge and rods
    that collide as spheres. Returns the body names (rows, cols) and the fragment geoms' faces
    (name, area, half-depth)."""
    q = sc.quilt
    all_lengths = column_lengths_m(sc)
    nr, nc = all_lengths.shape
    lx = q.column_width_m
    h_scale, rho_scale = column_scales(q)
    patch = column_patch_kg_m2(q)
    names = np.empty((nr, nc), dtype=object)
    faces: list[tuple[str, float, float]] = []
    core = core_turns(sc) > 0
    x_cols = q.column_centres_m
    for c in range(nc):
        lengths = all_lengths[:, c]
        h = q.thickness_m * h_scale[c]
        n_clamp = clamped_rows(lengths, q.clamp_length_m)
        joints = column_joints(profile, lengths, n_clamp, 0.5 * h + GAP_M, axis_yz[c])
        frames = [_frame(joints[r + 1] - joints[r]) if r < nr - n_clamp else
                  _frame_facing(joints[r + 1] - joints[r], axis_yz[c], 0.5 * (joints[r] + joints[r + 1]))
                  for r in range(nr)]
        # bending rigidity of the quilt along the column, lumped into each hinge: a strip of width
        # lx bent over the distance of the two fragment centres, k = D lx / l [N m/rad]; at rest
        # flat (the laid quilt is bent to the roof's curvature by the angle between the chords)
        d_col = q.bending_rigidity_Nm * h_scale[c] ** 3
        x_c = x_cols[c]
        bits = _EVEN if c % 2 == 0 else _ODD
        parent = spec.worldbody
        for r in range(nr):
            ly = lengths[r]
            frag_mass = (q.dry_areal_density_kg_m2 * h_scale[c] * rho_scale[c] + q.added_load_kg_m2
                         + patch[c]) * lx * ly
            if r == 0:
                pos, quat = [x_c, joints[0][0], joints[0][1]], _quat(frames[0])
            else:
                rel = frames[r - 1].T @ frames[r]  # a turn about the hinge axis x
                pos, quat = [0.0, lengths[r - 1], 0.0], _quat(rel)
            body = parent.add_body(name=f"frag_r{r:02d}_c{c:02d}", pos=pos, quat=quat)
            if r == 0:
                body.add_joint(name=f"ridge_c{c:02d}", type=mujoco.mjtJoint.mjJNT_HINGE if planar else
                               mujoco.mjtJoint.mjJNT_BALL, axis=[1, 0, 0], damping=q.hinge_damping_Nms)
            else:
                body.add_joint(name=f"hinge_r{r:02d}_c{c:02d}", type=mujoco.mjtJoint.mjJNT_HINGE,
                               axis=[1, 0, 0], damping=q.hinge_damping_Nms,
                               stiffness=d_col * lx / (0.5 * (lengths[r - 1] + ly)),
                               springref=-math.atan2(rel[2, 1], rel[1, 1]))
            common = dict(contype=bits, conaffinity=_WORLD | _SHAFT | bits, solref=solref,
                          friction=[sc.contact.friction_quilt, 0.005, 0.0001],
                          rgba=[0.85, 0.55, 0.2, 1] if (r + c) % 2 else [0.75, 0.45, 0.15, 1])
            if q.fragment_shape == "box":
                body.add_geom(name=f"geom_r{r:02d}_c{c:02d}", type=mujoco.mjtGeom.mjGEOM_BOX,
                              size=[0.5 * lx, 0.5 * ly, 0.5 * h], pos=[0, 0.5 * ly, 0], mass=frag_mass, **common)
                faces.append((f"geom_r{r:02d}_c{c:02d}", lx * ly, 0.5 * h))
            else:
                _round_fragment(body, f"geom_r{r:02d}_c{c:02d}", lx, ly, h, frag_mass, common, faces, planar)
            names[r, c] = body.name
            parent = body
        if q.fragment_shape == "round":
            _exclude_overlapping(spec, names[:, c], lengths, h)
        if core:
            for r in range(1, nr):  # the roll core's hinge locks, switched on as rows join it
                spec.add_equality(name=f"core_lock_r{r:02d}_c{c:02d}", type=mujoco.mjtEq.mjEQ_JOINT,
                                  objtype=mujoco.mjtObj.mjOBJ_JOINT, name1=f"hinge_r{r:02d}_c{c:02d}", active=False,
                                  solimp=HARD_SOLIMP)
        if sc.machine.layout == "double":
            n_seg, seg = _shaft_segments(sc)
            shaft_body = f"shaft_s{min(int((x_c + 0.5 * sc.greenhouse.length_m) // seg), n_seg - 1):02d}"
        else:
            shaft_body = "shaft"
        eq = spec.add_equality(name=f"tie_c{c:02d}", type=mujoco.mjtEq.mjEQ_CONNECT,
                               objtype=mujoco.mjtObj.mjOBJ_BODY, name1=names[nr - 1, c], name2=shaft_body)
        eq.data[0:3] = [0.0, lengths[-1], 0.0]
        for r in range(nr - n_clamp, nr):
            # the clamp: each clamped row welded to the shaft where it lies (the relative pose of
            # the reference configuration: MuJoCo's, from a zero quaternion)
            weld = spec.add_equality(name=f"clamp_r{r:02d}_c{c:02d}", type=mujoco.mjtEq.mjEQ_WELD,
                                     objtype=mujoco.mjtObj.mjOBJ_BODY, name1=names[r, c], name2=shaft_body)
            weld.data[:] = 0.0
            weld.data[10] = 1.0  # torquescale
            # (MuJoCo's soft weld: with HARD_SOLIMP the clamp, stiff against the felt's
            # under-damped give under the shaft, set the laid quilt bouncing off the roof at the
            # start of Table 2 case 4 on 80 rows, a 74-102 N m spike; soft, it gives at most 0.9 mm
            # and about 1 deg over the default's roll-up)
            # and no contact with it (the chords' middles sit a sagitta l^2 / 8 rho nearer)
            spec.add_exclude(bodyname1=names[r, c], bodyname2=shaft_body)
    return names, faces


ROUND_SPACING = 1.0
"""Largest distance between the rods of a round fragment, in quilt thicknesses. A rod resting in
the groove of two rods ``s`` apart sits ``1 - sqrt(1 - (s / 2h)^2)`` of the thickness lower than
on a flat face: 13.4 % at ``s = h``, 3.2 % at ``h/2``. In the default's roll (70 graded rows, the
rods 0.7-1.0 h apart) the layers' contact normals lie 29 deg off the radial on average
(cos 0.872): the layers nest by 13 %, as much as the felt compresses them there (16.6 %). Refining
the spacing at 70 rows moved the 1 s peak from 14.85 to 15.84 (0.5 h) and 16.33 N m (0.25 h), the
mean from 10.05 to 10.42 and 10.68 N m; on 280 rows the rods are 0.3-0.5 h apart anyway
(docs/numerics.md, "The rods' spacing")."""


EXCLUDE_WITHIN = 1.25
"""Fragments of one column whose nearest rods lie less than this many thicknesses apart along the
quilt never collide: rods of fragments shorter than half the thickness overlap where they lie
(MuJoCo already skips a body's parent and children); wound, a layer meets the one below after a
turn, far beyond."""


def planar_quilt(sc: Scenario) -> bool:
    """True where the quilt moves in the cross-section only: the single layout's reduced round
    quilt, one column of full width whose every joint (the ridge's too) turns about the shaft's
    axis, on a shaft that slides in the cross-section and turns about its axis.

    Its rods then collide as spheres in the middle section, one contact point for each pair that
    touches (a capsule on a capsule or a facet gives two, at its ends, which in a plane carry the
    same force between them), and carry capsules that are only seen (``contype`` 0). The felt's
    stiffness is the pair's either way (:mod:`quiltroll.felt_contact`). Measured on the default's
    70 rows, back to back: the raw peak, 1 s peak and mean 0.4-0.6 % below the capsules', with half
    the contact points and 1.35x the speed (bench/NOTES.md)."""
    return sc.machine.layout == "single" and sc.quilt.n_columns == 1 and sc.quilt.fragment_shape == "round"


def rods(ly: float, h: float) -> int:
    """Rods of a round fragment ``ly`` long on a quilt ``h`` thick (:data:`ROUND_SPACING`)."""
    return max(1, math.ceil(ly / (ROUND_SPACING * h) - 1e-9))


def _exclude_overlapping(spec: mujoco.MjSpec, names, lengths: np.ndarray, h: float) -> None:
    """Exclude the contacts of fragments of one column closer than :data:`EXCLUDE_WITHIN` ``h``."""
    half_pitch = np.array([ly / (2 * rods(ly, h)) for ly in lengths])
    ends = np.concatenate([[0.0], np.cumsum(lengths)])
    for r in range(len(lengths)):
        for s in range(r + 2, len(lengths)):
            gap = ends[s] - ends[r + 1] + half_pitch[r] + half_pitch[s]
            if gap >= EXCLUDE_WITHIN * h:
                break
            spec.add_exclude(bodyname1=names[r], bodyname2=names[s])


def _round_fragment(body, name: str, lx: float, ly: float, h: float, mass: float, common: dict,
                    faces: list, planar: bool = False) -> None:
    """A fragment of rods: ``k = ceil(ly / (ROUND_SPACING h))`` capsules of radius ``h/2`` across the
    width, evenly along its length, carrying the slab's mass and inertia (``lx`` x ``ly`` x ``h``).
    A quilt of rods is smooth: no corner catches on a layer, however short the fragment. ``planar``
    (:func:`planar_quilt`): each rod collides as a sphere at its middle."""
    k = rods(ly, h)
    body.explicitinertial = True
    body.mass = mass
    body.ipos = [0.0, 0.5 * ly, 0.0]
    body.inertia = [mass * (ly * ly + h * h) / 12.0, mass * (lx * lx + h * h) / 12.0,
                    mass * (lx * lx + ly * ly) / 12.0]
    # the rods end half a thickness inside the column's edges: with their caps it is lx wide
    half = max(0.5 * (lx - h), 0.25 * lx)
    for j in range(k):
        gname = name if j == 0 else f"{name}_{j}"
        rod = dict(type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[0.5 * h, half, 0], pos=[0.0, (j + 0.5) * ly / k, 0.0],
                   quat=[math.sqrt(0.5), 0, math.sqrt(0.5), 0], mass=0.0)
        if planar:  # collides in the middle section (a sphere in group 3, not drawn); seen whole
            body.add_geom(name=gname, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.5 * h, 0, 0], pos=rod["pos"],
                          mass=0.0, group=3, **common)
            body.add_geom(name=f"{gname}_look", contype=0, conaffinity=0, rgba=common["rgba"], **rod)
        else:
            body.add_geom(name=gname, **rod, **common)
        faces.append((gname, lx * ly / k, 0.5 * h))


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
