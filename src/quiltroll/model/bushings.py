"""The lateral bushings of each row and their dynamics: coordinate Jacobians, inverse masses, the
fastest coupled mode."""

from __future__ import annotations

import mujoco
import numpy as np

from quiltroll.bushing import BushingSet, stiffness_diagonal
from quiltroll.grid import column_lengths_m
from quiltroll.scenario import Scenario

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
    # each bushing on the section of its row, the mean length of the two fragments it joins (bi, bj
    # run row by row)
    lengths = column_lengths_m(sc)
    ly = 0.5 * (lengths[:, :-1] + lengths[:, 1:]).reshape(-1)
    k_diag = np.array([stiffness_diagonal(q.stiffness_model, q.youngs_modulus_Pa, q.poisson_ratio, lx, l, h,
                                          bending_modulus_Pa=12.0 * q.bending_rigidity_Nm / h**3) for l in ly])
    k_diag = k_diag.reshape(-1, 6)
    rest = np.einsum("nki,nk->ni", data.xmat[bi].reshape(-1, 3, 3), data.xipos[bj] - data.xipos[bi])
    w = coordinate_inverse_mass(model, data, bi, bj) if len(bi) else np.zeros((0, 6))
    omega = coupled_omega_max(model, data, bi, bj, k_diag) if len(bi) else 0.0
    return BushingSet(bi, bj, rest, k_diag, q.bushing_damping_s * k_diag, w,
                      root_i=model.body_rootid[bi], root_j=model.body_rootid[bj], coupled_omega_rad_s=omega)
