"""The double-side machine: tube stress, motor characteristic, controller, and short MuJoCo runs."""

import math

import mujoco
import numpy as np
import pandas as pd
import pytest

from quiltroll import engine, machine, scenario_io, theory
from quiltroll.machine import frame_masses_kg
from quiltroll.model import build
from quiltroll.model.build import column_scales


def test_tube_section_and_stress_textbook():
    # 66 x 3.5 mm tube: I = pi (D^4 - d^4)/64, J = 2 I
    t = machine.TubeSection(0.066, 0.059)
    i = math.pi * (0.066**4 - 0.059**4) / 64
    assert t.second_moment_m4 == pytest.approx(i) and t.polar_moment_m4 == pytest.approx(2 * i)
    # pure torsion: tau = T c / J, von Mises sqrt(3) tau
    assert t.von_mises_Pa(100.0, 0.0) == pytest.approx(math.sqrt(3) * 100.0 * 0.033 / (2 * i))
    # pure bending: sigma = M c / I
    assert t.von_mises_Pa(0.0, 50.0) == pytest.approx(50.0 * 0.033 / i)
    # combined, by hand: sigma = 50 c / I, tau = 100 c / J
    s, tau = 50 * 0.033 / i, 100 * 0.033 / (2 * i)
    assert t.von_mises_Pa(100.0, 50.0) == pytest.approx(math.hypot(s, math.sqrt(3) * tau))
    # the default shaft: 16.08 kg over 3 m of steel (7850 kg/m^3) matches the assumed 66 x 3.5 mm tube
    assert 7850 * t.area_m2 * 3.0 == pytest.approx(16.08, rel=0.02)


@pytest.mark.parametrize("speed, torque", [
    (0.95, 204.6278),   # rated slip: the rated torque eta P / omega = 0.5 x 120 / 0.2932153 = 204.6278 N m
    (1.0, 0.0),         # at the commanded speed: no torque
    (0.975, 102.3139),  # half the rated slip: half the rated torque (linear slip)
    (0.0, 511.5695),    # stalled: kv omega = 4092.6 N m, held at breakdown 2.5 x 204.6278 = 511.5695 N m
    (2.0, -511.5695),   # overrun by the load: braking, held at -breakdown
])
def test_gear_motor_torque_as_the_simulation_applies_it(speed, torque):
    """The simulation does not call GearMotor.torque_Nm: each motor is MuJoCo's velocity actuator
    on the shaft-motor revolute (gain kv = T_r / (s_r omega), force range +-breakdown). Its force,
    computed by MuJoCo for a commanded 16.8 deg/s = 0.2932153 rad/s and the housing turning at
    ``speed`` x that relative to the shaft, against the motor's characteristic by hand."""
    b = build(_double())
    m = b.model
    d = mujoco.MjData(m)
    w = math.radians(16.8)
    for side in ("left", "right"):
        act, sign = b.drives[side]
        dof = m.jnt_dofadr[m.joint(f"motor_{side}").id]
        d.qvel[:] = 0.0
        d.qvel[dof] = speed * w
        d.ctrl[act] = w
        mujoco.mj_forward(m, d)
        assert sign * d.actuator_force[act] == pytest.approx(torque, abs=1e-3)


def test_the_runs_own_current_log_validates_against_it_exactly(equal_motors, tmp_path):
    """The double layout's current channels, written out as a measured log (``left_A, right_A``)
    and read back by ``quiltroll validate``'s own path (read, convert per motor with the scenario's
    K = 20 N m/A and I0 = 0.25 A, sum the motors, align, compare), give back the run's drive torque
    (its ``torque_Nm``) at shift 0, but where a motor brakes. By hand,
    7.5 N m on one motor draws 0.25 + 7.5 / 20 = 0.625 A."""
    from quiltroll.validation import MotorConstants, read_measured, validate

    sc = _double()
    motor = MotorConstants(sc.motor.torque_constant_Nm_A, sc.motor.no_load_current_A)
    assert motor.torque_Nm(0.625) == pytest.approx(7.5)
    ch = equal_motors.channels
    log = tmp_path / "log.csv"
    pd.DataFrame({"t_s": ch["t_s"], "left_A": ch["current_left_A"], "right_A": ch["current_right_A"]}).to_csv(
        log, index=False, float_format="%.17g")
    v = validate(read_measured(log), motor, equal_motors.to_pandas(), sc, max_shift_s=1.0)
    assert [abs(x) < 1e-9 for x in v.shifts_s.values()] == [True]
    # a current is a magnitude: where a motor brakes (a few records of the start-up), the log reads
    # its torque as driving, so the error there is twice the braking torque, and 0 elsewhere
    left, right = ch["torque_left_Nm"], ch["torque_right_Nm"]
    braking = 2.0 * (np.maximum(-left, 0.0) + np.maximum(-right, 0.0))
    assert braking.max() > 0.1
    assert v.mean_metrics["max_abs_err_Nm"] == pytest.approx(braking.max(), abs=1e-9)


def _closed_loop(controller, x0_m: float, drift_m_s: float, speed_m_s: float = 0.1, dt_s: float = 0.01,
                 t_s: float = 200.0) -> tuple[list[float], list[float]]:
    """The ends' deviation x under the controller: the leader drifts ahead at ``drift_m_s`` and a
    correction c closes the gap at ``c speed_m_s`` (left ``x (1 - c/2)``, right ``x (1 + c/2)``)."""
    x, xs, cs = x0_m, [], []
    for _ in range(int(t_s / dt_s)):
        c = controller.update(x, dt_s)
        x += (drift_m_s - speed_m_s * c) * dt_s
        xs.append(x)
        cs.append(c)
    return xs, cs


def test_sync_controller_closes_the_loop_as_p_and_pi_control_do():
    """Limit cases of the closed loop, none retyping the control law: proportional control alone
    leaves the offset drift / (speed kp) = 0.002 / (0.1 x 2) = 10 mm; the integral removes it; a
    correction sign that slowed the follower would run away."""
    xs, _ = _closed_loop(machine.SyncController(kp_per_m=2.0, ki_per_m_s=0.0, max_correction=1.0), 0.0, 0.002)
    assert xs[-1] == pytest.approx(0.010, rel=1e-6)
    xs, _ = _closed_loop(machine.SyncController(kp_per_m=2.0, ki_per_m_s=0.5, max_correction=1.0), 0.0, 0.002)
    assert abs(xs[-1]) < 1e-6


def test_sync_controller_saturates_without_winding_up():
    """From 20 cm apart the correction saturates at 0.1 for about 15 s. A PI whose integral kept
    growing meanwhile (written out below, the second method) overshoots by 16 cm; the
    controller's anti-windup must keep the overshoot under a quarter of that."""
    xs, cs = _closed_loop(machine.SyncController(kp_per_m=2.0, ki_per_m_s=0.5, max_correction=0.1), 0.2, 0.0)
    assert max(abs(c) for c in cs) == pytest.approx(0.1)
    assert abs(xs[-1]) < 1e-6

    class WindsUp:
        integral = 0.0

        def update(self, x, dt):
            self.integral += x * dt
            return min(max(2.0 * x + 0.5 * self.integral, -0.1), 0.1)

    wound, _ = _closed_loop(WindsUp(), 0.2, 0.0)
    assert -min(wound) > 0.1  # the windup is real on this loop
    assert -min(xs) < 0.25 * -min(wound)


def test_sync_controller_twist_limit_holds_only_a_correction_that_twists_further():
    c = machine.SyncController(kp_per_m=2.0, ki_per_m_s=0.5, max_correction=0.3, max_twist_rad=0.1)
    # left leads: the correction (positive: right faster) would add to a positive twist at the limit
    assert c.update(0.01, 0.1, twist_rad=0.1) == 0.0
    assert c.integral_m_s == 0.0
    # the same correction may untwist a negative twist past the limit, and acts below the limit
    assert c.update(0.01, 0.1, twist_rad=-0.2) == pytest.approx(2.0 * 0.01 + 0.5 * 0.001)
    assert c.update(0.01, 0.1, twist_rad=0.05) == pytest.approx(2.0 * 0.01 + 0.5 * 0.002)
    # no limit: the twist is not read
    free = machine.SyncController(kp_per_m=2.0, ki_per_m_s=0.5, max_correction=0.3)
    assert free.update(0.01, 0.1, twist_rad=10.0) == pytest.approx(2.0 * 0.01 + 0.5 * 0.001)


def test_column_scales_of_a_non_uniform_quilt(default_scenario):
    q = default_scenario.replace(quilt={"columns": 4, "thickness_gradient": 0.2}).quilt
    h, rho = column_scales(q)
    np.testing.assert_allclose(h, [1.075, 1.025, 0.975, 0.925])
    np.testing.assert_allclose(rho, 1.0)


@pytest.mark.parametrize("segments", [2, 10])
def test_compliant_shaft_twists_as_the_tube(default_scenario, segments):
    """The compiled double-layout shaft, its junction springs in series, twists under an end torque
    by T L / (G J) and bends under an end moment by M L / (E I) of the whole 3 m tube, with J and I
    of the 66 x 3.5 mm tube by hand: J = pi (0.066^4 - 0.059^4) / 32 = pi x 6.8575e-6 / 32 = 6.7322e-7 m^4 (before
    issue 13 the shaft was n / (n - 1) too stiff)."""
    sc = default_scenario.replace(machine={"layout": "double", "shaft_segments": segments},
                                  quilt={"rows": 6, "columns": 2})
    m = build(sc).model
    j = math.pi * (0.066**4 - 0.059**4) / 32
    assert j == pytest.approx(6.7322e-7, rel=1e-4)
    names = [m.joint(i).name for i in range(m.njnt)]
    twist = [m.jnt_stiffness[m.joint(n).id] for n in names if n.startswith("twist_")]
    bend = [m.jnt_stiffness[m.joint(n).id] for n in names if n.startswith("bend_y_")]
    assert len(twist) == len(bend) == segments - 1
    torque = 100.0  # N m at one end: each junction turns T / k, in series
    assert sum(torque / k for k in twist) == pytest.approx(torque * 3.0 / (7.93e10 * j), rel=1e-9)
    assert sum(torque / k for k in bend) == pytest.approx(torque * 3.0 / (2.06e11 * j / 2), rel=1e-9)


def _double(**kw):
    # the machine's mechanics on the paper's rigid fragments (box, MuJoCo's contacts, ball tie): on
    # the felt default (issue 26) the double layout's mean torque came 6.8 % above the single
    # drive's (less the towing) and a 2 % mismatch tilted the ends by 0.019 deg, not yet explained
    # (issue 26's notes)
    base = scenario_io.default().replace(quilt={"length_m": 2.0, "columns": 4, "rows": 35, "row_grading": "uniform",
                                            "fragment_shape": "box", "compression_modulus_Pa": 0.0,
                                            "clamp_length_m": 0.0},
                                     greenhouse={"apron_m": 0.0}, numerics={"max_penetration_m": 0.01})
    return base.replace(machine={"layout": "double"}, **kw)


@pytest.fixture(scope="module")
def equal_motors():
    return engine.simulate(_double(), duration_s=4.0, keep_states=True)


def test_equal_motors_stay_level_and_share_the_load(equal_motors):
    ch = equal_motors.channels
    assert equal_motors.summary.stable
    # uniform quilt, equal motors: the ends stay level within 0.05 deg of roof slope, 1/60 of the
    # paper's 3 deg (measured 0.027 deg, a transient at the end of the speed ramp)
    assert np.abs(ch["deviation_deg"]).max() < 0.05
    # the two motors share the load once the start-up transient (speed ramp, frames settling on
    # their rails: ~2 s) is over. Within 10 %, not closer: the motors' slip curves are stiff
    # (k_v = 14,000 N m s/rad), so a 0.3 N m difference is a 2e-5 rad/s difference of the two
    # housings' pitch rates on their rails, 2 um of wheel-contact compliance over the window
    # (measured 1.5 %, 4.5 % with 2.5 cm roof facets; 0.6 % before the frames were bodies, when
    # the motors reacted on the world)
    on = ch["t_s"] > 2.0
    assert ch["torque_left_Nm"][on].mean() == pytest.approx(ch["torque_right_Nm"][on].mean(), rel=0.10)


LIGHT_FRAMES = {"mass_kg": 0.5, "wheel_mass_kg": 0.05}
"""Frames of 0.5 kg a side (much lighter ones, ~1e-6 of the motors' reflected inertia, make the
contact problem ill-conditioned: 0.01 kg diverged at 0.2 s, 0.1 kg at 0.7 s)."""


def _frame_masses_in_the_model(sc):
    """(hung, towed) [kg] as MuJoCo has them: both housings' own mass (they hang on the shaft ends),
    and both frames' subtree mass (frame and wheels, which ride on the rails)."""
    m = build(sc).model
    hung = sum(m.body_mass[m.body(f"housing_{s}").id] for s in ("left", "right"))
    towed = sum(m.body_subtreemass[m.body(f"frame_{s}").id] for s in ("left", "right"))
    return float(hung), float(towed)


def _towing_Nm(sc, ch, on):
    """Hand value of the frames' towing torque: m_t g sin(alpha) r_c, m_t the frames' mass in the
    MuJoCo model, r_c the roll's contact radius (axis to roof: the lever radius plus half a
    thickness)."""
    _, towed = _frame_masses_in_the_model(sc)
    a = np.radians(ch["slope_deg"][on])
    return np.mean(towed * theory.G_M_S2 * np.sin(a) * (ch["roll_radius_m"][on] + 0.5 * sc.quilt.thickness_m))


@pytest.fixture(scope="module")
def light_frames():
    # (the double layout keeps the laid quilt awake by default: with it asleep, the start-up
    # pressed the roll of these 0.5 kg frames 10.5 mm into the roof, 6.5 mm awake)
    return engine.simulate(_double(frame=LIGHT_FRAMES), duration_s=4.0).channels


def test_double_total_torque_matches_single_drive(light_frames):
    # the same quilt on the rigid single-drive shaft: mean torque after the start, less the light
    # frames' towing (0.65 N m), within 3 % (measured 9.09 vs 8.96 N m; the double layout adds the motors' reflected rotor
    # inertia, which only matters while accelerating, and a compliant shaft)
    single = engine.simulate(_double().replace(machine={"layout": "single"}, numerics={"sleep_ahead_m": 0}),
                             duration_s=4.0).channels  # awake, as the double layout is
    dbl = light_frames
    on = dbl["t_s"] > 2.0
    own = dbl["torque_Nm"][on].mean() - _towing_Nm(_double(frame=LIGHT_FRAMES), dbl, on)
    assert own == pytest.approx(single["torque_Nm"][on].mean(), rel=0.03)


def test_frames_ride_their_rails_and_are_towed(equal_motors, light_frames):
    # the default frames (4 kg a side, 4 wheels of 0.1 kg): the shaft pulls their weight's slope
    # component up the track; the extra torque over light frames is m_t g sin(alpha) r_c
    # (measured 3.361 vs 3.362 N m by hand)
    ch = equal_motors.channels
    on = ch["t_s"] > 2.0
    # the masses the theory uses (frame_masses_kg) are those the model has (MuJoCo sums its geoms):
    # by hand, 5 % of each 4 kg frame hangs on the shaft, 2 x 0.2 = 0.4 kg, and the rest with four
    # 0.1 kg wheels is towed, 2 x (3.8 + 0.4) = 8.4 kg; light frames: 0.05 kg and 2 x (0.475 + 0.2) = 1.35 kg
    for sc, hand in ((_double(), (0.4, 8.4)), (_double(frame=LIGHT_FRAMES), (0.05, 1.35))):
        model = _frame_masses_in_the_model(sc)
        assert model == pytest.approx(hand, rel=1e-12)
        assert frame_masses_kg(sc.frame) == pytest.approx(model, rel=1e-12)
    expected = _towing_Nm(_double(), ch, on) - _towing_Nm(_double(frame=LIGHT_FRAMES), light_frames, on)
    extra = ch["torque_Nm"][on].mean() - light_frames["torque_Nm"][on].mean()
    assert extra == pytest.approx(expected, rel=0.05)
    # the wheels clamp the rail: no wheel sinks into it by more than the contact softness allows
    b = build(_double())
    m = b.model
    d = mujoco.MjData(m)
    d.qpos[:] = equal_motors.states["qpos"][-1]
    mujoco.mj_forward(m, d)
    wheel = np.array([m.geom(f"wheel_{s}_{k}").id for s in ("left", "right") for k in range(4)])
    gap = [c.dist for c in d.contact[: d.ncon] if c.geom1 in wheel or c.geom2 in wheel]
    assert gap and min(gap) > -1.0e-3
    # and they hold the housing upright: it turns with the track's slope, not with the shaft
    frame = m.body("frame_left").id
    up = d.xmat[frame].reshape(3, 3)[1:, 1]
    assert math.degrees(math.atan2(up[1], up[0])) == pytest.approx(ch["slope_left_deg"][-1], abs=1.0)


def test_speed_mismatch_makes_a_circulating_torque_of_kv_dw():
    # two stiff speed-holding motors on a torsionally stiff shaft cannot run at different speeds:
    # the mismatch becomes a circulating torque T_left - T_right = kv * m * omega (linear slip)
    m = 0.02
    sc = _double(drive={"speed_mismatch": m})
    res = engine.simulate(sc, duration_s=4.0)
    ch = res.channels
    # after the start: the circulating torque builds up in ~3 s while the frames take up the
    # play of their wheels (measured 85.7 N m over 2-3 s, 82.1 over 3-4 s and 82.0 over 5-6 s)
    on = ch["t_s"] > 3.0
    mot = machine.GearMotor.from_rating(120.0, 0.5, math.radians(16.8), 0.05, 2.5)
    expected = mot.slope_Nms_rad * m * math.radians(16.8)  # 81.9 N m
    diff = (ch["torque_left_Nm"] - ch["torque_right_Nm"])[on].mean()
    assert diff == pytest.approx(expected, rel=0.03)
    # and the ends stay level: the twist carrying it (82 N m / 2e4 N m/rad = 4 mrad over the shaft)
    # moves one end by ~0.2 mm of roll travel, 0.004 deg of slope; bound 0.01 deg once the start-up
    # transient (0.057 deg at the end of the speed ramp, decaying over ~1.5 s) is over (measured 0.0069)
    assert np.abs(ch["deviation_deg"][on]).max() < 0.01
    assert res.summary.double.max_torsion_Nm > 0.5 * expected


def test_double_layout_model_is_in_the_tree_with_both_drives():
    b = build(_double())
    assert set(b.drives) == {"left", "right"}
    assert b.model.neq == 4  # only the quilt's ties to the shaft: frames and wheels are in the tree
    for side in ("left", "right"):
        m = b.model
        assert m.joint(f"motor_{side}").type == mujoco.mjtJoint.mjJNT_HINGE
        assert m.joint(f"lift_{side}").type == mujoco.mjtJoint.mjJNT_SLIDE
        assert m.body_parentid[m.body(f"frame_{side}").id] == m.body(f"housing_{side}").id
    assert b.dt_s == pytest.approx(0.002)


def _release_windows(sc):
    """A release of ``sc``: its channels, summary, and the roll-up and release windows (the release
    from 2 s after the reversal)."""
    res = engine.simulate(sc)
    s, ch = res.summary.to_dict(), res.channels
    rel = ch["phase"] == 1
    return ch, s, ~rel & (ch["t_s"] > 1.0), rel & (ch["t_s"] > s["release"]["t_start_s"] + 2.0)


def test_release_reverses_and_unwinds_holding_the_roll():
    """A short quilt wound (all but the stop margin), then the drive reverses and lets it down.

    Letting the roll down, the motor still holds its weight on the slope (torque in the winding
    sense stays positive) while turning backwards: it absorbs power (generator / brake). What the
    contacts dissipate opposes the motion both ways, so the release takes less torque than the
    roll-up (measured on friction that holds: 3.24 against 4.43 N m), and the half-sum of the two
    is what gravity takes, ``G r sin(a)``: the same on the old creeping friction, whose contacts
    dissipated less (3.75 against 3.91 N m), within 2 % (measured 3.839 against 3.829 N m)."""
    sc = scenario_io.default().replace(quilt={"length_m": 0.8, "columns": 1, "rows": 40}, greenhouse={"apron_m": 0.0},
                                   drive={"direction": "release"}, numerics={"stop_margin_m": 0.3})
    ch, s, up, after = _release_windows(sc)
    assert s["stable"] and s["stop_reason"] == "released"
    assert up.any() and after.any()
    tq = ch["torque_Nm"]
    assert tq[after].mean() > 0
    assert np.mean(tq[after] * ch["shaft_speed_deg_s"][after]) < 0
    assert tq[after].mean() < tq[up].mean()
    ch_soft, _, up_soft, after_soft = _release_windows(sc.replace(contact={"cone": "pyramidal", "impratio": 1.0}))
    lift, lift_soft = (0.5 * (c["torque_Nm"][u].mean() + c["torque_Nm"][a].mean())
                       for c, u, a in ((ch, up, after), (ch_soft, up_soft, after_soft)))
    assert lift == pytest.approx(lift_soft, rel=0.02)
    assert ch["rolled_length_m"][-1] <= 0.05 + 0.02


def test_low_safety_factor_warns(tmp_path, capsys):
    # a thin-walled shaft (66 x 65.6 mm) and a 2 % mismatch: the circulating torque drives the
    # von Mises safety factor below the limit, and the CLI says so
    from quiltroll import cli

    sc = _double(drive={"speed_mismatch": 0.02}, shaft={"inner_diameter_m": 0.0656, "min_safety_factor": 5.0})
    f = tmp_path / "thin.toml"
    f.write_text(sc.dumps())
    assert cli.main(["run", str(f), "--out", str(tmp_path / "o"), "--duration", "2", "--quiet"]) == 0
    err = capsys.readouterr().err.replace("\n", " ")
    assert "warning: shaft safety factor" in err and "below shaft.min_safety_factor" in err
    import json

    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["min_safety_factor"] < 5.0
    assert any("below shaft.min_safety_factor = 5.0" in w for w in s["warnings"])


@pytest.mark.parametrize("layout", ["single", "double"])
def test_shaft_has_a_tube_inertia(layout):
    """The model's shaft inertia equals MuJoCo's own for a solid cylinder of the outer diameter
    minus one of the inner diameter at the same density (a second method: MuJoCo integrates the
    geoms). Before issue 12 the shaft was a solid bar of the tube's mass."""
    sc = scenario_io.default().replace(machine={"layout": layout}, quilt={"rows": 6, "columns": 2})
    m = build(sc).model
    sh, length = sc.shaft, sc.greenhouse.length_m
    names = [m.body(i).name for i in range(m.nbody) if m.body(i).name.startswith("shaft")]
    seg = length / len(names)
    area = math.pi / 4 * (sh.diameter_m**2 - sh.inner_diameter_m**2)
    rho = sh.mass_kg / (area * length)

    def solid(radius):
        spec = mujoco.MjSpec()
        body = spec.worldbody.add_body(name="c")
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[radius, 0.5 * seg, 0], density=rho)
        mm = spec.compile()
        return mm.body_inertia[1]  # about (x, y, z) of the cylinder, its axis z

    tube = solid(0.5 * sh.diameter_m) - solid(0.5 * sh.inner_diameter_m)
    for name in names:
        inertia = m.body_inertia[m.body(name).id]
        assert sorted(inertia) == pytest.approx(sorted(tube), rel=1e-9)
        assert m.body_mass[m.body(name).id] == pytest.approx(sh.mass_kg / len(names), rel=1e-12)


def _rail_offset_m(yz, profile, d):
    """Signed distance [m] of a point (y, z) from a rail centre line drawn by hand: above the arc
    roof the circle of radius R + d about the arc's centre, above the apron the line z = d, the two
    meeting where the circle crosses z = d (see test_geometry's rail test); positive away from the
    roof. In the wedge under that concave corner the corner itself is nearest. (The rail's straight
    run past the ridge is not drawn: no frame goes there.)"""
    cy, cz = profile.arc.center_yz
    rr = profile.arc.radius_m + d
    y_c = cy - math.sqrt(rr**2 - (d - cz) ** 2)
    y, z = yz
    out = []
    # a roof point at slope a lies at angle pi/2 + a about the centre: the rail's arc runs from the
    # ridge's angle to the corner's
    angle = math.atan2(z - cz, y - cy)
    if math.pi / 2 + profile.arc.ridge_slope_rad <= angle <= math.atan2(d - cz, y_c - cy):
        out.append(math.hypot(y - cy, z - cz) - rr)
    if -profile.apron_m <= y <= y_c:
        out.append(z - d)
    if not out:
        out.append(math.copysign(math.hypot(y - y_c, z - d), z - d))
    return min(out, key=abs)


_STRADDLE = pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "bug in src/quiltroll/model/build.py (_add_double_machine): the frame is put rail_offset_m "
    "along the roll's own surface normal, where the roof's offset would be; near the foot the rail "
    "is the trimmed offset with a sharp 64 deg corner (0.093 m in front of the foot), and a frame "
    "whose 12 cm wheelbase straddles it starts with one wheel station 3-9 cm off the rail (under "
    "the apron's rail, or under the roof's) and stays there: a clamping frame cannot pass the corner"))
# The coarse grid (12 rows of a 2.4 m quilt) diverged within 0.1-0.5 s at the automatic 2 ms step
# until issue 24 (laid fragments near the roll sank into the roof in a growing oscillation; an
# xfail here): the roof's contacts then ran at MuJoCo's default 0.02 s time constant, not
# contact.timeconst_s, and with them fixed (model/roof.py) it holds.


@pytest.mark.parametrize("length_m, rows", [
    pytest.param(2.4, 35, id="roll on the roof 0.19 m above the foot"),
    pytest.param(2.5, 35, id="roll at the foot", marks=_STRADDLE),
    pytest.param(2.65, 35, id="roll on the apron", marks=_STRADDLE),
    pytest.param(2.4, 12, id="coarse grid"),
])
def test_double_layout_with_an_apron_keeps_the_frames_on_their_rails(length_m, rows):
    """The double layout over an arc roof with a 0.5 m apron, 3 columns, 3 s of roll-up: at the
    start and every 0.1 s, every wheel is where it clamps the rail (the rail drawn by hand, not
    taken from the model): an upper wheel's centre t_r/2 + r_w = 25 mm above the rail's centre
    line, a lower one as far plus the 0.1 mm clearance below, within 2 mm (the 12 cm wheelbase's
    chord sags 0.12^2 / (8 x 2.92) = 0.62 mm on the curved rail, plus the soft wheel contacts: a
    wheel off its rail is off by 25 mm or more); the frame's own origin within 2 mm of the rail's
    centre line; no divergence."""
    sc = scenario_io.default().replace(machine={"layout": "double"}, greenhouse={"apron_m": 0.5},
                                   quilt={"rows": rows, "columns": 3, "length_m": length_m})
    fr = sc.frame
    reach = 0.5 * fr.rail_thickness_m + fr.wheel_radius_m
    b = build(sc)
    m = b.model
    d = mujoco.MjData(m)

    def check(when):
        for side in ("left", "right"):
            for k in range(4):  # stations x (above, below): even k above the rail, odd below
                want = reach if k % 2 == 0 else -(reach + fr.wheel_clearance_m)
                got = _rail_offset_m(d.geom_xpos[m.geom(f"wheel_{side}_{k}").id, 1:], b.profile, fr.rail_offset_m)
                assert got == pytest.approx(want, abs=2e-3), f"wheel_{side}_{k} at {when}"
            frame = _rail_offset_m(d.xpos[m.body(f"frame_{side}").id, 1:], b.profile, fr.rail_offset_m)
            assert abs(frame) < 2e-3, f"frame_{side} at {when}"

    mujoco.mj_kinematics(m, d)
    check("t = 0")
    res = engine.simulate(sc, duration_s=3.0, keep_states=0.1, built=b)
    assert res.summary.stable and res.summary.stop_reason == "duration", res.summary.stop_reason
    assert len(res.states["qpos"]) >= 30
    for t, qpos in zip(res.states["t_s"], res.states["qpos"]):
        d.qpos[:] = qpos
        mujoco.mj_kinematics(m, d)
        check(f"t = {t:.1f} s")
