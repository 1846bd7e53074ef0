"""Simulation options: integrator, solver and flags, the automatic time step from the stiffest element."""

from __future__ import annotations

import math
from decimal import ROUND_FLOOR, Decimal

import mujoco

from quiltroll.bushing import BushingSet
from quiltroll.machine import TubeSection
from quiltroll.model.shaft import SHAFT_DAMP_S
from quiltroll.scenario import AUTO, Scenario

DT_MAX_S = 2.0e-3
"""Largest automatic time step [s]."""


DT_SAFETY = 0.5
"""Fraction of an explicit element's stability limit ``2/omega`` admitted as time step."""

DT_DIGITS = 3
"""Significant digits of the automatic time step (rounded down: :func:`round_down`)."""


def round_down(x: float, digits: int = DT_DIGITS) -> float:
    """``x`` > 0 rounded down (towards zero) to ``digits`` significant decimal digits, never above
    ``x``: 1.036317147904722e-3 -> 1.03e-3.

    The automatic step is the stability limit rounded so: the bushings' coupled limit comes from
    scipy's Lanczos iteration (``eigsh``), whose last bits depend on the BLAS kernels a processor
    gets and on OpenBLAS's thread count (the paper grid's 1.036317147904722 ms on 2 threads,
    ...7212 on 1, ...731 on another machine), and a step that differs in its last bits changes every
    later bit of a run. Rounded, both give 1.03 ms; only a limit within a few
    ulps of a 3-digit boundary could still round apart. The decimal of ``x``'s shortest repr is
    floored, so a limit that already has 3 digits (2.5e-3) keeps its value exactly, and the float
    nearest to a floored decimal is never above ``x`` (rounding to nearest is monotone)."""
    if not math.isfinite(x) or x <= 0:
        return x
    d = Decimal(repr(x))
    return float(d.quantize(Decimal(1).scaleb(d.adjusted() - digits + 1), rounding=ROUND_FLOOR))


def _timestep(sc: Scenario, bushings: BushingSet) -> tuple[float, dict[str, float], list[str]]:
    """Time step from the stiffest element; a warning if the user's step exceeds it."""
    # Largest admissible step of each element: explicit springs DT_SAFETY x 2/omega; soft
    # contacts timeconst/2 (below that MuJoCo silently stiffens them to 2 dt).
    shaft_inertia = TubeSection(sc.shaft.diameter_m, sc.shaft.inner_diameter_m).inertia_kgm2(
        sc.shaft.mass_kg, sc.greenhouse.length_m)[0]
    limits = {"contact (timeconst/2)": 0.5 * sc.contact.timeconst_s}
    if sc.machine.layout == "single":
        limits["drive servo"] = DT_SAFETY * 2.0 / math.sqrt(sc.drive.servo_kp_Nm_rad / shaft_inertia)
    else:
        limits["shaft joints (2 b/k)"] = 2.0 * SHAFT_DAMP_S
    if len(bushings):
        limits["bushing"] = DT_SAFETY * bushings.critical_dt()
        # all bushings together: the free linear system's own limit, with no further factor (the
        # constraints only slow its modes; measured margin to divergence 2.7-2.9x on the paper's
        # material, > 3x on the default felt: docs/numerics.md)
        limits["bushings together"] = bushings.coupled_critical_dt()
    dt_stable = min(limits.values())
    warnings = []
    if sc.numerics.timestep_s == AUTO:
        # rounded down to DT_DIGITS digits: the same step on every machine (round_down)
        dt = min(DT_MAX_S, round_down(dt_stable))
    else:
        dt = float(sc.numerics.timestep_s)
        if dt > dt_stable:
            worst = min(limits, key=limits.get)
            warnings.append(
                f"numerics.timestep_s = {dt:g} s exceeds the stability limit {dt_stable:.3g} s "
                f"(set by the {worst}); the run may diverge")
    return dt, limits, warnings


def set_options(spec: mujoco.MjSpec, sc: Scenario, energy: bool) -> None:
    """Integrator, gravity, solver iterations and flags of the model (``energy``: MuJoCo computes
    potential and kinetic energy)."""
    spec.modelname = "quiltroll"
    opt = spec.option
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.gravity = [0, 0, -9.81]
    opt.iterations = sc.numerics.solver_iterations
    opt.tolerance = sc.numerics.solver_tolerance
    # collisions by MuJoCo's native CCD (its default): against a roof cylinder it let long box
    # fragments sink where the roll sits on a gentle slope (11 mm after 0.1 s with a 1.0 m quilt,
    # 1.4 mm with libccd), hence the roof as a convex hull of facets (roof.py)
    set_friction(opt, sc.contact.cone, sc.contact.impratio, sc.numerics.noslip_iterations)
    if energy:
        opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    # a bad qpos, qvel or qacc must stop the run as diverged (engine), not reset it silently
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
    spec.compiler.autolimits = True


def set_friction(opt, cone: str, impratio: float, noslip_iterations: int) -> None:
    """The friction cone ("elliptic" or "pyramidal"), ``impratio`` and MuJoCo's noslip passes
    on the options ``opt`` (an ``MjSpec.option`` or an ``MjModel.opt``).

    MuJoCo's friction is soft: a contact below its friction limit creeps at a speed proportional
    to its friction rows' regularisation. An elliptic cone's friction rows are regularised
    ``impratio`` times less than its normal row, so they creep that much less, while the normal
    (the felt's compression, :mod:`quiltroll.felt_contact`) keeps its stiffness; a pyramidal
    cone's edge rows mix normal and friction, and the noslip pass did not hold a felt block at
    0.9 of its limit (docs/numerics.md, "Static friction"). The noslip pass runs with MuJoCo's
    islands off: with them MuJoCo 4.2 overflowed its stack on the roll-up."""
    opt.cone = (mujoco.mjtCone.mjCONE_ELLIPTIC if cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL)
    opt.impratio = impratio
    opt.noslip_iterations = noslip_iterations
    if noslip_iterations > 0:
        opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ISLAND


def finish_options(model: mujoco.MjModel, sc: Scenario, dt: float) -> None:
    """Options set on the compiled model once the time step is known."""
    if sc.quilt.n_columns == 1:
        # one chain of fragments: its mass matrix and contact Jacobian are dense (each fragment
        # hangs from all those above it), and MuJoCo's sparse path (chosen from nv >= 60) is the
        # slower one: 140 rows 9.1 against 20.8 ms a step (bench/NOTES.md)
        model.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    model.eq_solref[:] = [max(2 * dt, 0.002), 1.0]
