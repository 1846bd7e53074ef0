"""Lateral bushings between adjacent fragments of one row (Eq. 1-2), in numpy.

Local bushing axes (those of fragment ``i``'s body frame): 1 = ``x`` along the shaft, from
fragment ``i`` to its neighbour ``j`` (the bushing's length ``L``); 2 = ``y`` down the roof (the
fragment's row length ``b``); 3 = ``z`` through the thickness ``h``.

Stiffness models (:func:`stiffness_diagonal`):

``rectangular`` (default, the physics): Eq. 2 with the fragment's real rectangular section
``b x h``: ``A = b h``, bending ``I_y = b h^3/12`` (out of plane), ``I_z = h b^3/12`` (in
plane), torsion ``J_t = beta(b/h) b h^3`` (Saint-Venant, thin-strip series), so
``K = [EA/L, GA/L, GA/L, G J_t/L, E I_y/L, E I_z/L]``.

``circular``: Eq. 2 as printed: circular section of diameter ``D = h``, ``A = pi D^2/4``,
``I = pi D^4/64``, ``K44 = 2 G I/L``.

``paper``: the paper's literal numbers (Section 2), independent of geometry:
``K11 = 13502.5``, ``K22 = K33 = K55 = K66 = 5012.3``, ``K44 = 3920`` (printed as N/m; the
rotational ones are taken as N m/rad). Eq. 2 does not reproduce them (see docs/paper.md).
"""

from __future__ import annotations

import math

import numpy as np

PAPER_K = np.array([13502.5, 5012.3, 5012.3, 3920.0, 5012.3, 5012.3])
"""The paper's literal bushing stiffness diagonal (Section 2), [N/m]x3, [N m/rad]x3."""


def shear_modulus_Pa(youngs_Pa: float, poisson: float) -> float:
    """Isotropic shear modulus :math:`J = E / (2 (1 + \\mu))` [Pa], Eq. 2."""
    return youngs_Pa / (2.0 * (1.0 + poisson))


def torsion_constant_rect_m4(b_m: float, h_m: float) -> float:
    """Saint-Venant torsion constant of a solid ``b x h`` rectangle [m^4].

    .. math:: J_t = a c^3 \\left[\\tfrac13 - 0.21\\tfrac{c}{a}\\left(1 - \\tfrac{c^4}{12 a^4}\\right)\\right]

    with ``a = max(b, h)``, ``c = min(b, h)`` (Roark, Table 10.7, case 4; error < 0.5 %).
    """
    a, c = max(b_m, h_m), min(b_m, h_m)
    return a * c**3 * (1.0 / 3.0 - 0.21 * (c / a) * (1.0 - c**4 / (12.0 * a**4)))


def stiffness_diagonal(model: str, youngs_Pa: float, poisson: float, length_m: float,
                       row_length_m: float, thickness_m: float) -> np.ndarray:
    """Diagonal of the 6x6 bushing stiffness ``K`` (Eq. 2) for one lateral bushing.

    ``length_m`` L is the centre distance of the two fragments along the shaft [m];
    ``row_length_m`` b their extent down the roof [m]; ``thickness_m`` h [m].
    Returns ``[K11, K22, K33]`` [N/m] and ``[K44, K55, K66]`` [N m/rad].
    """
    e, g, L = youngs_Pa, shear_modulus_Pa(youngs_Pa, poisson), length_m
    if model == "paper":
        return PAPER_K.copy()
    if model == "circular":
        d = thickness_m
        area = math.pi * d**2 / 4.0
        inertia = math.pi * d**4 / 64.0
        return np.array([e * area / L, g * area / L, g * area / L,
                         2.0 * g * inertia / L, e * inertia / L, e * inertia / L])
    if model == "rectangular":
        b, h = row_length_m, thickness_m
        area = b * h
        return np.array([e * area / L, g * area / L, g * area / L,
                         g * torsion_constant_rect_m4(b, h) / L,
                         e * b * h**3 / 12.0 / L, e * h * b**3 / 12.0 / L])
    raise ValueError(f"unknown stiffness model {model!r}")


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (np.cross's axis handling costs more at this size)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def rotation_vector(rel: np.ndarray) -> np.ndarray:
    """Rotation vectors [rad] of a stack of rotation matrices ``(n, 3, 3)`` (log map)."""
    tr = np.clip((np.einsum("nii->n", rel) - 1.0) * 0.5, -1.0, 1.0)
    ang = np.arccos(tr)
    w = np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0], rel[:, 1, 0] - rel[:, 0, 1]], axis=1)
    s = np.sin(ang)
    scale = np.where(s > 1e-9, ang / np.maximum(2.0 * s, 1e-300), 0.5)
    return w * scale[:, None]


class BushingSet:
    """All lateral bushings of the quilt, evaluated together.

    Parameters
    ----------
    body_i, body_j : int arrays (n,)
        MuJoCo body ids of the two fragments of each bushing (``j`` is ``i``'s neighbour in
        ``+x``).
    rest_offset : array (n, 3) [m]
        COM of ``j`` relative to COM of ``i`` at rest, in ``i``'s frame.
    k_diag, c_diag : arrays (6,) or (n, 6)
        Stiffness [N/m, N m/rad] and damping [N s/m, N m s/rad] diagonals (Eq. 1).
    inv_mass : array (n, 6)
        Effective inverse mass of each bushing coordinate [1/kg, 1/(kg m^2)] used by the
        linearly implicit update and for the explicit stability limit (:meth:`critical_dt`).
    preload : array (6,), optional
        ``F0`` of Eq. 1 [N, N m].
    root_i, root_j : int arrays (n,), optional
        Root body of each fragment's kinematic tree (MuJoCo's ``body_rootid``), the point about
        which ``cvel`` is expressed; default: each body is its own root.
    """

    def __init__(self, body_i, body_j, rest_offset, k_diag, c_diag, inv_mass, preload=None,
                 root_i=None, root_j=None):
        self.bi = np.asarray(body_i, dtype=int)
        self.bj = np.asarray(body_j, dtype=int)
        self.rest = np.asarray(rest_offset, dtype=float)
        n = len(self.bi)
        self.k = np.broadcast_to(np.asarray(k_diag, dtype=float), (n, 6)).copy()
        self.c = np.broadcast_to(np.asarray(c_diag, dtype=float), (n, 6)).copy()
        self.w = np.asarray(inv_mass, dtype=float)
        self.f0 = np.zeros(6) if preload is None else np.asarray(preload, dtype=float)
        self.root_i = self.bi.copy() if root_i is None else np.asarray(root_i, dtype=int)
        self.root_j = self.bj.copy() if root_j is None else np.asarray(root_j, dtype=int)
        self.energy_J = 0.0
        self.power_W = 0.0

    def __len__(self) -> int:
        return len(self.bi)

    def critical_dt(self) -> float:
        """Explicit stability limit :math:`2/\\omega_{max}`, :math:`\\omega^2 = K w` [s]."""
        if len(self) == 0:
            return math.inf
        omega2 = (self.k * self.w).max()
        return 2.0 / math.sqrt(omega2) if omega2 > 0 else math.inf

    def wrench(self, xmat, xipos, cvel, subtree_com, dt: float, implicit: bool):
        """Bushing forces for the current state.

        Inputs are MuJoCo's ``data.xmat`` (nbody, 9), ``data.xipos`` (COMs), ``data.cvel``
        (nbody, 6: [rot, lin] at the subtree COM of each body's root) and ``data.subtree_com``;
        the root of each bushing body is :attr:`root_i` / :attr:`root_j` (set by the model builder).
        Returns ``(force_i, torque_i, force_j, torque_j)`` in world axes at the COMs, and sets
        :attr:`energy_J` (stored elastic energy) and :attr:`power_W` (damping power, >= 0 dissipated).

        ``implicit``: linearly implicit (backward Euler) update of each coordinate with its
        effective inverse mass ``w``: ``f = -(K q + D v) / (1 + dt D w)``, ``D = C + dt K``.
        It reduces to Eq. 1 as ``dt^2 K w -> 0`` and stays stable for stiff ``K``.
        """
        bi, bj = self.bi, self.bj
        ri = xmat[bi].reshape(-1, 3, 3)
        rj = xmat[bj].reshape(-1, 3, 3)
        pi, pj = xipos[bi], xipos[bj]
        wi, wj = cvel[bi, :3], cvel[bj, :3]
        vi = cvel[bi, 3:] + _cross(wi, pi - subtree_com[self.root_i])
        vj = cvel[bj, 3:] + _cross(wj, pj - subtree_com[self.root_j])
        dp = pj - pi
        # Relative displacement and velocity of j's COM in i's frame, with i's frame rotation removed.
        d = np.einsum("nki,nk->ni", ri, dp) - self.rest
        v = np.einsum("nki,nk->ni", ri, vj - vi - _cross(wi, dp))
        rel = np.einsum("nki,nkl->nil", ri, rj)
        th = rotation_vector(rel)
        om = np.einsum("nki,nk->ni", ri, wj - wi)
        q = np.concatenate([d, th], axis=1)
        qd = np.concatenate([v, om], axis=1)
        if implicit:
            damp = self.c + dt * self.k
            f = -(self.k * q + damp * qd) / (1.0 + dt * damp * self.w) + self.f0
        else:
            f = -(self.k * q + self.c * qd) + self.f0
        self.energy_J = 0.5 * float(np.einsum("ni,ni,ni->", self.k, q, q))
        self.power_W = -float(np.einsum("ni,ni->", f - self.f0 + self.k * q, qd))
        # Wrench on j in world axes, applied at the midpoint of the two COMs; reaction on i.
        fw = np.einsum("nij,nj->ni", ri, f[:, :3])
        tw = np.einsum("nij,nj->ni", ri, f[:, 3:])
        half = 0.5 * dp
        force_j = fw
        torque_j = _cross(-half, fw) + tw
        force_i = -fw
        torque_i = _cross(half, -fw) - tw
        return force_i, torque_i, force_j, torque_j
