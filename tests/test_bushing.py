"""Eq. 1-2 bushings: stiffness from material and geometry, and the force law's invariants."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from quiltroll import bushing

E, MU = 1.32e9, 0.35  # Section 2


def test_shear_modulus_matches_paper():
    # J = E / (2 (1 + mu)) = 1.32e9 / 2.7 = 0.4889 GPa; the paper prints 0.49 GPa
    assert bushing.shear_modulus_Pa(E, MU) == pytest.approx(0.48889e9, rel=1e-4)


def test_rectangular_stiffness_by_hand():
    L, b, h = 0.3, 0.0857, 0.015
    k = bushing.stiffness_diagonal("rectangular", E, MU, L, b, h)
    g = E / 2.7
    assert k[0] == pytest.approx(E * b * h / L)                  # K11 = EA/L
    assert k[1] == k[2] == pytest.approx(g * b * h / L)          # K22 = K33 = JA/L
    assert k[4] == pytest.approx(E * b * h**3 / 12 / L)          # out-of-plane bending
    assert k[5] == pytest.approx(E * h * b**3 / 12 / L)          # in-plane bending
    # torsion of a thin strip (b/h = 5.7): J_t = b h^3 (1/3 - 0.21 h/b (1 - h^4/(12 b^4)))
    jt = b * h**3 * (1 / 3 - 0.21 * h / b * (1 - h**4 / (12 * b**4)))
    assert k[3] == pytest.approx(g * jt / L)


def test_torsion_constant_limits():
    # square section: J_t = 0.1406 a^4 (Roark, Table 10.7: 2.25 a'^4 with a' = a/2 -> 0.1406 a^4)
    assert bushing.torsion_constant_rect_m4(1.0, 1.0) == pytest.approx(0.1406, rel=5e-3)
    # very thin strip: J_t -> b h^3 / 3
    assert bushing.torsion_constant_rect_m4(1.0, 1e-3) == pytest.approx(1e-9 / 3, rel=1e-3)


def test_circular_formula_and_paper_inertia_discrepancy():
    d, L = 0.02, 0.3
    k = bushing.stiffness_diagonal("circular", E, MU, L, 0.1, d)
    inertia = math.pi * d**4 / 64  # = 7.854e-9 m^4 = 7854 mm^4, not the paper's 1.92 mm^4
    assert inertia == pytest.approx(7.854e-9, rel=1e-4)
    assert k[4] == pytest.approx(E * inertia / L)
    assert k[3] == pytest.approx(2 * E / 2.7 * inertia / L)


def test_paper_literal_values():
    k = bushing.stiffness_diagonal("paper", E, MU, 0.3, 0.1, 0.02)
    np.testing.assert_array_equal(k, [13502.5, 5012.3, 5012.3, 3920.0, 5012.3, 5012.3])


def _pair(displacement, rotvec, vel=(0, 0, 0), omega=(0, 0, 0)):
    """Two bodies 0.3 m apart in x; body j displaced and rotated from rest."""
    xmat = np.zeros((3, 9))
    xmat[1] = np.eye(3).reshape(-1)
    xmat[2] = Rotation.from_rotvec(rotvec).as_matrix().reshape(-1)
    xipos = np.array([[0, 0, 0], [0, 0, 0], [0.3, 0, 0]], dtype=float)
    xipos[2] += displacement
    cvel = np.zeros((3, 6))
    cvel[2, :3] = omega
    cvel[2, 3:] = vel
    root = xipos.copy()  # subtree COM of each body = its own COM (each its own root)
    return xmat, xipos, cvel, root


def _set(k=(100.0, 200.0, 300.0, 4.0, 5.0, 6.0), c=(0.0,) * 6):
    return bushing.BushingSet([1], [2], [[0.3, 0, 0]], np.array(k), np.array(c), np.ones((1, 6)))


def test_force_is_minus_k_r_and_balances_momentum():
    bs = _set()
    disp = np.array([0.01, -0.02, 0.005])
    rv = np.array([0.01, -0.02, 0.03])
    xmat, xipos, cvel, root = _pair(disp, rv)
    fi, ti, fj, tj = bs.wrench(xmat, xipos, cvel, root)
    np.testing.assert_allclose(fj[0], -np.array([100.0, 200.0, 300.0]) * disp)
    np.testing.assert_allclose(fi + fj, 0.0, atol=1e-12)
    # total moment about the origin vanishes (forces act at one point, couples are opposite)
    moment = ti[0] + tj[0] + np.cross(xipos[1], fi[0]) + np.cross(xipos[2], fj[0])
    np.testing.assert_allclose(moment, 0.0, atol=1e-12)
    assert bs.energy_J == pytest.approx(0.5 * (np.dot([100, 200, 300], disp**2) + np.dot([4, 5, 6], rv**2)), rel=1e-6)


def test_rigid_rotation_of_pair_gives_no_force():
    # both bodies rotated and moved together: no relative displacement, no damping force
    rot = Rotation.from_rotvec([0.0, 0.2, 0.4])
    bs = _set(c=(1.0,) * 6)
    xmat = np.zeros((3, 9))
    xmat[1] = xmat[2] = rot.as_matrix().reshape(-1)
    xipos = np.array([[0, 0, 0], [0, 0, 0], rot.apply([0.3, 0, 0])])
    omega = np.array([0.0, 0.0, 2.0])
    cvel = np.zeros((3, 6))
    cvel[1:, :3] = omega
    # cvel's linear part is the velocity of the point at the root (the origin here): 0 for a
    # rigid rotation about the origin; j's COM then moves with omega x p_j
    fi, ti, fj, tj = bs.wrench(xmat, xipos, cvel, np.zeros((3, 3)))
    np.testing.assert_allclose(fj, 0.0, atol=1e-12)
    np.testing.assert_allclose(tj, 0.0, atol=1e-12)


def _grows(k, c, w, dt, steps=4000):
    """Step one coordinate q'' = -w (k q + c q') as MuJoCo does with an explicit force
    (velocity first, then position) and say whether it blew up."""
    q, v = 1.0, 0.0
    for _ in range(steps):
        v += dt * w * (-k * q - c * v)
        q += dt * v
        if abs(q) > 1e3:
            return True
    return False


@pytest.mark.parametrize("c", [0.0, 0.05, 0.5])
def test_critical_dt_is_where_the_stepped_oscillator_turns_unstable(c):
    # the limit found by bisection on the stepped oscillator (a second method, no formula)
    k = (100.0, 200.0, 300.0, 4.0, 5.0, 6.0)
    w = np.array([[1.0, 1.0, 1.0, 2.0, 3.0, 40.0]])  # stiffest coordinate: K66 w = 240 (< 300)
    bs = bushing.BushingSet([1], [2], [[0.3, 0, 0]], np.array(k), np.full(6, c), w)
    lo, hi = 1e-4, 1.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        unstable = any(_grows(k[i], c, w[0, i], mid) for i in range(6))
        lo, hi = (lo, mid) if unstable else (mid, hi)
    assert bs.critical_dt() == pytest.approx(lo, rel=2e-3)
    if c == 0.0:  # undamped: 2 / sqrt(max K w) = 2 / sqrt(300)
        assert lo == pytest.approx(2 / math.sqrt(300.0), rel=2e-3)


def test_rotation_vector_roundtrip():
    rv = np.array([[0.1, -0.2, 0.3], [0.0, 0.0, 1e-12], [1.0, 2.0, -0.5]])
    mats = Rotation.from_rotvec(rv).as_matrix()
    np.testing.assert_allclose(bushing.rotation_vector(mats), rv, atol=1e-9)
