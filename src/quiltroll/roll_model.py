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

from quiltroll import roll_support, theory
from quiltroll.roll_figures import quasi_static, summarize
from quiltroll.roll_layers import compressed_layers, layer_drapes, winding_tensions_N_m
from quiltroll.roll_support import _surface, support

G = theory.G_M_S2

POINTS_PER_TURN = 720
"""Drive angles per turn of the roll [-] (0.5 deg): the 1 s peak moves by under 0.1 % when doubled
(tests/test_roll_model.py)."""

BAND_POINTS_PER_TURN = 180
"""Drive angles per turn of the band's three other cases (:func:`band`; 2 deg): against 1440, their
1 s peaks move by under 0.1 % and their means by under 0.05 % on the default, the thin shaft and
``liaoshen_60x8`` (tests/test_roll_layers.py), at an eighth of the cost."""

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
    once per turn (else its work is spread evenly); ``winding_tension_N_m`` the tension each
    turn is wound with, held by every turn after (None: the layers carry their weight only;
    :func:`quiltroll.roll_layers.compressed_layers`); ``drape`` the step's ramp from the layers'
    bending in each turn alone (``"local"``) or carried outward as an angle (``"angle"``,
    :func:`quiltroll.roll_layers.layer_drapes`)."""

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
    winding_tension_N_m: tuple[float, ...] | None = None
    drape: str = "local"

    def __post_init__(self):
        for name, allowed in (("draping", ("stack", "layer")), ("drive_frame", ("world", "track")),
                              ("bed", ("outer", "stack")), ("drape", ("local", "angle"))):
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


def _curvature(profile, u_m: np.ndarray) -> np.ndarray:
    """Curvature ``d(slope)/du`` [1/m] of the roof at arc positions ``u_m`` (convex: > 0; 0 on the
    apron; the foot's kink is left out, as Eq. 13 leaves it)."""
    du = 1e-3
    k = (profile.slope_rad(u_m + du) - profile.slope_rad(u_m - du)) / (2 * du)
    on_roof = (u_m - du >= 0) & (u_m + du <= profile.roof_length_m)
    return np.where(on_roof, k, 0.0)


def midline_radius_m(inp: RollInputs, theta, turns: tuple | None = None) -> np.ndarray:
    """Radius [m] of the midline of the layer being wound at drive angle ``theta`` [rad]: on the
    surface at the roll's bottom, which steps up by a layer at whole turns over its draping length
    (``inp.step``), or grows evenly (the smooth spiral, without the step). ``turns``: the layers
    ``(R_n, h_n, S_n, L_n, e_n)`` if known (:func:`_layers`)."""
    theta = np.asarray(theta, dtype=float)
    r_n, h_n, _, d_n, e_n = turns or _layers(inp, theta)
    n = np.clip((theta // (2 * math.pi)).astype(int), 0, len(r_n) - 1)
    h, e = h_n[n], e_n[n]
    if not inp.step:
        return r_n[n] + e * (theta / (2 * math.pi) - n)
    e_prev = np.where(n > 0, e_n[np.maximum(n - 1, 0)], 0.0)
    step_psi = 2 * math.pi * (n + 1) - theta
    bottom = _surface(np.zeros_like(theta), r_n[n], e, step_psi, e_prev, step_psi - 2 * math.pi, d_n[n])
    return bottom + 0.5 * h


def _layers(inp: RollInputs, theta) -> tuple:
    """The turns a path to ``theta`` [rad] needs: their surface radius ``R_n``, thickness ``h_n``,
    quilt wound before them ``S_n``, draping length ``L_n`` (:func:`compressed_layers`,
    :func:`layer_drapes`) and the step ``e_n = R_{n+1} - R_n`` [m] the surface rises by at the
    turn's end: the turn's thickness, less what the turns inside it are pressed thinner by the
    tension of the turn just completed (with the layers' weight only, ``h_n``)."""
    turns = int(np.max(theta, initial=0.0) // (2 * math.pi)) + 2
    r_all, h_all, s_all = compressed_layers(inp, turns + 1)
    r_n, h_n, s_n = r_all[:-1], h_all[:-1], s_all[:-1]
    rise = np.diff(r_all) if inp.winding_tension_N_m else h_n
    return r_n, h_n, s_n, layer_drapes(inp, r_n, h_n, s_n), rise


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
    r_n, h_n, _, d_n, e_n = turns
    n = np.clip((theta // (2 * math.pi)).astype(int), 0, len(r_n) - 1)
    phi = theta - 2 * math.pi * n
    r_surf, h, drape = r_n[n], h_n[n], d_n[n]
    h_prev = np.where(n > 0, h_n[np.maximum(n - 1, 0)], 0.0)
    e, e_prev = e_n[n], np.where(n > 0, e_n[np.maximum(n - 1, 0)], 0.0)   # the steps ahead and behind
    weight = (inp.shaft_mass_kg + inp.areal_density_kg_m2 * inp.width_m * rolled) * G
    normal = weight * np.cos(a)
    load = normal / inp.width_m
    foundation = h + (h_prev if inp.bed == "outer" else r_surf - inp.shaft_radius_m)
    ec, b = inp.compression_modulus_Pa, inp.compression_exponent
    r = midline_radius_m(inp, theta, turns)
    # the patch without the step (cheaply, for the channels), and with it where a step is within reach
    flat = support(r_surf, 0.0, 1.0, 0.0, -1.0, 0.0, load, foundation, ec, b, points=roll_support.FLAT_POINTS)
    x_c = np.zeros_like(r)
    half, sink, rise = flat["half_width_m"].copy(), flat["sinkage_m"].copy(), flat["rise_m"].copy()
    if inp.step:
        step_psi = 2 * math.pi * (n + 1) - theta
        # ahead, the raised surface meets the bed where it is within the sinkage plus a step of
        # it; behind, the lowered one only within the patch; each ramp reaches half a drape out
        ahead = 1.1 * (np.sqrt(2.0 * r_surf * (sink + e)) + 0.5 * drape) / r_surf
        behind = 1.1 * (half + 0.5 * drape) / r_surf + 1e-9
        near = (step_psi < ahead) | (step_psi - 2 * math.pi > -behind)
        if near.any():
            sup = support(r_surf[near], e[near], step_psi[near], e_prev[near], step_psi[near] - 2 * math.pi, drape[near],
                          load[near], foundation[near], ec, b)
            x_c[near], half[near], sink[near], rise[near] = sup["x_c_m"], sup["half_width_m"], sup["sinkage_m"], sup["rise_m"]
        step = normal * x_c
    else:
        step = normal * e / (2 * math.pi)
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
        "axis_height_m": height,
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
    slope), the terms ``torque_<name>_Nm``, ``contact_half_width_m``, ``sinkage_m``, ``drape_m``,
    ``support_offset_m``, ``axis_height_m`` (the shaft's axis above the roof, as a run's
    ``roll_radius_m + h / 2``).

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
          "support_offset_m": terms["support_offset_m"], "axis_height_m": terms["axis_height_m"]}
    if not release:
        return ch
    back = {k: v[::-1].copy() for k, v in ch.items()}
    back["t_s"] = t[-1] + (t[-1] - t[::-1]) + 2 * inp.start_s
    back["phase"][:] = 1.0
    # rolling resistance now helps the drive hold the roll back
    back["torque_Nm"] = back["torque_Nm"] - 2.0 * back["torque_rolling_Nm"]
    back["torque_rolling_Nm"] = -back["torque_rolling_Nm"]
    return {k: np.concatenate([ch[k], back[k]]) for k in ch}


def figures(sc, channels: dict[str, np.ndarray] | None = None) -> dict:
    """The semi-analytic roll's figures for scenario ``sc`` (a run's ``summary["roll_model"]``): its
    :func:`summarize` (with the release where the scenario releases), ``contacts`` (``"felt"`` or
    ``"rigid"``), ``rigid_step_bound_Nm`` (the raw peak with a rigid quilt and a sharp step: the
    upper bound of the peak), :func:`quasi_static`, for a felt quilt :func:`band`, and ``wall_s``. ``channels``: the model's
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
    if out["contacts"] == "felt":
        out.update(band(inp, profile, own=(out["peak_1s_Nm"], out["mean_torque_Nm"])))
    out.update(quasi_static(inp, ch))
    out["wall_s"] = time.perf_counter() - wall0
    return out


def band(inp: RollInputs, profile, own: tuple[float, float] | None = None,
         points_per_turn: int = BAND_POINTS_PER_TURN) -> dict:
    """The roll-up's 1 s peak and mean over the bounds of the two assumptions the model cannot
    settle (issue 37 item 3; docs/roll_model.md, "The band"): the layers pressed by their weight
    only, or also by the tension every turn was wound with, none relaxing
    (:func:`winding_tensions_N_m`); the step's ramp from each turn's bending alone, or carried
    outward as an angle (``RollInputs.drape``). ``peak_1s_band_Nm`` and ``mean_band_Nm``: the
    least and greatest of the four; ``band_cases``: each case's ``[peak, mean]`` [N m]. ``own``: the
    peak and mean of ``inp`` itself where known (weight only, local drape: the model's own case);
    the others on ``points_per_turn`` drive angles a turn."""
    turns = int(_winding(inp, 8)[0][-1] // (2 * math.pi)) + 2
    tension = winding_tensions_N_m(inp, profile, turns)
    cases = {}
    for t_name, t in (("weight", None), ("tension", tension)):
        for drape in ("local", "angle"):
            case = replace(inp, winding_tension_N_m=t, drape=drape)
            if own is not None and case == inp:
                cases[f"{t_name}_{drape}"] = list(own)
                continue
            fig = summarize(roll_up(case, profile, points_per_turn=points_per_turn))
            cases[f"{t_name}_{drape}"] = [fig["peak_1s_Nm"], fig["mean_torque_Nm"]]
    peaks, means = [c[0] for c in cases.values()], [c[1] for c in cases.values()]
    return {"peak_1s_band_Nm": [min(peaks), max(peaks)], "mean_band_Nm": [min(means), max(means)],
            "band_cases": cases}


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
