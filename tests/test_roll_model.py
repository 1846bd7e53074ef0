"""The semi-analytic roll (quiltroll.roll_model) against limits and hand values, each derived here
another way: Eq. 13 in its limit, a rigid step by Pythagoras, a cylinder on a Winkler bed in closed
form, the compressed spiral summed layer by layer with the felt law inverted numerically, and the
drive's work against the potential energy of the start and end configurations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from quiltroll import felt_law, roll_model as rm, roll_support as rs, scenario_io, theory
from quiltroll.geometry import RoofProfile, build_profile

G = 9.81


def _default(**quilt):
    return scenario_io.load(None).replace(quilt=quilt) if quilt else scenario_io.load(None)


def _inputs(sc, **over):
    return rm.RollInputs.from_scenario(sc, **over)


def _outer_layer(ch, slope_rad: float):
    """The partly wound outer layer at the end of a roll-up: the quilt in it [m] and the height [m] of
    its centre of mass over the axis. It is an arc of the turn's angle phi up the roll's back from the
    bottom, radius r: its centroid lies at r (-(1 - cos phi) / phi, -sin(phi) / phi) in the roof's
    frame (along the slope uphill, along the normal), by integration."""
    wind = np.radians(ch["winding_angle_deg"])
    phi = wind[-1] % (2 * math.pi)
    start = np.interp(wind[-1] - phi, wind, ch["rolled_length_m"])
    r = ch["roll_radius_m"][-1]
    along = -r * integrate.quad(lambda f: math.sin(f), 0.0, phi)[0] / phi
    normal = -r * integrate.quad(lambda f: math.cos(f), 0.0, phi)[0] / phi
    return ch["rolled_length_m"][-1] - start, along * math.sin(slope_rad) + normal * math.cos(slope_rad)


def _plane(slope_deg: float, length_m: float = 6.0) -> RoofProfile:
    """A straight roof of constant slope (no curvature), no apron."""
    a = math.radians(slope_deg)
    return RoofProfile(np.array([[length_m * math.cos(a), length_m * math.sin(a)], [0.0, 0.0]]), apron_m=0.0)


@pytest.mark.parametrize("felt", [0.0, 5000.0])
def test_no_step_no_bending_no_lifts_is_eq13(felt):
    """h -> 0 (1e-14 m: the step's lever sqrt(2 R h) vanishes as sqrt(h)), D = 0, no pickup or curvature
    lift: the model's torque is Eq. 13's, everywhere
    along the path, to 1e-6; and at the start (bare shaft) it is G0 r0 (k cos a + sin a) by hand."""
    sc = _default(thickness_m=0.015, compression_modulus_Pa=felt)
    # Eq. 13 counts the drive's turns against the roof's normal (a motor frame on the track)
    inp = _inputs(sc, thickness_m=1e-14, bending_rigidity_Nm=0.0, lifts=False, quilt_length_m=1.0, drive_frame="track")
    ch = rm.roll_up(inp, build_profile(sc.greenhouse, sc.base_dir), points_per_turn=90)
    rel = np.abs(ch["torque_Nm"] / ch["theory_torque_Nm"] - 1.0)
    assert rel.max() < 1e-6
    a = math.radians(ch["slope_deg"][0])
    hand = 16.08 * G * 0.033 * (0.05 * math.cos(a) + math.sin(a))
    assert ch["torque_Nm"][0] == pytest.approx(hand, rel=1e-6)


def test_rigid_step_is_the_kerb_by_hand():
    """A rigid quilt with a sharp step on a straight 30 deg roof, no bending, no lifts: the peak is
    a wheel climbing a kerb, pivoting on its corner. The corner, h above the bottom of a roll of
    radius R, first meets the roof at sqrt((R + h)^2 - R^2) ahead of the axis (Pythagoras), so
    the peak of the last full turn is W [(R + h/2)(sin a + k cos a) + sqrt(2 R h + h^2) cos a]."""
    sc = _default()
    inp = _inputs(sc, bending_rigidity_Nm=0.0, lifts=False, quilt_length_m=2.0).rigid()
    a = math.radians(30.0)
    ch = rm.roll_up(inp, _plane(30.0), points_per_turn=7200)
    h = 0.015
    turn = int(ch["winding_angle_deg"][-1] // 360) - 1        # the last full turn's step
    R = 0.033 + turn * h                                     # n layers of a rigid quilt
    wind = ch["winding_angle_deg"]
    at = (wind > 360 * turn + 180) & (wind <= 360 * (turn + 1) + 1e-9)
    x = math.sqrt((R + h) ** 2 - R**2)
    onset = math.acos(R / (R + h))                            # the corner's angle ahead when it lands
    # the midlines of turns 0 .. turn, 2 pi (r0 + (j + 1/2) h) each, less what is left to the corner
    wound = 2 * math.pi * (turn + 1) * 0.033 + math.pi * (turn + 1) ** 2 * h - (R + h / 2) * onset
    W = (16.08 + sc.quilt.areal_density_kg_m2 * 3.0 * wound) * G
    hand = W * ((R + h / 2) * (math.sin(a) + 0.05 * math.cos(a)) + x * math.cos(a))
    assert ch["torque_Nm"][at].max() == pytest.approx(hand, rel=2e-3)


def test_stiff_felt_tends_to_the_rigid_corner():
    """A finite felt of growing stiffness with a sharp step: the support's largest lever over the
    climb tends to the rigid corner's sqrt(2 R h + h^2), the error falling as E_c grows."""
    R, h = 0.063, 0.015
    psi = np.linspace(0.0, 0.8, 4001)
    errors = []
    for ec in (1e5, 1e6, 1e7):
        sup = rs.support(R, h, psi, 0.0, -3.0, 0.0, 300.0, 2 * h, ec, 0.3, points=2001)
        errors.append(abs(sup["x_c_m"].max() / math.sqrt(2 * R * h + h * h) - 1.0))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.01


def test_cylinder_on_a_winkler_bed():
    """A light roll on a thick felt (strain ~1e-3, so the law is linear, P = E_c eps): a linear
    Winkler bed of stiffness E_c / t under a parabola carries (E_c / t) (4/3) e b with
    b = sqrt(2 R e): so e = (3 q t / (4 E_c sqrt(2 R)))^(2/3) and b = sqrt(2 R e), by hand."""
    R, t, ec, q = 0.1, 0.03, 5000.0, 0.01   # q [N/m]
    sup = rs.support(R, 0.0, 1.0, 0.0, -1.0, 0.0, q, t, ec, 0.3, points=4001)
    e = (3 * q * t / (4 * ec * math.sqrt(2 * R))) ** (2 / 3)
    assert e / t < 2e-3
    assert float(sup["sinkage_m"]) == pytest.approx(e, rel=3e-3)
    assert float(sup["half_width_m"]) == pytest.approx(math.sqrt(2 * R * e), rel=3e-3)
    assert abs(float(sup["x_c_m"])) < 1e-9            # no step: the support is under the axis


def test_compressed_spiral_summed_by_hand():
    """Three layers of a soft felt, summed one by one: each carries the shaft and the layers inside
    it, as a pressure p0 cos(phi) over its lower half (p0 from integrating its vertical part to the
    weight, numerically), averaged over the turn; its strain from the felt law solved numerically
    (brentq on P(eps)). And a rigid quilt's surface radius at whole turns is Eq. 12's."""
    sc = _default(compression_modulus_Pa=2000.0, compression_exponent=0.4)
    inp = _inputs(sc)
    r_n, h_n, s_n = rm.compressed_layers(inp, 3)
    r, s = 0.033, 0.0
    for n in range(3):
        weight = (16.08 + inp.areal_density_kg_m2 * 3.0 * s) * G
        rm_ = r + 0.0075
        carried = integrate.quad(lambda f: math.cos(f) ** 2 * rm_ * 3.0, -math.pi / 2, math.pi / 2)[0]
        p0 = weight / carried
        mean = integrate.quad(lambda f: p0 * math.cos(f), -math.pi / 2, math.pi / 2)[0] / (2 * math.pi)
        eps = optimize.brentq(lambda e: felt_law.pressure_Pa(e, 2000.0, 0.4) - mean, 0.0, 0.9, xtol=1e-14)
        h = 0.015 * (1 - eps)
        assert r_n[n] == pytest.approx(r, rel=1e-12)
        assert h_n[n] == pytest.approx(h, rel=1e-9)
        s += 2 * math.pi * (r + h / 2)
        r += h
        assert h < 0.015
    rigid = rm.compressed_layers(inp.rigid(), 6)
    assert np.allclose(rigid[0], theory.spiral_radius_m(rigid[2], 0.033, 0.015), rtol=1e-12)


@pytest.mark.parametrize("felt", [0.0, 5000.0])
def test_drive_work_is_the_potential_gained(felt):
    """With no rolling resistance the drive's work over the roll-up (the torque integrated over the
    drive angle) is the potential energy gained from the start configuration (quilt laid on the arc
    roof and apron, shaft at its end) to the end one (the wound quilt and the shaft at the axis, at
    its height above the roof where the roll stops), plus the bending energy stored in the wound
    layers, L D / (2 r^2) per metre: computed here from the geometry, not from the torque's terms.

    On Table 2 case 4's 2 m quilt, which lies on the arc roof only: where the roll crosses the
    roof's foot from the apron, the model (like Eq. 13) tilts it to the roof's slope as its contact
    passes the foot, which overstates the work by about W Y (1 - cos a_foot), 1 % on the default
    (docs/roll_model.md). The tolerance: over a step's ramp the roll is taken to travel its
    midline radius at the bottom per radian, where a rolling non-circular profile travels about
    its contact's radius; measured, a 5 cm ramp leaves the work 0.37 % short of the gain (a sharp
    step 0.015 % on a plane, 0.07 % on this arc); here 0.22 %."""
    sc = _default(compression_modulus_Pa=felt, length_m=2.0)
    inp = _inputs(sc, rolling_resistance_k=0.0)
    prof = build_profile(sc.greenhouse, sc.base_dir)
    ch = rm.roll_up(inp, prof, points_per_turn=1440)
    theta = np.radians(ch["shaft_angle_deg"])
    work = integrate.trapezoid(ch["torque_Nm"], theta)
    rho, width, lq = inp.areal_density_kg_m2, inp.width_m, inp.quilt_length_m
    s_end, r_end = ch["rolled_length_m"][-1], ch["roll_radius_m"][-1]
    h_end = rm.compressed_layers(inp, int(theta[-1] // (2 * math.pi)) + 1)[1][-1]

    def axis_z(u, radius, h):
        return prof.point(u)[1] + (radius + h / 2) * prof.normal(u)[1]

    z0 = axis_z(lq, 0.033 + 0.0075, 0.015)                 # on the bare shaft: midline r0 + h/2
    z1 = axis_z(lq - s_end, r_end, h_end)
    u = np.linspace(lq - s_end, lq, 4001)
    laid = prof.point(u)[:, 1] + 0.0075 * prof.normal(u)[:, 1]
    partial, dz = _outer_layer(ch, math.radians(ch["slope_deg"][-1]))
    gain = G * (inp.shaft_mass_kg * (z1 - z0) + rho * width * (integrate.trapezoid(z1 - laid, u) + partial * dz))
    bend = integrate.trapezoid(width * inp.bending_rigidity_Nm / (2 * ch["roll_radius_m"] ** 2), ch["rolled_length_m"])
    assert work == pytest.approx(gain + bend, rel=3e-3)


def test_world_drive_turns_more_on_a_convex_roof():
    """Against the world the drive turns, per radian wound, 1 + kappa r radians on a roof of
    curvature kappa (the contact's normal turns by kappa ds): over a roll-up on the arc roof the
    extra turn is the change of the roof's slope between the first and the last contact on the
    arc, and midway the torque is the track frame's over 1 + r / R_arc."""
    sc = _default(length_m=2.0)
    prof = build_profile(sc.greenhouse, sc.base_dir)
    world = rm.roll_up(_inputs(sc), prof)
    track = rm.roll_up(_inputs(sc, drive_frame="track"), prof)
    extra = math.radians(world["shaft_angle_deg"][-1] - world["winding_angle_deg"][-1])
    assert extra == pytest.approx(math.radians(world["slope_deg"][0] - world["slope_deg"][-1]), rel=2e-3)
    # and the torque against the world is the track frame's over 1 + kappa r, kappa = 1 / (the arc's radius)
    arc = prof.arc.radius_m
    mid = len(world["t_s"]) // 2
    kr = world["roll_radius_m"][mid] / arc
    tq_track = np.interp(world["rolled_length_m"][mid], track["rolled_length_m"], track["torque_Nm"])
    assert world["torque_Nm"][mid] == pytest.approx(tq_track / (1 + kr), rel=2e-3)


def test_converged_by_construction():
    """The 1 s peak and the mean move by under 0.1 % when the drive-angle grid or the patches' points
    (the climb's and the round roll's) are doubled (the felt default)."""
    sc = _default(compression_modulus_Pa=5000.0)
    inp, prof = _inputs(sc), build_profile(sc.greenhouse, sc.base_dir)
    base = rm.summarize(rm.roll_up(inp, prof))
    finer = rm.summarize(rm.roll_up(inp, prof, points_per_turn=2 * rm.POINTS_PER_TURN))
    old = rs.SUPPORT_POINTS, rs.FLAT_POINTS
    try:
        rs.SUPPORT_POINTS, rs.FLAT_POINTS = 2 * old[0] - 1, 2 * old[1] - 1
        dense = rm.summarize(rm.roll_up(inp, prof))
    finally:
        rs.SUPPORT_POINTS, rs.FLAT_POINTS = old
    for other in (finer, dense):
        for key in ("peak_1s_Nm", "mean_torque_Nm"):
            assert other[key] == pytest.approx(base[key], rel=1e-3)


def test_release_holds_less_than_the_climb_needs():
    """Released, the rolling resistance helps the drive hold the roll: the holding torque lies below
    the roll-up's 1 s peak, and at rest (no rolling) above the moving holding torque."""
    sc = _default(compression_modulus_Pa=5000.0)
    s = rm.summarize(rm.roll_up(_inputs(sc), build_profile(sc.greenhouse, sc.base_dir), release=True))
    assert s["holding_Nm"] < s["holding_at_rest_Nm"] < s["peak_1s_Nm"]


def test_calibrate_quilt_recovers_a_planted_quilt(tmp_path):
    """A current log made from the model itself with a known quilt (k = 0.08, E_c = 8 kPa), shifted by
    3 s and converted to a motor's current (K = 20 N m/A, I0 = 0.25 A): ``quiltroll validate
    --calibrate-quilt`` fits back k and E_c, starting from the default's k = 0.05 and 5 kPa."""
    import tomllib

    from quiltroll import cli

    sc = _default(compression_modulus_Pa=5000.0)
    planted = rm.roll_up(_inputs(sc, rolling_resistance_k=0.08, compression_modulus_Pa=8000.0),
                         build_profile(sc.greenhouse, sc.base_dir))
    t = np.arange(0.0, planted["t_s"][-1] - 3.0, 0.02)
    current = np.interp(t + 3.0, planted["t_s"], planted["torque_Nm"]) / 20.0 + 0.25
    log = tmp_path / "log.csv"
    log.write_text("t_s,drive_A\n" + "\n".join(f"{a:.3f},{b:.6f}" for a, b in zip(t, current)) + "\n")
    toml = tmp_path / "felt.toml"
    toml.write_text("[quilt]\ncompression_modulus_Pa = 5000.0\n")
    rc = cli.main(["validate", str(log), "--scenario", str(toml), "--torque-constant", "20", "--no-load-current", "0.25",
                   "--calibrate-quilt", "--out", str(tmp_path / "out")])
    assert rc == 0
    fit = tomllib.loads((tmp_path / "out" / "quilt_fit.toml").read_text())
    assert fit["theory"]["rolling_resistance_k"] == pytest.approx(0.08, abs=3e-3)
    assert fit["quilt"]["compression_modulus_Pa"] == pytest.approx(8000.0, rel=0.05)


def test_on_level_ground_the_drive_only_lifts():
    """On a level floor (no slope, no curvature) with a rigid quilt and no bending the drive only
    lifts: the quilt from the floor (its midline h/2 up) onto the roll, and the axis by a layer per
    turn. Its work is the potential energy gained, computed from the end state (whole turns at the
    axis, the partly wound outer layer at its centroid), to 1e-3."""
    sc = _default()
    level = RoofProfile(np.array([[6.0, 0.0], [0.0, 0.0]]), apron_m=0.0)
    inp = _inputs(sc, bending_rigidity_Nm=0.0, rolling_resistance_k=0.0, quilt_length_m=2.0).rigid()
    ch = rm.roll_up(inp, level, points_per_turn=5760)   # a sharp step: the trapezoid rule needs it fine
    work = integrate.trapezoid(ch["torque_Nm"], np.radians(ch["shaft_angle_deg"]))
    s_end, r_end = ch["rolled_length_m"][-1], ch["roll_radius_m"][-1]
    axis_end, axis_0 = r_end + 0.0075, 0.033 + 0.015      # the axis over the floor: midline + h/2
    quilt = inp.areal_density_kg_m2 * 3.0 * s_end
    partial, dz = _outer_layer(ch, 0.0)
    gain = G * (16.08 * (axis_end - axis_0) + quilt * (axis_end - 0.0075) + inp.areal_density_kg_m2 * 3.0 * partial * dz)
    assert work == pytest.approx(gain, rel=1e-3)


def test_draping_lengths_by_a_second_method():
    """The two draping lengths, each from the beam it comes from, solved numerically here.

    Lifted off: a plate (rigidity D) pressed by p onto a rigid base, lifted s at its end, leaves the
    base where it lies flat with no moment; its curvature M / D integrated twice (quadrature) from
    there gives the lift, so the length is the root of lift(a) = s. On the felt: a plate on a Winkler
    bed k = E_c / h under a line load bends as exp(-beta x)(cos + sin)(beta x), solved here as the
    boundary-value problem D w'''' + k w = 0; its first zero lies at 3/4 of pi / beta."""
    from scipy.integrate import solve_bvp

    d, h, p, s = 0.02, 0.015, 1500.0, 0.015

    def lift(a):  # the end's height over the tangent at the lift-off point x = a (load p a / 2 at x = 0)
        return integrate.quad(lambda x: (p * a / 2 * x - p * x * x / 2) * x / d, 0.0, a)[0]

    a = optimize.brentq(lambda a: lift(a) - s, 1e-4, 1.0)
    assert float(rs.draping_length_m(d, h, math.inf, s, p)) == pytest.approx(a, rel=1e-6)

    ec = 5000.0
    k = ec / h
    span = 1.0

    def rhs(x, y):
        return np.vstack([y[1], y[2], y[3], -k / d * y[0]])

    def bc(y0, y1):  # symmetric about the load: w'(0) = 0, D w'''(0) = -1/2; flat and still far away
        return np.array([y0[1], d * y0[3] + 0.5, y1[0], y1[1]])

    x = np.linspace(0.0, span, 2001)
    sol = solve_bvp(rhs, bc, x, np.zeros((4, x.size)), tol=1e-8, max_nodes=200000)
    w = sol.sol(x)[0]
    i = int(np.argmax(np.sign(w) != np.sign(w[0])))
    zero = x[i - 1] - w[i - 1] * (x[i] - x[i - 1]) / (w[i] - w[i - 1])
    on_felt = float(rs.draping_length_m(d, h, ec, s, 1e12))   # a huge pressure: the felt's length rules
    assert on_felt == pytest.approx(4.0 * zero / 3.0, rel=2e-3)


@pytest.mark.parametrize("radius, load, bed, ec", [(0.15, 260.0, 0.03, 5000.0), (0.15, 260.0, 0.03, 200.0),
                                                  (0.05, 60.0, 0.015, 50000.0), (0.3, 2000.0, 0.06, 5000.0)])
def test_the_bed_carries_the_load(radius, load, bed, ec):
    """The felt bed's pressure at the axis height the solver found, integrated here by the trapezoid
    rule on a grid 1600x finer, carries the roll's load to 1e-3 (a step in the patch or not; the
    12 Newton steps of before left it 3-4 % short on the first case)."""
    for step in (0.0, 0.015):
        sup = rs.support(radius, step, 0.05, 0.0, -3.0, 0.05, load, bed, ec, 0.3, points=4001)
        psi = np.linspace(-0.6, 0.6, 200001)
        surf = rs._surface(psi, radius, step, 0.05, 0.0, -3.0, 0.05)
        xi, low = surf * np.sin(psi), surf * np.cos(psi)
        p = felt_law.pressure_Pa((low - float(sup["rise_m"])) / bed, ec, 0.3)
        assert integrate.trapezoid(p, xi) == pytest.approx(load, rel=1e-3)
