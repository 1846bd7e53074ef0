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
from quiltroll.scenario import Scenario

def column_scales(q) -> tuple[np.ndarray, np.ndarray]:
    """Thickness and density multipliers of each column: linear across the width, from
    ``1 + g/2`` at the left (-x) column to ``1 - g/2`` at the right, g the quilt's gradients."""
    x = (np.arange(q.n_columns) + 0.5) / q.n_columns - 0.5  # -0.5 .. 0.5 across the width
    return 1.0 - q.thickness_gradient * x, 1.0 - q.density_gradient * x


def column_lengths_m(sc: Scenario) -> np.ndarray:
    """Fragment lengths [m] of each column, (rows, columns): the scenario's rows scaled to the
    column's quilt length, ``length_m - d x`` with ``d`` = ``length_difference_m`` and ``x`` the
    column's centre across the width (-1/2 at the left end, 1/2 at the right)."""
    q = sc.quilt
    x = (np.arange(q.n_columns) + 0.5) / q.n_columns - 0.5
    return np.outer(sc.row_lengths_m, 1.0 - q.length_difference_m * x / q.length_m)


def column_patch_kg_m2(q) -> np.ndarray:
    """Areal mass [kg/m^2] the wet or snow patch adds to each column: ``patch_load_kg_m2`` times
    the share of the column's width inside the band ``patch_from_m``-``patch_to_m``."""
    lx = q.column_width_m
    left = np.arange(q.n_columns) * lx
    inside = np.clip(np.minimum(left + lx, q.patch_to_m) - np.maximum(left, q.patch_from_m), 0.0, None)
    return q.patch_load_kg_m2 * inside / lx


def _add_quilt(spec: mujoco.MjSpec, sc: Scenario, profile: RoofProfile, solref: list[float]) -> np.ndarray:
    """Fragment columns: chains hanging from the ridge, each tied to the shaft. Returns names (rows, cols)."""
    q = sc.quilt
    all_lengths = column_lengths_m(sc)
    nr, nc = all_lengths.shape
    lx = q.column_width_m
    h_scale, rho_scale = column_scales(q)
    patch = column_patch_kg_m2(q)
    names = np.empty((nr, nc), dtype=object)
    for c in range(nc):
        lengths = all_lengths[:, c]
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
            frag_mass = (q.dry_areal_density_kg_m2 * h_scale[c] * rho_scale[c] + q.added_load_kg_m2
                         + patch[c]) * lx * ly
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
