"""The bushings deliver their stiffness: under a steady load each coordinate settles at F / K.

Two fragments of the default grid side by side (a two-column grid of one row): the left one is
fixed, the right one is free (6 dof) and joined to it by one lateral bushing. A constant force or
moment on the right fragment along one bushing axis must settle that coordinate at F / K (Hooke's
law; the force law of Eq. 1 is not retyped here), at the time step the model builder would choose
for this pair and at half of it, and for the default felt, the paper's E = 1.32 GPa and the paper's
literal K values. Before this test the linearly implicit update settled at F (1 + dt D w) / K.
"""

import math

import mujoco
import numpy as np
import pytest

from quiltroll import scenario_io
from quiltroll.bushing import BushingSet, stiffness_diagonal
from quiltroll.model.build import DT_MAX_S, DT_SAFETY, coordinate_inverse_mass, coupled_omega_max

MATERIALS = {
    "default felt": {},
    "paper E": {"youngs_modulus_Pa": 1.32e9, "bending_stiffness_Nm": "auto"},
    "paper literal K": {"stiffness_model": "paper"},
}


def _pair(quilt: dict):
    """The MuJoCo pair, its bushing (critically damped coordinates) and its automatic step."""
    # a pair of the paper's grid (35 uniform rows x 10 columns: 0.3 m x 8.6 cm fragments); the
    # default's reduced model has no bushings
    sc = scenario_io.default().replace(quilt={"grid": "full", "rows": 35, "row_grading": "uniform"} | quilt)
    q = sc.quilt
    lx, ly, h = q.column_width_m, float(sc.row_lengths_m[0]), q.thickness_m
    mass = q.areal_density_kg_m2 * lx * ly
    spec = mujoco.MjSpec()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0, 0, 0]
    for name, x, free in (("left", 0.0, False), ("right", lx, True)):
        body = spec.worldbody.add_body(name=name, pos=[x, 0, 0])
        if free:
            body.add_freejoint()
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[lx / 2, ly / 2, h / 2], mass=mass,
                      contype=0, conaffinity=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    bi, bj = np.array([model.body("left").id]), np.array([model.body("right").id])
    k = stiffness_diagonal(q.stiffness_model, q.youngs_modulus_Pa, q.poisson_ratio, lx, ly, h,
                           bending_modulus_Pa=12 * q.bending_rigidity_Nm / h**3)
    w = coordinate_inverse_mass(model, data, bi, bj)
    c = 2.0 * np.sqrt(k / w[0])  # critical damping of each coordinate: the load settles fast
    bushing = BushingSet(bi, bj, [[lx, 0, 0]], k, c, w)
    dt = min(DT_MAX_S, DT_SAFETY * bushing.critical_dt())
    return model, bushing, dt


def _settle(model, bushing, dt, component, load):
    """Deflection of ``component`` under a constant ``load`` [N or N m] on the free fragment."""
    model.opt.timestep = dt
    data = mujoco.MjData(model)
    j = bushing.bj[0]
    slowest = float(np.sqrt(bushing.k * bushing.w).min())
    for _ in range(int(math.ceil(12.0 / slowest / dt))):  # 12 time constants of the slowest
        mujoco.mj_step1(model, data)
        data.xfrc_applied[:] = 0.0
        bushing.add_to(data.xfrc_applied, data.xmat, data.xipos, data.cvel, data.subtree_com)
        data.xfrc_applied[j, component] += load  # world axes = the fixed fragment's axes
        mujoco.mj_step2(model, data)
    assert np.all(np.isfinite(data.qpos))
    return bushing.coordinates[0]


@pytest.mark.parametrize("material", list(MATERIALS))
@pytest.mark.parametrize("half_step", [False, True])
def test_static_load_deflects_each_component_by_f_over_k(material, half_step):
    model, bushing, dt = _pair(MATERIALS[material])
    dt = dt / 2 if half_step else dt
    for component in range(6):
        load = 1.0 if component < 3 else 0.01  # 1 N, 0.01 N m
        q = _settle(model, bushing, dt, component, load)
        # the fixed fragment's axes are the world's: the loaded coordinate is q[component]
        expected = load / bushing.k[0, component]
        assert q[component] == pytest.approx(expected, rel=1e-3), (material, dt, component)


def _chain(n_bodies: int, k_axial: float, mass: float):
    """``n_bodies`` free point-like boxes in a row along x, no gravity, joined by axial bushings."""
    spec = mujoco.MjSpec()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0, 0, 0]
    for i in range(n_bodies):
        body = spec.worldbody.add_body(name=f"b{i}", pos=[0.1 * i, 0, 0])
        body.add_freejoint()
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01], mass=mass, contype=0, conaffinity=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    bi = np.array([model.body(f"b{i}").id for i in range(n_bodies - 1)])
    k = np.zeros((n_bodies - 1, 6))
    k[:, 0] = k_axial
    return model, data, bi, bi + 1, k


def test_coupled_frequency_of_a_free_chain_by_hand():
    """Three equal masses on two springs: modes 0, k/m, 3 k/m (the middle mass carries both
    springs), where one coordinate alone gives 2 k/m."""
    k_ax, m = 1.0e4, 0.5
    model, data, bi, bj, k = _chain(3, k_ax, m)
    omega = coupled_omega_max(model, data, bi, bj, k)
    assert omega == pytest.approx(math.sqrt(3 * k_ax / m), rel=1e-6)
    w = coordinate_inverse_mass(model, data, bi, bj)
    assert np.sqrt(k[:, 0] * w[:, 0]).max() == pytest.approx(math.sqrt(2 * k_ax / m), rel=1e-6)


@pytest.mark.parametrize("factor, stable", [(0.97, True), (1.03, False)])
def test_coupled_limit_is_where_a_stepped_chain_turns_unstable(factor, stable):
    """A free chain of 8 masses stepped by MuJoCo with the bushings explicit: stable just below
    the coupled limit, unstable just above it (the per-coordinate limit is sqrt(2) too high)."""
    k_ax, m = 1.0e4, 0.5
    model, data, bi, bj, k = _chain(8, k_ax, m)
    c = 1e-4 * k  # light damping, proportional to stiffness
    bushing = BushingSet(bi, bj, np.tile([0.1, 0, 0], (len(bi), 1)), k, c,
                         coordinate_inverse_mass(model, data, bi, bj),
                         coupled_omega_rad_s=coupled_omega_max(model, data, bi, bj, k))
    assert bushing.critical_dt() > 1.3 * bushing.coupled_critical_dt()
    model.opt.timestep = factor * bushing.coupled_critical_dt()
    data = mujoco.MjData(model)
    data.qpos[0] += 1e-4  # a small stretch of the first spring: every mode is excited
    for _ in range(3000):
        mujoco.mj_step1(model, data)
        data.xfrc_applied[:] = 0.0
        bushing.add_to(data.xfrc_applied, data.xmat, data.xipos, data.cvel, data.subtree_com)
        mujoco.mj_step2(model, data)
    grew = not np.all(np.isfinite(data.qpos)) or np.abs(bushing.coordinates[:, 0]).max() > 1e-2
    assert grew is not stable
