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
    """Eq. 2 on a b x h = 10 x 1 cm strip, L = 20 cm, with round numbers: E = 2.7 MPa and mu = 0.35
    give J = E / 2.7 = 1.0 MPa; a bending modulus E_b = 0.27 MPa gives G_b = 0.1 MPa. By hand:
    A = b h = 1e-3 m^2, I_y = b h^3/12 = 8.3333e-9 m^4 (out of plane), I_z = h b^3/12 = 8.3333e-7 m^4
    (in plane), torsion J_t = 3.12325e-8 m^4 (Saint-Venant's exact series for b/h = 10:
    (1/3) b h^3 (1 - 192/pi^5 (h/b) sum_odd tanh(n pi b/2h)/n^5) = (1/3) 1e-7 (1 - 0.627420 x 0.1 x
    1.0045238) = 3.12325e-8; Roark's formula in the code is within 0.5 % of it)."""
    L, b, h = 0.2, 0.1, 0.01
    k = bushing.stiffness_diagonal("rectangular", 2.7e6, MU, L, b, h, bending_modulus_Pa=2.7e5)
    assert k[0] == pytest.approx(13500.0, rel=1e-12)     # E A / L = 2.7e6 x 1e-3 / 0.2
    assert k[1] == pytest.approx(5000.0, rel=1e-12)      # J A / L = 1e6 x 1e-3 / 0.2
    assert k[2] == pytest.approx(5000.0, rel=1e-12)
    assert k[3] == pytest.approx(0.0156163, rel=5e-3)    # G_b J_t / L = 1e5 x 3.12325e-8 / 0.2
    assert k[4] == pytest.approx(0.01125, rel=1e-12)     # E_b I_y / L = 2.7e5 x 8.3333e-9 / 0.2
    assert k[5] == pytest.approx(11.25, rel=1e-12)       # E I_z / L = 2.7e6 x 8.3333e-7 / 0.2 (in plane: E)
    # without a bending modulus the out-of-plane terms take E (an isotropic plate: Eq. 2 as printed)
    iso = bushing.stiffness_diagonal("rectangular", 2.7e6, MU, L, b, h)
    assert iso[3] == pytest.approx(0.156163, rel=5e-3)   # J J_t / L = 1e6 x 3.12325e-8 / 0.2
    assert iso[4] == pytest.approx(0.1125, rel=1e-12)    # E I_y / L = 2.7e6 x 8.3333e-9 / 0.2
    np.testing.assert_array_equal(iso[[0, 1, 2, 5]], k[[0, 1, 2, 5]])


def _saint_venant_torsion_m4(b, h, terms=200):
    """Exact torsion constant of a solid rectangle (Timoshenko & Goodier, series over odd n)."""
    a, c = max(b, h), min(b, h)
    n = np.arange(1, 2 * terms, 2)
    return a * c**3 / 3 * (1 - 192 / math.pi**5 * (c / a) * np.sum(np.tanh(n * math.pi * a / (2 * c)) / n**5))


@pytest.mark.parametrize("aspect", [1.0, 1.5, 2.0, 4.0, 5.7, 10.0, 100.0])
def test_torsion_constant_against_the_saint_venant_series(aspect):
    # the code's closed form (Roark) against the exact series, a second method: within the 0.5 %
    # its docstring claims, either way round (b x h or h x b)
    exact = _saint_venant_torsion_m4(aspect * 0.01, 0.01)
    assert bushing.torsion_constant_rect_m4(aspect * 0.01, 0.01) == pytest.approx(exact, rel=5e-3)
    assert bushing.torsion_constant_rect_m4(0.01, aspect * 0.01) == pytest.approx(exact, rel=5e-3)


def test_torsion_constant_limits():
    # square section: J_t = 0.1406 a^4 (Roark, Table 10.7: 2.25 a'^4 with a' = a/2 -> 0.1406 a^4)
    assert bushing.torsion_constant_rect_m4(1.0, 1.0) == pytest.approx(0.1406, rel=5e-3)
    # very thin strip: J_t -> b h^3 / 3
    assert bushing.torsion_constant_rect_m4(1.0, 1e-3) == pytest.approx(1e-9 / 3, rel=1e-3)


def test_circular_section_by_hand_and_the_paper_inertia_discrepancy():
    """Eq. 2 as printed, circular section D = 2 cm, L = 0.3 m, the paper's E = 1.32 GPa, mu = 0.35
    (J = 0.488889 GPa). By hand: A = pi D^2/4 = 3.141593e-4 m^2, I = pi D^4/64 = 7.853982e-9 m^4
    = 7854 mm^4 (not the paper's 1.92 mm^4), polar moment pi D^4/32 = 1.570796e-8 m^4."""
    d, L = 0.02, 0.3
    k = bushing.stiffness_diagonal("circular", E, MU, L, 0.1, d)
    assert k[0] == pytest.approx(1.382301e6, rel=1e-6)   # E A / L = 1.32e9 x 3.141593e-4 / 0.3
    assert k[1] == pytest.approx(5.119632e5, rel=1e-6)   # J A / L = 4.88889e8 x 3.141593e-4 / 0.3
    assert k[2] == pytest.approx(5.119632e5, rel=1e-6)
    assert k[3] == pytest.approx(25.59816, rel=1e-6)     # J I_p / L = 4.88889e8 x 1.570796e-8 / 0.3
    assert k[4] == pytest.approx(34.55752, rel=1e-6)     # E I / L = 1.32e9 x 7.853982e-9 / 0.3
    assert k[5] == pytest.approx(34.55752, rel=1e-6)
    # a round section has no row length: b does not enter
    np.testing.assert_array_equal(bushing.stiffness_diagonal("circular", E, MU, L, 0.7, d), k)
    # torsion over bending of a round section is 2 J / E = 1/(1 + mu) = 0.741 whatever D and L: the
    # paper's literal 3920/5012.3 = 0.782 is not Eq. 2 (and its 1.92 mm^4 would be a round bar of
    # (64 x 1.92 / pi)^(1/4) = 2.50 mm, not 20 mm)
    assert k[3] / k[4] == pytest.approx(1 / 1.35, rel=1e-12)


def test_paper_literal_values_are_geometry_free_and_consistent_with_the_papers_material():
    """The "paper" option keeps the paper's printed numbers, whatever the fragment. Checked without
    retyping them, against what docs/paper.md (item 2) finds of them: their axial over shear ratio
    K11/K22 is Eq. 2's E/J = 2 (1 + mu) = 2.70 for the paper's mu = 0.35 (theirs 2.694), as
    every section of Eq. 2 gives it (both other options here); the three shear and bending entries
    are equal; the torsion entry is the smallest. A slipped digit in any of them breaks one."""
    ks = [bushing.stiffness_diagonal("paper", E, MU, length, b, h)
          for length, b, h in ((0.3, 0.1, 0.02), (0.05, 0.01, 0.015), (1.0, 0.5, 0.05))]
    for k in ks[1:]:
        np.testing.assert_array_equal(k, ks[0])
    k = ks[0]
    by_hand = 2.0 * (1.0 + 0.35)
    for model in ("circular", "rectangular"):
        eq2 = bushing.stiffness_diagonal(model, 1.32e9, 0.35, 0.3, 0.1, 0.02)
        assert eq2[0] / eq2[1] == pytest.approx(by_hand, rel=1e-12)
    assert k[0] / k[1] == pytest.approx(by_hand, rel=3e-3)
    assert k[1] == k[2] == k[4] == k[5]
    assert k[3] == min(k) and k[3] / k[4] == pytest.approx(0.782, abs=5e-4)  # docs/paper.md: "paper 0.782"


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


K6 = np.array([100.0, 200.0, 300.0, 4.0, 5.0, 6.0])
C6 = np.array([3.0, 5.0, 7.0, 0.2, 0.3, 0.4])
REST = np.array([0.3, 0.01, -0.005])  # j's rest offset in i's frame, off the x axis (a curved roof)


def _moving_pair(q_lin, q_rot, v_rel, w_rel):
    """Body i (id 1) in a general pose and motion; body j (id 2) displaced from its rest offset by
    ``q_lin`` (i's axes) and turned by the rotation vector ``q_rot`` (i's axes), moving relative to
    i with ``v_rel`` and ``w_rel`` (i's axes, the rates of those coordinates). The roots (ids 3, 4)
    have subtree COMs away from both bodies, so cvel's linear part is not a COM velocity.

    Returns ``at`` and the bushing set: ``at(t)`` is MuJoCo's ``(xmat, xipos, cvel, subtree_com)``
    at time ``t`` of the motion (t = 0: the pose above), cvel by central differences of the poses."""
    p_i0 = np.array([0.4, -0.2, 1.1])
    r_i0 = Rotation.from_rotvec([0.3, -0.5, 0.8])
    w_i, v_i = np.array([0.7, -0.4, 1.3]), np.array([0.2, 0.5, -0.3])  # world axes
    s_i, s_j = np.array([-0.6, 0.3, 0.9]), np.array([1.4, -0.8, 0.2])

    def state(t):
        r_i = Rotation.from_rotvec(w_i * t) * r_i0
        p_i = p_i0 + v_i * t
        p_j = p_i + r_i.apply(REST + np.asarray(q_lin) + np.asarray(v_rel) * t)
        r_j = r_i * Rotation.from_rotvec(np.asarray(w_rel) * t) * Rotation.from_rotvec(q_rot)
        xmat = np.zeros((5, 9))
        xmat[1], xmat[2] = r_i.as_matrix().reshape(-1), r_j.as_matrix().reshape(-1)
        xipos = np.zeros((5, 3))
        xipos[1], xipos[2] = p_i, p_j
        sub = np.zeros((5, 3))
        sub[3], sub[4] = s_i, s_j
        return xmat, xipos, sub

    def with_velocities(t, h=1e-6):
        """The state at ``t`` with cvel from central differences of the motion (world axes)."""
        xmat, xipos, sub = state(t)
        (ma, pa, _), (mb, pb, _) = state(t - h), state(t + h)
        cvel = np.zeros((5, 6))
        for body, root in ((1, 3), (2, 4)):
            turn = Rotation.from_matrix(mb[body].reshape(3, 3)) * Rotation.from_matrix(ma[body].reshape(3, 3)).inv()
            omega = turn.as_rotvec() / (2 * h)
            v_com = (pb[body] - pa[body]) / (2 * h)
            # cvel: [omega, velocity of the body's point at its root's subtree COM]
            cvel[body, :3] = omega
            cvel[body, 3:] = v_com + np.cross(omega, sub[root] - xipos[body])
        return xmat, xipos, cvel, sub

    bs = bushing.BushingSet([1], [2], [REST], K6, C6, np.ones((1, 6)), root_i=[3], root_j=[4])
    return with_velocities, bs


def test_asymmetric_load_balances_momentum_and_follows_eq1():
    """Both bodies in a general pose and motion, the bushing deformed and deforming in all six
    components at once (no load along one axis), anisotropic K and C. Momentum balance: the
    forces on i and j cancel and their moments about any common point cancel. The coordinates are
    the deformation the poses were built from (by scipy's rotations), and the force on j in i's
    axes is Eq. 1, -K q - C dq/dt, with the rates the motion was built with: the velocities handed
    to the code are central differences of the poses, at subtree COMs away from the bodies (no
    coordinate or velocity transform of the code is reused)."""
    q_lin, q_rot = np.array([0.004, -0.012, 0.007]), np.array([0.05, -0.03, 0.08])
    v_rel, w_rel = np.array([0.02, 0.05, -0.03]), np.array([0.4, -0.2, 0.3])
    at, bs = _moving_pair(q_lin, q_rot, v_rel, w_rel)
    xmat, xipos, cvel, sub = at(0.0)
    fi, ti, fj, tj = bs.wrench(xmat, xipos, cvel, sub)
    scale = np.abs(fj).max()
    assert scale > 1.0  # a real load: ~2.7 N
    np.testing.assert_allclose(fi + fj, 0.0, atol=1e-12 * scale)
    for point in (np.zeros(3), np.array([-3.0, 2.0, 0.5]), xipos[2]):
        moment = ti + tj + np.cross(xipos[1] - point, fi) + np.cross(xipos[2] - point, fj)
        np.testing.assert_allclose(moment, 0.0, atol=1e-11 * scale)
    # the coordinates: j's COM offset from rest in i's axes, and the rotation vector of R_i^T R_j
    np.testing.assert_allclose(bs.coordinates[0], np.concatenate([q_lin, q_rot]), atol=1e-12)
    # the force on j in i's axes: -K q - C dq/dt
    r_i = Rotation.from_matrix(xmat[1].reshape(3, 3))
    np.testing.assert_allclose(r_i.inv().apply(fj[0]), -K6[:3] * q_lin - C6[:3] * v_rel, rtol=1e-7)


def test_pure_rotation_deformation_gives_a_couple_of_eq1():
    """j at its rest offset and moving with i (no translational deformation, so no force and no
    lever arm), turned and turning relative to it: a pure couple, -K q - C w on j and its reverse
    on i, in i's axes (w: the relative angular velocity, from central differences of the poses)."""
    q_rot, w_rel = np.array([-0.06, 0.09, 0.04]), np.array([0.3, 0.5, -0.7])
    at, bs = _moving_pair(np.zeros(3), q_rot, np.zeros(3), w_rel)
    xmat, xipos, cvel, sub = at(0.0)
    fi, ti, fj, tj = bs.wrench(xmat, xipos, cvel, sub)
    np.testing.assert_allclose(fj, 0.0, atol=1e-9)
    r_i = Rotation.from_matrix(xmat[1].reshape(3, 3))
    # R_i^T R_j = exp(w_rel t) R(q_rot): its rate is w_rel in i's axes; here from the poses
    (ma, _, _, _), (mb, _, _, _) = at(-1e-6), at(1e-6)
    rel = [Rotation.from_matrix(m[1].reshape(3, 3)).inv() * Rotation.from_matrix(m[2].reshape(3, 3)) for m in (ma, mb)]
    w = (rel[1] * rel[0].inv()).as_rotvec() / 2e-6
    np.testing.assert_allclose(w, w_rel, rtol=1e-6)
    expected = r_i.apply(-K6[3:] * q_rot - C6[3:] * w)
    np.testing.assert_allclose(tj[0], expected, rtol=1e-6)
    np.testing.assert_allclose(ti[0], -expected, rtol=1e-6)


def test_elastic_bushing_does_no_work_around_a_closed_cycle():
    """A conservation law: an elastic bushing (C = 0) is a spring, so the work its wrench does on
    the bodies around any closed cycle of deformation is zero (it only stores energy). i is held in
    a general pose; j goes once round a loop in all six coordinates with different phases. Work by
    the trapezoidal rule over 4000 steps: f . dp + tau . dphi (dphi the world-frame turn of j).
    Bound 1e-3 of the stored energy: the rotational coordinate is a rotation vector, which a spring
    on it makes non-conservative only at O(|q_rot|^2) (<= 2.5e-3 at 0.05 rad; a wrench with the
    force's whole moment on i does 3e-5 of it here, and its work falls 16-fold per halving of the
    turn); the midpoint split of the force's moment, before issue 12, did 3.3 times the stored
    energy."""
    k = np.array([100.0, 200.0, 300.0, 4.0, 5.0, 6.0])
    bs = bushing.BushingSet([1], [2], [REST], k, np.zeros(6), np.ones((1, 6)))
    r_i = Rotation.from_rotvec([0.3, -0.5, 0.8])
    p_i = np.array([0.4, -0.2, 1.1])
    amp_lin, amp_rot = np.array([0.004, 0.01, 0.006]), np.array([0.03, 0.02, 0.04])
    phase_lin, phase_rot = np.array([0.0, 1.0, 2.0]), np.array([0.5, 2.5, 4.0])
    xmat, xipos = np.zeros((3, 9)), np.zeros((3, 3))
    xmat[1], xipos[1] = r_i.as_matrix().reshape(-1), p_i
    work, stored, prev = 0.0, 0.0, None
    for t in np.linspace(0.0, 2 * math.pi, 4001):
        r_j = r_i * Rotation.from_rotvec(amp_rot * np.cos(t + phase_rot))
        xipos[2] = p_i + r_i.apply(REST + amp_lin * np.sin(t + phase_lin))
        xmat[2] = r_j.as_matrix().reshape(-1)
        _, _, fj, tj = bs.wrench(xmat, xipos, np.zeros((3, 6)), xipos.copy())
        if prev is not None:
            dphi = (r_j * prev[1].inv()).as_rotvec()
            work += 0.5 * (fj[0] + prev[2]) @ (xipos[2] - prev[0]) + 0.5 * (tj[0] + prev[3]) @ dphi
        prev = (xipos[2].copy(), r_j, fj[0].copy(), tj[0].copy())
        stored = max(stored, bs.energy_J)
    assert stored > 1e-3
    assert abs(work) < 1e-3 * stored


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
