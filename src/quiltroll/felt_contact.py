"""Compressible quilt layers: each contact of a fragment is a spring of the felt's compression.

The felt stiffens as it is pressed (:mod:`quiltroll.felt_law`). Each contact uses the secant
``P(eps) / eps`` of that law at its current depth.

MuJoCo's soft contacts are mass-normalised: with one ``solref`` a light fragment is pressed in
deeper than a heavy one by the same load, so short rows sank into the roof and the roll (15 mm at
192 graded rows). Here a fragment of face area ``A`` and thickness ``h`` carries, on each of its
two faces, half the layer's compliance ``h / (2 E_c A)`` (``E_c`` the through-thickness
compression modulus, ``quilt.compression_modulus_Pa``): against a rigid surface (roof, ground,
shaft) the contact stiffness is ``2 E_c A / h``, between two layers the faces in series give
``E_c A / h`` for equal fragments. A layer squeezed between two rigid bodies, or a stack of
layers, compresses by ``h / E_c`` times the pressure per layer, as a felt of that modulus does.

Every step, between ``mj_step1`` and the constraint solve, the engine gives each contact point
its share of the pair's stiffness (``k / n`` for the ``n`` points MuJoCo made for that pair) in
MuJoCo's direct ``solref`` format with a constant impedance ``d``, and rebuilds the constraint
rows. At rest a pyramidal contact of ``2 (dim - 1)`` edge rows, each regularised by
``R = (1 - d)/d diagA`` (``diagA`` as MuJoCo adjusts it for the pyramid), carries a normal force
``2 (dim - 1) k r / R`` for the reference stiffness ``k = s / d``: so ``s = k_point (1 - d) diagA /
(2 (dim - 1))`` gives the normal stiffness ``k_point``; an elliptic cone's normal is its one row,
so there ``s = k_point (1 - d) diagA``, and its friction rows, regularised ``impratio`` times less,
do not change it (:func:`quiltroll.model.options.set_friction`). A stiffness beyond what the time step can
resolve (MuJoCo's rule: time constant ``>= 2 dt``, i.e. ``s <= 1/(2 dt)^2``) is capped there; the
count of capped contacts is reported.
"""

from __future__ import annotations

import mujoco
import numpy as np

from quiltroll.felt_law import secant_ratio

IMPEDANCE = 0.9
"""Constant impedance ``d`` of the felt contacts (MuJoCo's default ramps 0.9 -> 0.95)."""


class FeltContacts:
    """Per-contact stiffness from the felt's compression modulus.

    ``face_compliance`` (ngeom,) [m/N]: ``h / (2 E_c A)`` for each fragment geom, 0 for rigid
    geoms, at small strain; ``face_depth`` (ngeom,) [m] the half-thickness ``h / 2`` of each
    fragment geom (0 for rigid ones), over which a face's strain is measured; ``exponent`` the
    ``b`` of :func:`secant_ratio`; ``dt`` the time step [s]; ``dampratio`` of the contact springs.
    """

    def __init__(self, face_compliance: np.ndarray, face_depth: np.ndarray, exponent: float, dt: float,
                 dampratio: float):
        self.compliance = np.asarray(face_compliance, dtype=float)
        self.depth = np.asarray(face_depth, dtype=float)
        self.b = exponent
        self.s_max = 1.0 / (2.0 * dt) ** 2
        self.zeta = dampratio
        self.solimp = np.array([IMPEDANCE, IMPEDANCE, 0.001, 0.5, 2.0])
        self.capped = 0
        """Contact points whose stiffness the time step capped, summed over all steps."""
        self.points = 0
        """Contact points given a felt stiffness, summed over all steps."""

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Set each felt contact's solref and solimp and rebuild the constraint rows (after
        ``mj_step1``: collisions, rows and their ``diagA`` are there)."""
        ncon = data.ncon
        if ncon == 0:
            return
        con = data.contact
        geoms = con.geom[:ncon]
        comp = self.compliance[geoms].sum(axis=1)
        adr = con.efc_address[:ncon]
        felt = (comp > 0) & (adr >= 0)
        if felt.all():  # (usually: every contact has a fragment in it; no gather needed)
            idx = slice(None)
            npts = ncon
        else:
            idx = np.nonzero(felt)[0]
            npts = len(idx)
            if npts == 0:
                return
            geoms, comp, adr = geoms[idx], comp[idx], adr[idx]
        # the felt stiffens: the strain of the faces in contact is the depth over their depths
        strain = np.maximum(-con.dist[:ncon][idx], 0.0) / self.depth[geoms].sum(axis=1)
        comp = comp / secant_ratio(strain, self.b)
        # MuJoCo writes the points of one geom pair one after another: count each run of a pair
        # (one point a pair, as on the planar quilt's spheres, needs no count)
        key = geoms[:, 0] * model.ngeom + geoms[:, 1]
        new_pair = key[1:] != key[:-1]
        if not new_pair.all():
            starts = np.flatnonzero(np.concatenate([[True], new_pair]))
            runs = np.diff(np.append(starts, npts))
            comp = comp * np.repeat(runs, runs)
        k_point = 1.0 / comp
        dim = con.dim[:ncon][idx]
        # a pyramid's 2 (dim - 1) edge rows each carry the normal; an elliptic cone's normal row alone
        rows = np.where(dim > 1, 2 * (dim - 1), 1) if model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL else 1
        s = k_point * (1.0 - IMPEDANCE) * data.efc_diagA[adr] / rows
        over = s > self.s_max
        self.capped += int(over.sum())
        self.points += npts
        s = np.minimum(s, self.s_max)
        solref = con.solref[:ncon]
        solref[idx, 0] = -s
        solref[idx, 1] = -2.0 * self.zeta * np.sqrt(s)
        con.solimp[:ncon][idx] = self.solimp
        mujoco.mj_makeConstraint(model, data)
        mujoco.mj_projectConstraint(model, data)
        mujoco.mj_referenceConstraint(model, data)


def face_compliance(model: mujoco.MjModel, faces: list[tuple[str, float, float]],
                    modulus_Pa: float) -> tuple[np.ndarray, np.ndarray]:
    """Per geom: ``h / (2 E_c A)`` [m/N] and the face depth ``h / 2`` [m] of each fragment geom of
    ``faces`` (name, face area A [m^2], half-thickness [m]), 0 for the other geoms."""
    comp, depth = np.zeros(model.ngeom), np.zeros(model.ngeom)
    for name, area, half in faces:
        g = model.geom(name).id
        comp[g] = 2.0 * half / (2.0 * modulus_Pa * area)
        depth[g] = half
    return comp, depth
