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

import mujoco
import numpy as np

from quiltroll.felt_contact import face_compliance
from quiltroll.geometry import build_profile
from quiltroll.grid import column_lengths_m, column_scales
from quiltroll.model.bits import GAP_M
from quiltroll.model.built import Built
from quiltroll.model.bushings import _bushings, coordinate_inverse_mass, coupled_omega_max
from quiltroll.model.double import _add_double_machine
from quiltroll.model.options import DT_MAX_S, DT_SAFETY, _timestep, finish_options, set_options
from quiltroll.model.quilt import _add_quilt, _implicit_hinge_springs, clamped_rows, free_end, planar_quilt
from quiltroll.model.roof import _roof_geom
from quiltroll.model.shaft import _add_drive, _add_shaft, shaft_joint_stiffness
from quiltroll.scenario import Scenario

__all__ = ["Built", "DT_MAX_S", "DT_SAFETY", "build", "column_scales", "coordinate_inverse_mass",
           "coupled_omega_max", "shaft_joint_stiffness"]


def build(sc: Scenario, *, energy: bool = False) -> Built:
    """Compile the scenario into a MuJoCo model.

    ``energy`` enables MuJoCo's potential/kinetic energy computation (for energy-balance checks).
    """
    q = sc.quilt
    profile = build_profile(sc.greenhouse, sc.base_dir)
    spec = mujoco.MjSpec()
    set_options(spec, sc, energy)
    solref = [sc.contact.timeconst_s, sc.contact.dampratio]

    double = sc.machine.layout == "double"
    planar = planar_quilt(sc)
    _roof_geom(spec, profile, 0.5 * sc.greenhouse.length_m + 0.05, sc, solref, facets=planar)
    # Initial layout: joint points on the roof offset by half a thickness + gap; the shaft sits on
    # the quilt's lower end (the layer to be wound lies between roll and roof), on its thickest column.
    h_max = q.thickness_m * float(column_scales(q)[0].max())
    lengths = column_lengths_m(sc)
    # the shaft's axis above the laid end of the first and the last column (the clamped rows are
    # wrapped on it); u_ends where each quilt's end would lie, laid flat (its rolled length is 0 there)
    axis, u_ends, u_laid = [], [], []
    for c in sorted({0, lengths.shape[1] - 1}):
        n_clamp = clamped_rows(lengths[:, c], q.clamp_length_m)
        end = free_end(profile, lengths[:, c], n_clamp, 0.5 * h_max + GAP_M)
        u_free = float(profile.project(end)[0])
        u_laid.append(u_free)
        u_ends.append(u_free + float(lengths[len(lengths) - n_clamp:, c].sum()))
        axis.append(end + (0.5 * h_max + GAP_M + sc.shaft.radius_m) * profile.normal(u_free))
    # a quilt longer at one end (length_difference_m) starts the shaft skewed: its ends on the
    # straight line through the axis points of the outer columns, extrapolated half a column
    x_out = 0.5 * q.width_m - 0.5 * q.column_width_m
    half = 0.5 * sc.greenhouse.length_m
    # (equal outer columns: the straight shaft exactly as before, to the bit)
    if len(axis) == 2 and x_out > 0 and axis[0].tolist() != axis[1].tolist():
        mid, grad = 0.5 * (axis[0] + axis[1]), (axis[1] - axis[0]) / (2 * x_out)
        axis_ends = (mid - half * grad, mid + half * grad)
        u_mid, u_grad = 0.5 * (u_laid[0] + u_laid[-1]), (u_laid[-1] - u_laid[0]) / (2 * x_out)
        foot_u = (u_mid - half * u_grad, u_mid + half * u_grad)
    else:
        axis_ends, foot_u = (axis[0], axis[0]), (u_laid[0], u_laid[0])
    center0 = 0.5 * (axis_ends[0] + axis_ends[1])
    u_end0 = float(np.mean(u_ends))
    if double:
        _add_double_machine(spec, sc, profile, axis_ends, foot_u, solref)  # first in the tree
    else:
        _add_shaft(spec, sc, center0, solref, round_quilt=q.fragment_shape == "round")
    # the axis above each column (straight between the outer columns' axis points)
    x_cols = q.column_centres_m
    axis_cols = [axis_ends[0] + (x + half) / (2 * half) * (axis_ends[1] - axis_ends[0]) for x in x_cols]
    names, faces = _add_quilt(spec, sc, profile, solref, axis_cols, planar)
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
    finish_options(model, sc, dt)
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
        felt = face_compliance(model, faces, q.compression_modulus_Pa)
    return Built(model=model, spec=spec, profile=profile, frag_body=frag_body, bushings=bushings,
                 dt_s=dt, dt_limits_s=limits, shaft_center0=center0, u_end0_m=u_end0, warnings=warnings,
                 ends=ends, drives=drives, twist_dofs=twist, bend_dofs=bend, felt_compliance=felt)
