"""The semi-analytic roll: a roll-up and release integrated along the roof, with the layer's step and
the felt (issue 25). Plain numpy, no MuJoCo: a second method for the drive torque, converged by
construction, in well under a second.

docs/roll_model.md derives every term and states its assumptions. In short, at drive angle
``theta`` [rad] (the roll turned from the start) the drive torque [N m] that turns the roll
quasi-statically is the sum of

- ``lift``: ``W sin(a) r``, the weight ``W`` [N] of shaft, hung frames and wound quilt carried up
  the slope ``a`` as the roll travels ``r`` [m] per radian (``r``: the midline radius of the layer
  being wound, :func:`compressed_layers`); plus the frames it tows on rails, ``G_t sin(a) r``;
- ``rolling``: ``k W cos(a) r``, Eq. 13's rolling resistance;
- ``bending``: ``D L / (2 r)``, the quilt bent onto the roll (docs/paper.md, item 13);
- ``pickup``: ``rho L g cos(a) r^2``, the quilt lifted from the roof to the axis (item 14);
- ``curvature``: ``W sin(a) kappa Y r``, the axis riding on a wider arc than the contact on a
  convex roof of curvature ``kappa`` [1/m], ``Y`` [m] the axis's height above the roof (item 14);
- ``step``: ``N x_c``, the support ``N = W cos(a)`` sitting ``x_c`` [m] ahead of the axis while
  the roll climbs the step that the quilt's start makes once per turn (:func:`support`). Over a
  turn it does the work ``N h`` of lifting the axis by the layer's thickness; without the step
  (``step = False``) that work is spread evenly, ``N h / (2 pi)``.

With ``h -> 0``, ``D = 0`` and no lifts (``lifts = False``: no pickup, no curvature) this is Eq. 13.
A release runs the same path back: the conservative terms are the same functions of the state,
the rolling resistance changes sign (it then helps the drive hold the roll).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from quiltroll import felt_law, theory
from quiltroll.result import PEAK_WINDOW_S, smoothed

G = theory.G_M_S2

POINTS_PER_TURN = 720
"""Drive angles per turn of the roll [-] (0.5 deg): the 1 s peak moves by under 0.1 % when doubled
(tests/test_roll_model.py)."""

NEWTON_STEPS = 80
"""Most Newton steps of :func:`support`'s axis height (each kept inside a shrinking bracket)."""

NEWTON_TOL = 1e-10
"""The load the bed carries matches the roll's to this fraction (tests/test_roll_model.py)."""

SUPPORT_POINTS = 121
"""Points across the contact patch of :func:`support` (the patch and the step's ramp)."""

FLAT_POINTS = 61
"""Points across the patch of the round roll (no step within reach), for the sinkage and the axis's
height there."""

COMPONENTS = ("lift", "rolling", "bending", "pickup", "curvature", "step")
"""The torque's terms, each a channel ``torque_<name>_Nm``."""


@dataclass(frozen=True)
class RollInputs:
    """What the semi-analytic roll needs (SI; :meth:`from_scenario`).

    ``width_m`` quilt width along the shaft L [m]; ``quilt_length_m`` [m]; ``thickness_m`` free
    thickness of a layer h [m]; ``areal_density_kg_m2`` rho [kg/m^2]; ``shaft_mass_kg`` shaft plus
    what hangs on it [kg]; ``shaft_radius_m`` r0 [m]; ``towed_mass_kg`` frames towed on rails [kg];
    ``rolling_resistance_k`` k [-]; ``bending_rigidity_Nm`` D per width [N m];
    ``compression_modulus_Pa`` E_c [Pa] (``math.inf``: a rigid quilt); ``compression_exponent``
    b [-]; ``draping_length_m`` the length over which the layer covering the step bridges it [m]
    (None: :func:`draping_length_m`); ``draping`` what bends over the step: ``"stack"`` the
    layers wound over it so far, together (``n D`` for ``n`` layers, unbonded), or ``"layer"``
    the one being wound (``D``); ``drive_frame`` what the drive angle is measured against:
    ``"world"`` (as the simulation drives the shaft) or ``"track"`` (a motor frame that tilts
    with the roof's slope, as Eq. 13 counts it); ``bed`` the felt pressed under the roll: ``"outer"``
    the layer being wound and the roll's outer layer, ``"stack"`` every layer of the roll in series
    (as rigid fragments, which do not spread the load with depth, press them); ``speed_rad_s`` drive speed [rad/s]; ``start_s`` time of
    the start (half the speed ramp) [s]; ``stop_margin_m`` quilt left unwound [m]; ``lifts``
    whether the pickup and curvature lifts count; ``step`` whether the layer's step is climbed
    once per turn (else its work is spread evenly)."""

    width_m: float
    quilt_length_m: float
    thickness_m: float
    areal_density_kg_m2: float
    shaft_mass_kg: float
    shaft_radius_m: float
    rolling_resistance_k: float
    bending_rigidity_Nm: float
    compression_modulus_Pa: float
    compression_exponent: float
    speed_rad_s: float
    towed_mass_kg: float
    start_s: float
    stop_margin_m: float
    draping_length_m: float | None = None
    draping: str = "stack"
    drive_frame: str = "world"
    bed: str = "outer"
    lifts: bool = True
    step: bool = True

    def __post_init__(self):
        for name, allowed in (("draping", ("stack", "layer")), ("drive_frame", ("world", "track")),
                              ("bed", ("outer", "stack"))):
            if getattr(self, name) not in allowed:
                raise ValueError(f"RollInputs.{name} must be one of {allowed}; got {getattr(self, name)!r}")
        if not 0.0 <= self.stop_margin_m < self.quilt_length_m:
            raise ValueError(f"RollInputs.stop_margin_m must be in [0, {self.quilt_length_m}) m (the quilt's length); "
                             f"got {self.stop_margin_m}")

    @classmethod
    def from_scenario(cls, sc, **overrides) -> RollInputs:
        """The inputs of scenario ``sc``: Eq. 13's (:func:`quiltroll.theory.scenario_parameters`)
        plus the felt's. ``compression_modulus_Pa = 0`` (MuJoCo's contacts) is a rigid quilt."""
        from quiltroll.drive import RAMP_S

        p = theory.scenario_parameters(sc)
        q = sc.quilt
        ec = q.compression_modulus_Pa if q.compression_modulus_Pa > 0 else math.inf
        fields = dict(width_m=p["width_m"], quilt_length_m=q.length_m, thickness_m=p["thickness_m"],
                      areal_density_kg_m2=p["areal_density_kg_m2"], shaft_mass_kg=p["shaft_mass_kg"],
                      shaft_radius_m=p["shaft_radius_m"], towed_mass_kg=p["towed_mass_kg"],
                      rolling_resistance_k=sc.theory.rolling_resistance_k,
                      bending_rigidity_Nm=q.bending_rigidity_Nm, compression_modulus_Pa=ec,
                      compression_exponent=q.compression_exponent,
                      speed_rad_s=math.radians(sc.drive.speed_deg_s), start_s=0.5 * RAMP_S,
                      stop_margin_m=sc.numerics.stop_margin_m)
        return cls(**(fields | overrides))

    def rigid(self) -> RollInputs:
        """The same quilt with a rigid felt and a sharp step (``E_c -> inf``, ``L -> 0``)."""
        return replace(self, compression_modulus_Pa=math.inf, draping_length_m=0.0)


def draping_length_m(bending_rigidity_Nm, thickness_m, modulus_Pa: float, step_m, pressure_Pa):
    """Length [m] over which the layer wound over the step bridges it: the longer of two.

    - On the felt: the layer is a plate of rigidity ``D`` on the layer beneath, a Winkler
      foundation of stiffness ``E_c / h`` per area; its deflection dies out over
      ``pi / beta = pi (4 D h / E_c)^(1/4)`` (Hetenyi's beam on elastic foundation).
    - Lifted off: a plate pressed by ``p`` onto a base and lifted by ``s`` at one point leaves
      the base over ``(24 D s / p)^(1/4)`` (``p a / 2`` lifts it; moment-area:
      ``s = p a^4 / (24 D)``), whatever the base's stiffness.
    ``pressure_Pa`` is the contact pressure under the roll that presses the layer down."""
    d = bending_rigidity_Nm
    on_felt = math.pi * (4.0 * d * np.asarray(thickness_m) / modulus_Pa) ** 0.25 if math.isfinite(modulus_Pa) else 0.0
    p = np.asarray(pressure_Pa, dtype=float)
    lifted = np.where(p > 0, (24.0 * d * np.asarray(step_m) / np.where(p > 0, p, 1.0)) ** 0.25, 0.0)
    return np.maximum(on_felt, lifted)


def rigid_step_lever_m(radius_m, step_m):
    """How far ahead of the axis [m] a rigid roll of radius ``R`` first touches the corner of a
    step ``h`` higher than its bottom: ``sqrt((R + h)^2 - R^2) = sqrt(2 R h + h^2)``."""
    return np.sqrt(2.0 * radius_m * step_m + step_m**2)


def layer_pressure_Pa(inner_weight_N: float, radius_m: float, width_m: float) -> float:
    """Mean pressure [Pa] on a layer at ``radius_m`` that carries the weight inside it (shaft and
    inner layers) down to the roof: a pin in a bore, pressure ``p0 cos(phi)`` over the lower half
    with ``p0 = 2 W / (pi r L)``, averaged over the whole turn, ``2 W / (pi^2 r L)``."""
    return 2.0 * inner_weight_N / (math.pi**2 * radius_m * width_m)


def compressed_layers(inp: RollInputs, turns: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The compressed spiral, layer by layer: for turns ``n = 0 .. turns-1`` the radius ``R_n`` [m] of
    the surface layer ``n`` is wound onto, its thickness ``h_n`` [m] under :func:`layer_pressure_Pa`
    (the felt law, :func:`quiltroll.felt_law.strain`) and the quilt wound before it ``S_n`` [m].
    A turn winds ``2 pi (R_n + h_n / 2)`` of quilt (its midline). A rigid quilt keeps ``h``."""
    r = np.empty(turns + 1)
    h = np.empty(turns)
    s = np.empty(turns + 1)
    r[0], s[0] = inp.shaft_radius_m, 0.0
    for n in range(turns):
        if math.isfinite(inp.compression_modulus_Pa):
            inner = (inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * s[n]) * G
            p = layer_pressure_Pa(inner, r[n] + 0.5 * inp.thickness_m, inp.width_m)
            eps = felt_law.strain(p, inp.compression_modulus_Pa, inp.compression_exponent)
            h[n] = inp.thickness_m * (1.0 - float(eps))
        else:
            h[n] = inp.thickness_m
        r[n + 1] = r[n] + h[n]
        s[n + 1] = s[n] + 2.0 * math.pi * (r[n] + 0.5 * h[n])
    return r[:-1], h, s[:-1]


def _ramp(x):
    """Smooth step 0 -> 1 over ``x`` in (-1/2, 1/2) (a half sine); a sharp one at ``x = 0`` for L = 0."""
    return np.where(x <= -0.5, 0.0, np.where(x >= 0.5, 1.0, 0.5 * (1.0 + np.sin(np.pi * np.clip(x, -0.5, 0.5)))))


def _surface(psi, radius_m, step_m, step_psi, prev_m, prev_psi, drape_m):
    """Radius [m] of the roll's surface at angle ``psi`` ahead of its bottom: ``R`` between the
    last step (``prev_psi``, behind, ``prev_m`` lower before it) and the next (``step_psi``, ahead,
    ``step_m`` higher after it), each bridged over ``drape_m``."""
    if np.all(drape_m == 0.0):
        up = (psi >= step_psi).astype(float)
        down = (psi < prev_psi).astype(float)
    else:
        up = _ramp(radius_m * (psi - step_psi) / drape_m)
        down = 1.0 - _ramp(radius_m * (psi - prev_psi) / drape_m)
    return radius_m + step_m * up - prev_m * down


def support(radius_m, step_m, step_psi, prev_m, prev_psi, drape_m, load_N_m, foundation_m, modulus_Pa: float,
            exponent: float, points: int | None = None) -> dict[str, np.ndarray]:
    """Where the roof carries the roll (arrays of equal shape, one value per state).

    The roll's surface (:func:`_surface`) is pressed onto a felt foundation of free thickness
    ``foundation_m`` [m] (the layer being wound and the roll's outer layer) that pushes back with
    the felt law's pressure at the local strain (a Winkler bed, as in hydroelastic contact).
    The axis sinks until the pressure, integrated across the patch, carries ``load_N_m`` [N per
    metre of width]. A rigid felt (``modulus_Pa = inf``) carries it at the surface's lowest point.
    Returns ``x_c_m`` (centroid of the support ahead of the axis), ``half_width_m`` (half the
    patch's length along the roof), ``sinkage_m`` (the deepest compression) and ``rise_m`` (the
    axis's height above the foundation's free surface)."""
    shape = np.broadcast(radius_m, step_m, step_psi, prev_m, prev_psi, drape_m, load_N_m, foundation_m).shape
    a = [np.broadcast_to(np.asarray(v, dtype=float), shape).reshape(-1, 1)
         for v in (radius_m, step_m, step_psi, prev_m, prev_psi, drape_m, load_N_m, foundation_m)]
    r, hs, ps, hp, pp, dr, load, tf = a
    # how deep the axis sinks, at most: a linear bed (the felt stiffens) under a parabola,
    # load = (E_c / t_f) (4/3) e sqrt(2 R e)
    if math.isfinite(modulus_Pa):
        deep = np.minimum((0.75 * load * tf / (modulus_Pa * np.sqrt(2.0 * r))) ** (2.0 / 3.0), felt_law.MAX_STRAIN * tf)
    else:
        deep = 0.0
    reach = (np.sqrt(2.0 * r * (deep + hs + hp)) + dr) / r
    span = np.minimum(np.pi / 2, 1.2 * reach)
    u = np.linspace(-1.0, 1.0, points or SUPPORT_POINTS)[None, :]
    psi = span * u
    if not math.isfinite(modulus_Pa):
        # the lowest point, the step's corner included exactly
        psi = np.concatenate([psi, np.clip(ps, -span, span), np.clip(pp, -span, span)], axis=1)
    surf = _surface(psi, r, hs, ps, hp, pp, dr)
    low = surf * np.cos(psi)            # depth of the surface below the axis
    xi = surf * np.sin(psi)             # its distance ahead of the axis
    top = low.max(axis=1, keepdims=True)
    if not math.isfinite(modulus_Pa):
        j = np.argmax(low - 1e-15 * np.abs(psi), axis=1)[:, None]
        x_c = np.take_along_axis(xi, j, axis=1)
        zero = np.zeros_like(x_c)
        return {k: v.reshape(shape) for k, v in
                {"x_c_m": x_c, "half_width_m": zero, "sinkage_m": zero, "rise_m": top}.items()}
    dxi = np.gradient(xi, axis=1)

    def carried(y):
        eps = np.clip((low - y) / tf, 0.0, felt_law.MAX_STRAIN)
        p = felt_law.pressure_Pa(eps, modulus_Pa, exponent)
        # dP/d(eps) = E_c (1 - eps)^(-1/b - 1), where pressed
        slope = np.where(eps > 0, modulus_Pa * (1.0 - eps) ** (-1.0 / exponent - 1.0), 0.0)
        return p, (p * dxi).sum(axis=1, keepdims=True), -(slope * dxi).sum(axis=1, keepdims=True) / tf

    # Newton's method on the axis height, kept inside a shrinking bracket (bisection where it leaves it)
    hi, lo = top.copy(), top - felt_law.MAX_STRAIN * tf
    y = top - np.minimum(deep, 0.5 * tf)   # the linear bed's sinkage: Newton starts near the answer
    for _ in range(NEWTON_STEPS):
        _, f, df = carried(y)
        if np.all(np.abs(f - load) <= NEWTON_TOL * load):
            break
        over = f > load
        lo = np.where(over, y, lo)
        hi = np.where(over, hi, y)
        step = np.where(df < 0, (f - load) / np.where(df < 0, df, -1.0), 0.0)
        nxt = y - step
        y = np.where((nxt > lo) & (nxt < hi) & (df < 0), nxt, 0.5 * (lo + hi))
    p, f, _ = carried(y)
    x_c = (p * xi * dxi).sum(axis=1, keepdims=True) / np.maximum(f, 1e-300)
    pressed = p > 0
    half = 0.5 * (np.where(pressed, xi, -np.inf).max(axis=1, keepdims=True)
                  - np.where(pressed, xi, np.inf).min(axis=1, keepdims=True))
    return {k: v.reshape(shape) for k, v in
            {"x_c_m": x_c, "half_width_m": np.where(np.isfinite(half), half, 0.0), "sinkage_m": top - y,
             "rise_m": y}.items()}


def _curvature(profile, u_m: np.ndarray) -> np.ndarray:
    """Curvature ``d(slope)/du`` [1/m] of the roof at arc positions ``u_m`` (convex: > 0; 0 on the
    apron; the foot's kink is left out, as Eq. 13 leaves it)."""
    du = 1e-3
    k = (profile.slope_rad(u_m + du) - profile.slope_rad(u_m - du)) / (2 * du)
    on_roof = (u_m - du >= 0) & (u_m + du <= profile.roof_length_m)
    return np.where(on_roof, k, 0.0)


def layer_drapes(inp: RollInputs, radius_m: np.ndarray, thickness_m: np.ndarray, wound_m: np.ndarray) -> np.ndarray:
    """Draping length [m] over the step in each turn (:func:`draping_length_m`): in turn ``n`` the
    quilt's start lies under ``n + 1`` layers (``inp.draping = "stack"``: they bend over it
    together, as a plate of ``(n + 1) D``; ``"layer"``: the outer one alone, ``D``), pressed down
    by the mean contact pressure of the roll's weight as it is at that turn (on level ground)
    across its patch (:func:`support`); ``inp.draping_length_m`` where given."""
    if inp.draping_length_m is not None:
        return np.full_like(radius_m, float(inp.draping_length_m))
    load = (inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * wound_m) * G / inp.width_m
    prev = np.concatenate([[0.0], thickness_m[:-1]])
    flat = support(radius_m, 0.0, 1.0, 0.0, -1.0, 0.0, load, thickness_m + prev, inp.compression_modulus_Pa,
                   inp.compression_exponent)
    # a rigid felt: the patch of a layer pressed flat, sqrt(8 R h) (a chord of depth h)
    patch = np.where(flat["half_width_m"] > 0, 2 * flat["half_width_m"], np.sqrt(8 * radius_m * thickness_m))
    layers = np.arange(1, len(radius_m) + 1) if inp.draping == "stack" else np.ones(len(radius_m))
    return draping_length_m(inp.bending_rigidity_Nm * layers, thickness_m, inp.compression_modulus_Pa, thickness_m,
                            load / patch)


def midline_radius_m(inp: RollInputs, theta, turns: tuple | None = None) -> np.ndarray:
    """Radius [m] of the midline of the layer being wound at drive angle ``theta`` [rad]: on the
    surface at the roll's bottom, which steps up by a layer at whole turns over its draping length
    (``inp.step``), or grows evenly (the smooth spiral, without the step). ``turns``: the layers
    ``(R_n, h_n, S_n, L_n)`` if known."""
    theta = np.asarray(theta, dtype=float)
    r_n, h_n, _, d_n = turns or _layers(inp, theta)
    n = np.clip((theta // (2 * math.pi)).astype(int), 0, len(r_n) - 1)
    h = h_n[n]
    if not inp.step:
        return r_n[n] + h * (theta / (2 * math.pi) - n)
    h_prev = np.where(n > 0, h_n[np.maximum(n - 1, 0)], 0.0)
    step_psi = 2 * math.pi * (n + 1) - theta
    bottom = _surface(np.zeros_like(theta), r_n[n], h, step_psi, h_prev, step_psi - 2 * math.pi, d_n[n])
    return bottom + 0.5 * h


def _layers(inp: RollInputs, theta) -> tuple:
    turns = int(np.max(theta, initial=0.0) // (2 * math.pi)) + 2
    r_n, h_n, s_n = compressed_layers(inp, turns)
    return r_n, h_n, s_n, layer_drapes(inp, r_n, h_n, s_n)


def _drive_angle(inp: RollInputs, theta, kappa_r) -> np.ndarray:
    """The drive's angle [rad] at winding angles ``theta`` [rad] (the roll's turn against its contact's
    normal): the same on a track frame; against the world, plus the normal's turn, the integral of
    ``kappa r`` (``kappa_r``) over ``theta`` (the roof's foot is left out, as its curvature is)."""
    if inp.drive_frame != "world":
        return np.asarray(theta, dtype=float).copy()
    extra = np.concatenate([[0.0], np.cumsum(0.5 * (kappa_r[1:] + kappa_r[:-1]) * np.diff(theta))])
    return theta + extra


def state_torques(inp: RollInputs, theta, rolled_m, slope_rad, curvature_1_m=0.0) -> dict[str, np.ndarray]:
    """The torque's terms [N m] per radian of the drive (:data:`COMPONENTS`) and the roll's figures
    at given states: winding angle ``theta`` [rad] (the roll's turn against its contact's normal;
    the step passes the bottom at whole turns), quilt wound ``rolled_m``
    [m], slope ``slope_rad`` and curvature ``curvature_1_m`` [1/m] of the roof at the contact.
    Used on the model's own path (:func:`roll_up`) and on a simulation's records."""
    theta = np.asarray(theta, dtype=float)
    rolled = np.maximum(np.asarray(rolled_m, dtype=float), 0.0)
    a = np.broadcast_to(np.asarray(slope_rad, dtype=float), theta.shape)
    kappa = np.asarray(curvature_1_m, dtype=float)
    turns = _layers(inp, theta)
    r_n, h_n, _, d_n = turns
    n = np.clip((theta // (2 * math.pi)).astype(int), 0, len(r_n) - 1)
    phi = theta - 2 * math.pi * n
    r_surf, h, drape = r_n[n], h_n[n], d_n[n]
    h_prev = np.where(n > 0, h_n[np.maximum(n - 1, 0)], 0.0)
    weight = (inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * rolled) * G
    normal = weight * np.cos(a)
    load = normal / inp.width_m
    foundation = h + (h_prev if inp.bed == "outer" else r_surf - inp.shaft_radius_m)
    ec, b = inp.compression_modulus_Pa, inp.compression_exponent
    r = midline_radius_m(inp, theta, turns)
    # the patch without the step (cheaply, for the channels), and with it where a step is within reach
    flat = support(r_surf, 0.0, 1.0, 0.0, -1.0, 0.0, load, foundation, ec, b, points=FLAT_POINTS)
    x_c = np.zeros_like(r)
    half, sink, rise = flat["half_width_m"].copy(), flat["sinkage_m"].copy(), flat["rise_m"].copy()
    if inp.step:
        step_psi = 2 * math.pi * (n + 1) - theta
        # ahead, the raised surface meets the bed where it is within the sinkage plus a step of
        # it; behind, the lowered one only within the patch; each ramp reaches half a drape out
        ahead = 1.1 * (np.sqrt(2.0 * r_surf * (sink + h)) + 0.5 * drape) / r_surf
        behind = 1.1 * (half + 0.5 * drape) / r_surf + 1e-9
        near = (step_psi < ahead) | (step_psi - 2 * math.pi > -behind)
        if near.any():
            sup = support(r_surf[near], h[near], step_psi[near], h_prev[near], step_psi[near] - 2 * math.pi, drape[near],
                          load[near], foundation[near], ec, b)
            x_c[near], half[near], sink[near], rise[near] = sup["x_c_m"], sup["half_width_m"], sup["sinkage_m"], sup["rise_m"]
        step = normal * x_c
    else:
        step = normal * h / (2 * math.pi)
    # the axis above the roof: above the bed's free surface, plus the layer being wound on the roof
    # (it rises through a climb while the surface at the bottom is still the lower one)
    height = rise + h if inp.step else r + 0.5 * h
    psi_c = np.arcsin(np.clip(x_c / r, -1.0, 1.0))
    lifts = 1.0 if inp.lifts else 0.0
    # per radian of the drive: on a convex roof the roll turns against the world by 1 + kappa r
    # radians for each it winds (its contact's normal turns with it, kappa ds)
    per = 1.0 / (1.0 + kappa * r) if inp.drive_frame == "world" else 1.0
    return {
        "lift": per * (weight + inp.towed_mass_kg * G) * np.sin(a) * r,
        "rolling": per * inp.rolling_resistance_k * normal * r,
        "bending": per * inp.width_m * inp.bending_rigidity_Nm / (2.0 * r),
        # the layer being wound, an arc of the turn's angle phi up the roll's back from where the
        # quilt meets the roll (the support's point, psi_c ahead of the bottom): its weight's moment
        # about the axis (a full turn is balanced; over a turn it lifts the quilt from the roof to
        # the axis, rho L g r^2 cos a)
        "pickup": per * lifts * inp.areal_density_kg_m2 * inp.width_m * G * r**2
                  * (np.cos(psi_c + a) - np.cos(phi - psi_c - a)),
        "curvature": per * lifts * weight * np.sin(a) * kappa * height * r,
        "step": per * step,
        "radius_m": r,
        "support_offset_m": x_c if inp.step else np.zeros_like(r),
        "drape_m": drape,
        "half_width_m": half,
        "sinkage_m": sink,
        "normal_N": normal,
    }


def _winding(inp: RollInputs, points_per_turn: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Winding angles [rad] on an even grid over the turns a roll-up needs, the midline radius [m]
    at each and the quilt wound by then [m] (the integral of that radius: layer by layer, the
    step's ramp included), and the length the roll-up winds [m]. The grid runs on to the end of
    the turn in which that length is reached."""
    end = inp.quilt_length_m - inp.stop_margin_m
    turns = 4
    while True:
        _, _, s_n = compressed_layers(inp, turns)
        if s_n[-1] > end:
            break
        turns *= 2
    n_turn = int(np.searchsorted(s_n, end))  # turns needed, about
    theta = np.linspace(0.0, 2 * math.pi * n_turn, n_turn * points_per_turn + 1)
    r = midline_radius_m(inp, theta)
    wound = np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(theta))])
    return theta, r, wound, end


def roll_up(inp: RollInputs, profile, *, release: bool = False, points_per_turn: int = POINTS_PER_TURN
            ) -> dict[str, np.ndarray]:
    """Channels of a quasi-static roll-up (and, with ``release``, the release back down) along
    ``profile`` (a :class:`quiltroll.geometry.RoofProfile`), like a simulation's: ``t_s``, ``phase``
    (0 up, 1 down), ``torque_Nm`` (winding positive), ``rolled_length_m``, ``roll_radius_m``,
    ``slope_deg``, ``shaft_angle_deg``, ``theory_torque_Nm`` (Eq. 13 at the same rolled length and
    slope), the terms ``torque_<name>_Nm``, ``contact_half_width_m``, ``sinkage_m``, ``drape_m``.

    The wound length is the integral of the midline radius (:func:`midline_radius_m`) over the
    drive angle; the slope and curvature are the roof's where that much quilt has been wound."""
    theta, r, rolled, end = _winding(inp, points_per_turn)
    keep = rolled <= end + 1e-12
    keep[int(np.argmax(~keep)) if (~keep).any() else len(keep) - 1] = True  # the first point past the end
    theta, rolled, r = theta[keep], rolled[keep], r[keep]
    kappa = _curvature(profile, inp.quilt_length_m - rolled)
    drive = _drive_angle(inp, theta, kappa * r)
    if inp.drive_frame == "world":
        # evenly spaced in the drive's angle (so in time), as a run's records are
        drive_even = np.linspace(0.0, drive[-1], len(drive))
        theta = np.interp(drive_even, drive, theta)
        rolled = np.interp(drive_even, drive, rolled)
        drive = drive_even
    u = inp.quilt_length_m - rolled
    slope = profile.slope_rad(u)
    kappa = _curvature(profile, u)
    terms = state_torques(inp, theta, rolled, slope, kappa)
    up = sum(terms[c] for c in COMPONENTS)
    eq13 = theory.drive_torque_Nm(rolled, slope, width_m=inp.width_m, areal_density_kg_m2=inp.areal_density_kg_m2,
                                  shaft_mass_kg=inp.shaft_mass_kg, shaft_radius_m=inp.shaft_radius_m,
                                  thickness_m=inp.thickness_m, k=inp.rolling_resistance_k,
                                  towed_mass_kg=inp.towed_mass_kg)
    t = inp.start_s + drive / inp.speed_rad_s
    ch = {"t_s": t, "phase": np.zeros_like(t), "torque_Nm": up, "rolled_length_m": rolled,
          "roll_radius_m": terms["radius_m"], "slope_deg": np.degrees(slope), "shaft_angle_deg": np.degrees(drive),
          "winding_angle_deg": np.degrees(theta),
          "theory_torque_Nm": eq13,
          **{f"torque_{c}_Nm": terms[c] for c in COMPONENTS},
          "contact_half_width_m": terms["half_width_m"], "sinkage_m": terms["sinkage_m"], "drape_m": terms["drape_m"],
          "support_offset_m": terms["support_offset_m"]}
    if not release:
        return ch
    back = {k: v[::-1].copy() for k, v in ch.items()}
    back["t_s"] = t[-1] + (t[-1] - t[::-1]) + 2 * inp.start_s
    back["phase"][:] = 1.0
    # rolling resistance now helps the drive hold the roll back
    back["torque_Nm"] = back["torque_Nm"] - 2.0 * back["torque_rolling_Nm"]
    back["torque_rolling_Nm"] = -back["torque_rolling_Nm"]
    return {k: np.concatenate([ch[k], back[k]]) for k in ch}


def _peak_1s(ch: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], int, float]:
    """The roll-up's channels, the index of its 1 s peak and that peak [N m]."""
    up = ch["phase"] == 0
    cu = {k: v[up] for k, v in ch.items()}
    one = smoothed(cu, PEAK_WINDOW_S)
    j = int(np.argmax(one))
    return cu, j, float(one[j])


def summarize(ch: dict[str, np.ndarray]) -> dict:
    """The figures a run reports, from the model's channels: ``peak_Nm`` and ``peak_1s_Nm`` (with
    its time, slope and the roll's radius there), ``mean_torque_Nm``, ``rms_torque_Nm`` over the
    roll-up; with a release, ``holding_Nm`` (the largest 1 s mean while releasing) and
    ``holding_at_rest_Nm`` (the conservative torque alone, no rolling resistance)."""
    up = ch["phase"] == 0
    cu, j, peak = _peak_1s(ch)
    tq = cu["torque_Nm"]
    out = {"peak_Nm": float(tq.max()), "peak_1s_Nm": peak, "t_at_peak_1s_s": float(cu["t_s"][j]),
           "slope_at_peak_1s_deg": float(cu["slope_deg"][j]), "radius_at_peak_1s_m": float(cu["roll_radius_m"][j]),
           "mean_torque_Nm": float(tq.mean()),
           "rms_torque_Nm": float(np.sqrt(np.mean(tq**2))), "max_theory_torque_Nm": float(cu["theory_torque_Nm"].max()),
           "mean_ratio_to_theory": float(tq.mean() / cu["theory_torque_Nm"].mean()),
           "t_wound_s": float(cu["t_s"][-1])}
    down = ~up
    if down.any():
        cd = {k: v[down] for k, v in ch.items()}
        out["holding_Nm"] = float(smoothed(cd, PEAK_WINDOW_S).max())
        out["holding_at_rest_Nm"] = float((cd["torque_Nm"] - cd["torque_rolling_Nm"]).max())
    return out


def quasi_static(inp: RollInputs, ch: dict[str, np.ndarray]) -> dict:
    """Whether the quasi-static model holds at the drive's speed ``omega``.

    ``climb_s``: how long the climb of a step lasts at the roll-up's 1 s peak, ``(2 b + L) / (omega R)``
    (``b`` the patch's half-width, ``L`` the draping length; a rigid quilt: the longer of ``L / R``
    and the pivot's ``acos(R / (R + h))``, over ``omega``). ``inertia_over_weight``: the largest
    inertial force of the climb over the weight's part normal to the roof. The support's offset
    ``x_c`` is the axis's rise per radian, ``dY/dtheta``, so the axis accelerates normal to the
    roof by ``omega^2 dx_c/dtheta``; the quasi-static limit holds while that is a small fraction of
    ``g cos(a)``. ``bounce_s``: the period of the roll bouncing on the felt bed, ``2 pi sqrt(m / k)``
    (``k = dN / d(sinkage)``; None for a rigid quilt), which a climb must outlast. The roll has no
    pendulum of its own to compare with: its centre of mass sits above its contact, so rocking on
    the contact is neutral on a flat roof, and on the step's corner an inverted pendulum that the
    drive carries over."""
    cu, j, _ = _peak_1s(ch)
    r, s, a = float(cu["roll_radius_m"][j]), float(cu["rolled_length_m"][j]), math.radians(cu["slope_deg"][j])
    h = inp.thickness_m
    half, drape = float(cu["contact_half_width_m"][j]), float(cu["drape_m"][j])
    wind = np.radians(cu["winding_angle_deg"])
    accel = inp.speed_rad_s**2 * np.abs(np.gradient(cu["support_offset_m"], wind)) if len(wind) > 1 else np.zeros(1)
    inertia = float(np.max(accel / (G * np.cos(np.radians(cu["slope_deg"])))))
    if math.isfinite(inp.compression_modulus_Pa):
        climb = (2 * half + drape) / (inp.speed_rad_s * r)
        mass = inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * s
        load = mass * G * math.cos(a) / inp.width_m
        e = [float(support(r, 0.0, 1.0, 0.0, -1.0, 0.0, q, 2 * h, inp.compression_modulus_Pa,
                           inp.compression_exponent, points=1001)["sinkage_m"]) for q in (0.9 * load, 1.1 * load)]
        bounce = 2 * math.pi * math.sqrt(mass / (0.2 * load * inp.width_m / (e[1] - e[0])))
    else:
        climb = max(drape / r, math.acos(r / (r + h))) / inp.speed_rad_s
        bounce = None
    return {"climb_s": climb, "inertia_over_weight": inertia, "bounce_s": bounce}


def figures(sc, channels: dict[str, np.ndarray] | None = None) -> dict:
    """The semi-analytic roll's figures for scenario ``sc`` (a run's ``summary["roll_model"]``): its
    :func:`summarize` (with the release where the scenario releases), ``contacts`` (``"felt"`` or
    ``"rigid"``), ``rigid_step_bound_Nm`` (the raw peak with a rigid quilt and a sharp step: the
    upper bound of the peak), :func:`quasi_static`, and ``wall_s``. ``channels``: the model's
    :func:`roll_up` of ``sc`` where the caller has made it already."""
    import time

    from quiltroll.geometry import build_profile

    wall0 = time.perf_counter()
    inp = RollInputs.from_scenario(sc)
    profile = build_profile(sc.greenhouse, sc.base_dir)
    ch = channels if channels is not None else roll_up(inp, profile, release=sc.drive.direction == "release")
    out = summarize(ch)
    out["contacts"] = "felt" if math.isfinite(inp.compression_modulus_Pa) else "rigid"
    out["rigid_step_bound_Nm"] = float(roll_up(inp.rigid(), profile)["torque_Nm"].max())
    out.update(quasi_static(inp, ch))
    out["wall_s"] = time.perf_counter() - wall0
    return out


def on_records(channels: dict[str, np.ndarray], sc) -> dict[str, np.ndarray]:
    """A run's channels plus ``roll_model_torque_Nm``: the semi-analytic torque at the simulated
    state, as ``theory_torque_Nm`` is Eq. 13's: at the simulated rolled length and slope (released
    records: the rolling resistance reversed). The model's own spiral says at which drive angle
    that length is wound, and so where its step lies: the simulation's quilt is tied to the shaft's
    axis and its steps come where its own layers end, so the two need not pass a step at the same
    moment (compare each method's 1 s peak on its own path: ``summary["roll_model"]``)."""
    need = ("rolled_length_m", "slope_deg", "phase")
    if any(k not in channels for k in need) or len(channels["t_s"]) == 0:
        return channels
    from quiltroll.geometry import build_profile

    inp = RollInputs.from_scenario(sc)
    theta_path, _, wound, _ = _winding(inp, POINTS_PER_TURN)
    rolled = np.maximum(channels["rolled_length_m"], 0.0)
    theta = np.interp(rolled, wound, theta_path)
    kappa = _curvature(build_profile(sc.greenhouse, sc.base_dir), inp.quilt_length_m - rolled)
    terms = state_torques(inp, theta, rolled, np.radians(channels["slope_deg"]), kappa)
    torque = sum(terms[c] for c in COMPONENTS) - 2.0 * terms["rolling"] * (channels["phase"] == 1)
    return channels | {"roll_model_torque_Nm": torque}


def compared(model: dict, run: dict) -> dict:
    """The model's :func:`figures` with the simulation's over its own (``sim_over_model_peak_1s``,
    ``sim_over_model_mean``) where the run wound the quilt (``stop_reason`` "wound" or "released");
    a run that ended early covers only part of the roll-up, and its ratios are None."""
    done = run.get("stop_reason") in ("wound", "released") and run.get("peak_1s_Nm") is not None
    return dict(model, sim_over_model_peak_1s=run["peak_1s_Nm"] / model["peak_1s_Nm"] if done else None,
                sim_over_model_mean=run["mean_torque_Nm"] / model["mean_torque_Nm"] if done else None)
