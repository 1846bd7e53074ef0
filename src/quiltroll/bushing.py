"""Lateral bushings between adjacent fragments of one row (Eq. 1-2), in numpy.

Local bushing axes (those of fragment ``i``'s body frame): 1 = ``x`` along the shaft, from
fragment ``i`` to its neighbour ``j`` (the bushing's length ``L``); 2 = ``y`` down the roof (the
fragment's row length ``b``); 3 = ``z`` through the thickness ``h``.

Stiffness models (:func:`stiffness_diagonal`):

``rectangular`` (default, the physics): Eq. 2 with the fragment's real rectangular section
``b x h``: ``A = b h``, bending ``I_y = b h^3/12`` (out of plane), ``I_z = h b^3/12`` (in
plane), torsion ``J_t = beta(b/h) b h^3`` (Saint-Venant, thin-strip series), so
``K = [EA/L, GA/L, GA/L, G_b J_t/L, E_b I_y/L, E I_z/L]``. A felt bends far more easily than its
tensile modulus says (its fibres slide), so the out-of-plane terms take a bending modulus
``E_b = 12 D / h^3`` from the measured rigidity D, and ``G_b = E_b / (2 (1 + mu))``; with
``E_b = E`` (an isotropic plate) this is Eq. 2 as the paper writes it.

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
                       row_length_m: float, thickness_m: float,
                       bending_modulus_Pa: float | None = None) -> np.ndarray:
    """Diagonal of the 6x6 bushing stiffness ``K`` (Eq. 2) for one lateral bushing.

    ``length_m`` L is the centre distance of the two fragments along the shaft [m];
    ``row_length_m`` b their extent down the roof [m]; ``thickness_m`` h [m];
    ``bending_modulus_Pa`` E_b of the out-of-plane terms (``rectangular`` only; default E).
    Returns ``[K11, K22, K33]`` [N/m] and ``[K44, K55, K66]`` [N m/rad].
    """
    e, g, L = youngs_Pa, shear_modulus_Pa(youngs_Pa, poisson), length_m
    e_b = e if bending_modulus_Pa is None else bending_modulus_Pa
    g_b = shear_modulus_Pa(e_b, poisson)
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
                         g_b * torsion_constant_rect_m4(b, h) / L,
                         e_b * b * h**3 / 12.0 / L, e * h * b**3 / 12.0 / L])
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
    tr = np.clip((rel[:, 0, 0] + rel[:, 1, 1] + rel[:, 2, 2] - 1.0) * 0.5, -1.0, 1.0)
    ang = np.arccos(tr)
    w = np.empty((len(rel), 3))
    w[:, 0] = rel[:, 2, 1] - rel[:, 1, 2]
    w[:, 1] = rel[:, 0, 2] - rel[:, 2, 0]
    w[:, 2] = rel[:, 1, 0] - rel[:, 0, 1]
    s = np.sin(ang)
    w *= np.where(s > 1e-9, ang / np.maximum(2.0 * s, 1e-300), 0.5)[:, None]
    return w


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
        Effective inverse mass of each bushing coordinate [1/kg, 1/(kg m^2)]: the diagonal of
        ``J M^-1 J^T`` for the coordinate's Jacobian ``J`` (the model builder computes it from
        MuJoCo's mass matrix), for the explicit stability limit (:meth:`critical_dt`).
    preload : array (6,), optional
        ``F0`` of Eq. 1 [N, N m].
    root_i, root_j : int arrays (n,), optional
        Root body of each fragment's kinematic tree (MuJoCo's ``body_rootid``), the point about
        which ``cvel`` is expressed; default: each body is its own root.
    coupled_omega_rad_s : float, optional
        Highest natural frequency [rad/s] of all coordinates together (the bushings share bodies),
        which :meth:`critical_dt` also honours; the model builder computes it.
    """

    def __init__(self, body_i, body_j, rest_offset, k_diag, c_diag, inv_mass, preload=None,
                 root_i=None, root_j=None, coupled_omega_rad_s: float = 0.0):
        self.bi = np.asarray(body_i, dtype=int)
        self.bj = np.asarray(body_j, dtype=int)
        if len(np.unique(self.bi)) != len(self.bi) or len(np.unique(self.bj)) != len(self.bj):
            raise ValueError("a body is the i (or the j) of two bushings: add_to() needs unique rows")
        self.rest = np.asarray(rest_offset, dtype=float)
        n = len(self.bi)
        self.k = np.broadcast_to(np.asarray(k_diag, dtype=float), (n, 6)).copy()
        self.c = np.broadcast_to(np.asarray(c_diag, dtype=float), (n, 6)).copy()
        self.w = np.asarray(inv_mass, dtype=float)
        self.coupled_omega = float(coupled_omega_rad_s)
        self.f0 = np.zeros(6) if preload is None else np.asarray(preload, dtype=float)
        self.root_i = self.bi.copy() if root_i is None else np.asarray(root_i, dtype=int)
        self.root_j = self.bj.copy() if root_j is None else np.asarray(root_j, dtype=int)
        self._q = np.zeros((n, 6))  # coordinates, rates and forces of the last wrench()
        self._qd = np.zeros((n, 6))
        self._f = np.zeros((n, 6))
        self._bij = np.concatenate([self.bi, self.bj])
        self._cols = np.empty((n, 3, 6))  # [rj | dp | v_rel | w_rel] columns, one transform
        self._fcols = np.empty((n, 3, 2))
        self._wi = np.empty((n, 6))
        self._wj = np.empty((n, 6))

    def __len__(self) -> int:
        return len(self.bi)

    def omega_rad_s(self) -> np.ndarray:
        """Natural frequency :math:`\\omega = \\sqrt{K w}` [rad/s] of each coordinate (n, 6)."""
        return np.sqrt(self.k * self.w)

    def critical_dt(self) -> float:
        """Explicit stability limit [s] of the stiffest coordinate.

        Each coordinate is a damped oscillator :math:`\\ddot q = -w (K q + C \\dot q)` stepped by
        MuJoCo's semi-implicit Euler with the force explicit: stable for
        :math:`\\omega\\,dt < 2 (\\sqrt{1 + \\zeta^2} - \\zeta)`, :math:`\\omega = \\sqrt{K w}`,
        :math:`\\zeta = C w / (2 \\omega)` (undamped: :math:`2/\\omega`). Bushings that share a
        body have faster modes together: :meth:`coupled_critical_dt`.
        """
        if len(self) == 0:
            return math.inf
        omega = self.omega_rad_s()
        live = omega > 0
        if not live.any():
            return math.inf
        zeta = self.c[live] * self.w[live] / (2.0 * omega[live])
        return float((2.0 * (np.sqrt(1.0 + zeta**2) - zeta) / omega[live]).min())

    def coupled_critical_dt(self) -> float:
        """Explicit stability limit [s] of the fastest mode of all bushings together (the
        criterion of :meth:`critical_dt` at :attr:`coupled_omega` with the largest damping ratio
        ``C / K``: exact for the linear, unconstrained system with damping proportional to
        stiffness, as the model builder sets); ``inf`` if no coupled frequency was given."""
        live = self.k > 0
        if self.coupled_omega <= 0 or not live.any():
            return math.inf
        z = float((self.c[live] / self.k[live]).max()) * self.coupled_omega / 2.0
        return 2.0 * (math.sqrt(1.0 + z * z) - z) / self.coupled_omega

    def stiffness_summary(self) -> dict:
        """Each component's stiffness (min, max over the bushings) and the fastest coordinate's
        frequency, for ``summary.json``: ``K11``-``K33`` [N/m], ``K44``-``K66`` [N m/rad]."""
        if len(self) == 0:
            return {"count": 0}
        lo, hi = self.k.min(axis=0), self.k.max(axis=0)
        omega = self.omega_rad_s()
        return {"count": len(self),
                **{f"K{i}{i}": [float(lo[i - 1]), float(hi[i - 1])] for i in range(1, 7)},
                "omega_max_rad_s": [float(x) for x in omega.max(axis=0)],
                "coupled_omega_max_rad_s": self.coupled_omega,
                "critical_dt_s": self.critical_dt(),
                "coupled_critical_dt_s": self.coupled_critical_dt()}

    @property
    def coordinates(self) -> np.ndarray:
        """Relative displacements [m] and rotations [rad] ``q`` (n, 6) of the last :meth:`wrench`."""
        return self._q.copy()

    @property
    def energy_J(self) -> float:
        """Elastic energy [J] stored in the bushings at the last :meth:`wrench` call."""
        return 0.5 * float(np.einsum("ni,ni,ni->", self.k, self._q, self._q))

    @property
    def power_W(self) -> float:
        """Power [W] dissipated by the bushings' damping at the last :meth:`wrench` call (>= 0)."""
        return -float(np.einsum("ni,ni->", self._f - self.f0 + self.k * self._q, self._qd))

    def wrench(self, xmat, xipos, cvel, subtree_com):
        """Bushing forces of Eq. 1 for the current state, ``f = -K q - C v + F0``.

        Inputs are MuJoCo's ``data.xmat`` (nbody, 9), ``data.xipos`` (COMs), ``data.cvel``
        (nbody, 6: [rot, lin] at the subtree COM of each body's root) and ``data.subtree_com``;
        the root of each bushing body is :attr:`root_i` / :attr:`root_j` (set by the model builder).
        Returns ``(force_i, torque_i, force_j, torque_j)`` in world axes at the COMs;
        :attr:`energy_J` (stored elastic energy) and :attr:`power_W` (damping power, >= 0
        dissipated) refer to this call.

        The forces are explicit in the step (MuJoCo integrates them with the rest of the applied
        forces), so a steady load ``F`` deflects each coordinate by exactly ``F / K``; the time
        step must stay below :meth:`critical_dt` (the model builder sees to it).
        """
        n = len(self.bi)
        # one gather for both bodies of every bushing: rows [0, n) are i, [n, 2n) are j
        mats = xmat[self._bij].reshape(-1, 3, 3)
        pos = xipos[self._bij]
        vel = cvel[self._bij]
        ri = mats[:n]
        pi, pj = pos[:n], pos[n:]
        wi, wj = vel[:n, :3], vel[n:, :3]
        dp = pj - pi
        cols = self._cols
        cols[:, :, :3] = mats[n:]
        cols[:, :, 3] = dp
        # velocity of j's COM relative to a point at it fixed to i (cvel is at each root's
        # subtree COM s): v_j - v_i - w_i x dp = v_lin,j + w_j x (p_j - s_j) - v_lin,i - w_i x (p_j - s_i)
        cols[:, :, 4] = (vel[n:, 3:] - vel[:n, 3:] + _cross(wj, pj - subtree_com[self.root_j])
                         - _cross(wi, pj - subtree_com[self.root_i]))
        cols[:, :, 5] = wj - wi
        # all of it in i's frame at once: ri^T [rj | dp | v | w]
        loc = np.matmul(ri.transpose(0, 2, 1), cols)  # (batched matmul: 5x faster than einsum here)
        q, qd = self._q, self._qd
        q[:, :3] = loc[:, :, 3] - self.rest
        q[:, 3:] = rotation_vector(loc[:, :, :3])
        qd[:, :3] = loc[:, :, 4]
        qd[:, 3:] = loc[:, :, 5]
        f = -(self.k * q + self.c * qd) + self.f0
        self._f = f
        # Wrench on j in world axes at its COM, where the translational coordinate is measured; the
        # reaction on i acts at the same point, so i also takes the force's moment dp x f. This
        # is the gradient of the elastic energy (a spring does no work around a closed cycle);
        # a split at the midpoint of the two COMs was not (issue 12).
        fc = self._fcols
        fc[:, :, 0] = f[:, :3]
        fc[:, :, 1] = f[:, 3:]
        world = np.matmul(ri, fc)
        fw = world[:, :, 0]
        tw = world[:, :, 1]
        return -fw, -_cross(dp, fw) - tw, fw, tw

    def add_to(self, xfrc, xmat, xipos, cvel, subtree_com) -> None:
        """Add the bushing wrenches of :meth:`wrench` to ``xfrc`` (MuJoCo's ``xfrc_applied``,
        (nbody, 6): force, torque), one row per body (each body is ``i`` of at most one bushing
        and ``j`` of at most one, so neither index set repeats)."""
        fi, ti, fj, tj = self.wrench(xmat, xipos, cvel, subtree_com)
        wi, wj = self._wi, self._wj
        wi[:, :3] = fi
        wi[:, 3:] = ti
        wj[:, :3] = fj
        wj[:, 3:] = tj
        xfrc[self.bi] += wi
        xfrc[self.bj] += wj
