"""The wound layers of the semi-analytic roll (:mod:`quiltroll.roll_model`): how thick each turn is
under the weight it carries and, where asked, under the tension the turns outside it were wound
with; and over what length the layers bridge the step of the quilt's start. Plain numpy (SI);
docs/roll_model.md derives them (issue 37 item 3).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np

from quiltroll import felt_law, theory
from quiltroll.roll_support import draping_length_m, layer_pressure_Pa, support

G = theory.G_M_S2

FIXED_POINT_TOL_M = 1e-12
"""The turns' radii under winding tension are iterated until no radius moves by more than this [m]."""

FIXED_POINT_STEPS = 60
"""Most iterations of that fixed point (it contracts by the felt's strain per radius, a few per cent)."""


def _tension(inp, n: int) -> float:
    t = inp.winding_tension_N_m
    return float(t[min(n, len(t) - 1)]) if t else 0.0


def compressed_layers(inp, turns: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The compressed spiral, layer by layer: for turns ``n = 0 .. turns-1`` the radius ``R_n`` [m] of
    the surface layer ``n`` is wound onto, its thickness ``h_n`` [m] and the quilt wound before it
    ``S_n`` [m]. A turn winds ``2 pi (R_n + h_n / 2)`` of quilt (its midline). A rigid quilt keeps ``h``.

    Each layer carries the weight inside it (shaft and inner layers) down to the roof, a turn-mean
    pressure :func:`layer_pressure_Pa` at its free midline ``R + h / 2``. With the winding tension
    ``inp.winding_tension_N_m`` (``T_j`` [N/m] for turn ``j``; none: weight only), the turns outside
    a turn press it as a stack of bands: half a roll's cut through its axis balances twice their
    tension against twice the pressure times the radius, so at turn ``m``'s midline ``rho_m`` the
    pressure is ``sum T_j / rho_m`` over the turns ``j`` outside it (a turn without tension of its
    own passes ``p r`` on unchanged), none relaxing; a turn is pressed through its thickness by
    half its own, ``T_m / (2 rho_m)``. While turn ``n`` winds, the turns completed before it press
    the ones inside them (the one winding only itself), so the inner turns are pressed thinner as
    turns are wound over them, and ``R_n`` is the surface as it is then: a fixed point in the radii,
    iterated. Each thickness follows the felt law (:func:`quiltroll.felt_law.strain`)."""
    h0, r0 = inp.thickness_m, inp.shaft_radius_m
    r, h, s = np.empty(turns), np.empty(turns), np.empty(turns + 1)
    s[0] = 0.0
    soft = math.isfinite(inp.compression_modulus_Pa)
    tension = np.array([_tension(inp, j) for j in range(turns)])
    thick = np.empty(0)
    for n in range(turns):
        if not soft:
            r[n], h[n] = r0 + n * h0, h0
            s[n + 1] = s[n] + 2.0 * math.pi * (r[n] + 0.5 * h0)
            continue
        inner = (inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * s[: n + 1]) * G
        # the turns m < j < n are complete and press turn m; the one winding presses only itself
        complete = np.concatenate([tension[:n], [0.0]])
        pull = np.cumsum(complete[::-1])[::-1] - complete + 0.5 * tension[: n + 1]
        thick = np.append(thick, h0)
        for step in range(FIXED_POINT_STEPS):
            surface = np.cumsum(np.concatenate([[r0], thick[:-1]]))
            weight = layer_pressure_Pa(inner, surface + 0.5 * h0, inp.width_m)
            pressed = weight + pull / (surface + 0.5 * thick) if tension.any() else weight
            new = h0 * (1.0 - felt_law.strain(pressed, inp.compression_modulus_Pa, inp.compression_exponent))
            moved = float(np.max(np.abs(new - thick)))
            thick = new
            if moved < FIXED_POINT_TOL_M or not tension.any():
                break
        else:
            warnings.warn(f"the wound turns' radii under winding tension moved {moved:.1e} m in the last of "
                          f"{FIXED_POINT_STEPS} iterations (turn {n})", RuntimeWarning, stacklevel=2)
        surface = np.cumsum(np.concatenate([[r0], thick[:-1]]))
        r[n], h[n] = float(surface[-1]), float(thick[-1])
        s[n + 1] = s[n] + 2.0 * math.pi * (r[n] + 0.5 * h[n])
    return r, h, s[:-1]


TENSION_POINTS = 16
"""Points along each turn over which its winding tension is averaged (the slope and weight vary
through it; a turn may cross the roof's foot)."""


def winding_tensions_N_m(inp, profile, turns: int) -> tuple[float, ...]:
    """The tension [N/m] each turn's layer enters the roll with: the pull that lifts the roll up
    the roof as it winds, ``T = (W + G_t) sin(a) + k W cos(a)`` over the width (the tension
    behind Eq. 13's torque; ``W`` the roll's weight, ``a`` the roof's slope at the contact and
    ``G_t`` the towed frames), averaged over the quilt the turn winds (:data:`TENSION_POINTS`),
    on the weight-only spiral."""
    _, _, s_n = compressed_layers(replace(inp, winding_tension_N_m=None), turns + 1)
    frac = (np.arange(TENSION_POINTS) + 0.5) / TENSION_POINTS
    s = s_n[:-1, None] + frac[None, :] * np.diff(s_n)[:, None]
    a = profile.slope_rad(np.clip(inp.quilt_length_m - s, 0.0, None))
    weight = (inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * s) * G
    pull = (weight + inp.towed_mass_kg * G) * np.sin(a) + inp.rolling_resistance_k * weight * np.cos(a)
    return tuple(float(v) for v in np.maximum(pull.mean(axis=1), 0.0) / inp.width_m)


def layer_drapes(inp, radius_m: np.ndarray, thickness_m: np.ndarray, wound_m: np.ndarray) -> np.ndarray:
    """Draping length [m] over the step in each turn (:func:`draping_length_m`): in turn ``n`` the
    quilt's start lies under ``n + 1`` layers (``inp.draping = "stack"``: they bend over it
    together, as a plate of ``(n + 1) D``; ``"layer"``: the outer one alone, ``D``), pressed down
    by the mean contact pressure of the roll's weight as it is at that turn (on level ground)
    across its patch (:func:`support`); ``inp.draping_length_m`` where given.

    ``inp.drape = "angle"``: a layer wound over the ramp beneath it follows that ramp, so the ramp
    keeps at least its angular width outward, ``L_n >= L_{n-1} R_n / R_{n-1}`` (the bending of the
    layers can only widen it further: the carried angle is the narrowest ramp the turn can have
    once the turn before had its)."""
    if inp.draping_length_m is not None:
        return np.full_like(radius_m, float(inp.draping_length_m))
    load = (inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * wound_m) * G / inp.width_m
    prev = np.concatenate([[0.0], thickness_m[:-1]])
    flat = support(radius_m, 0.0, 1.0, 0.0, -1.0, 0.0, load, thickness_m + prev, inp.compression_modulus_Pa,
                   inp.compression_exponent)
    # a rigid felt: the patch of a layer pressed flat, sqrt(8 R h) (a chord of depth h)
    patch = np.where(flat["half_width_m"] > 0, 2 * flat["half_width_m"], np.sqrt(8 * radius_m * thickness_m))
    layers = np.arange(1, len(radius_m) + 1) if inp.draping == "stack" else np.ones(len(radius_m))
    local = draping_length_m(inp.bending_rigidity_Nm * layers, thickness_m, inp.compression_modulus_Pa, thickness_m,
                             load / patch)
    if inp.drape != "angle" or len(local) == 0:
        return local
    angle = np.maximum.accumulate(local / radius_m)
    return angle * radius_m
