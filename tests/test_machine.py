"""The double-side machine: tube stress, motor characteristic, controller, and short MuJoCo runs."""

import math

import mujoco
import numpy as np
import pytest

from quiltroll import engine, machine, presets, theory
from quiltroll.machine import frame_masses_kg
from quiltroll.model import build
from quiltroll.model.build import column_scales, shaft_joint_stiffness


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


def test_gear_motor_characteristic_and_current():
    w = math.radians(16.8)
    mot = machine.GearMotor.from_rating(120.0, 0.5, w, 0.05, 2.5)
    # rated output torque = eta P / omega = 0.5 * 120 / 0.29322 = 204.6 N m
    assert mot.rated_torque_Nm == pytest.approx(0.5 * 120 / w)
    # at rated slip the torque is the rated torque; at synchronous speed zero; clipped at breakdown
    assert mot.torque_Nm(w, 0.95 * w) == pytest.approx(mot.rated_torque_Nm)
    assert mot.torque_Nm(w, w) == 0.0
    assert mot.torque_Nm(w, 0.0) == pytest.approx(2.5 * mot.rated_torque_Nm)
    from quiltroll.validation import MotorConstants

    assert MotorConstants(20.0, 0.25).torque_Nm(0.25 + 7.5 / 20) == pytest.approx(7.5)


def test_sync_controller_sign_limit_and_antiwindup():
    c = machine.SyncController(kp_per_m=2.0, ki_per_m_s=0.5, max_correction=0.1)
    # left leads by 1 cm: slow the left (positive correction), P + I by hand
    assert c.update(0.01, 0.1) == pytest.approx(2.0 * 0.01 + 0.5 * 0.001)
    # a large deviation saturates, and the integral does not wind up meanwhile
    before = c.integral_m_s
    assert c.update(1.0, 0.1) == pytest.approx(0.1)
    assert c.integral_m_s == before
    assert c.update(-0.01, 0.1) < 0


def test_column_scales_of_a_non_uniform_quilt(default_scenario):
    q = default_scenario.replace(quilt={"columns": 4, "thickness_gradient": 0.2}).quilt
    h, rho = column_scales(q)
    np.testing.assert_allclose(h, [1.075, 1.025, 0.975, 0.925])
    np.testing.assert_allclose(rho, 1.0)


def test_compliant_shaft_stiffness_by_hand(default_scenario):
    sc = default_scenario.replace(machine={"layout": "double", "shaft_segments": 10})
    k_t, k_b = shaft_joint_stiffness(sc)
    i = math.pi * (0.066**4 - 0.059**4) / 64
    assert k_t == pytest.approx(7.93e10 * 2 * i / 0.3)
    assert k_b == pytest.approx(2.06e11 * i / 0.3)


def _double(**kw):
    base = presets.default().replace(quilt={"length_m": 2.0, "columns": 4}, greenhouse={"apron_m": 0.0})
    return base.replace(machine={"layout": "double"}, **kw)


@pytest.fixture(scope="module")
def equal_motors():
    return engine.simulate(_double(), duration_s=4.0, keep_states=True)


def test_equal_motors_stay_level_and_share_the_load(equal_motors):
    ch = equal_motors.channels
    assert equal_motors.summary["stable"]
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


def _towing_Nm(sc, ch, on):
    """Hand value of the frames' towing torque: m_t g sin(alpha) r_c, r_c the roll's contact radius
    (axis to roof: the lever radius plus half a thickness)."""
    _, towed = frame_masses_kg(sc.frame)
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
    _, towed = frame_masses_kg(_double().frame)
    assert towed == pytest.approx(2 * (0.95 * 4.0 + 4 * 0.1))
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
    assert res.summary["max_torsion_Nm"] > 0.5 * expected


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


def test_release_reverses_and_unwinds_holding_the_roll():
    # a short quilt: wind it (all but the stop margin), then the drive reverses and lets it down
    sc = presets.default().replace(quilt={"length_m": 0.8, "columns": 1, "rows": 40}, greenhouse={"apron_m": 0.0},
                                   drive={"direction": "release"}, numerics={"stop_margin_m": 0.3})
    res = engine.simulate(sc)
    s, ch = res.summary, res.channels
    assert s["stable"] and s["stop_reason"] == "released"
    rel = ch["phase"] == 1
    assert rel.any() and (~rel).any()
    # letting the roll down, the motor still holds its weight on the slope (torque in the winding
    # sense stays positive, quasi-statically G r sin(alpha) both ways when there is no rolling
    # resistance) while turning backwards: it absorbs power (generator / brake)
    after = rel & (ch["t_s"] > s["release"]["t_start_s"] + 2.0)
    up = ~rel & (ch["t_s"] > 1.0)
    assert ch["torque_Nm"][after].mean() > 0
    assert np.mean(ch["torque_Nm"][after] * ch["shaft_speed_deg_s"][after]) < 0
    assert ch["torque_Nm"][after].mean() == pytest.approx(ch["torque_Nm"][up].mean(), rel=0.25)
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
    sc = presets.default().replace(machine={"layout": layout}, quilt={"rows": 6, "columns": 2})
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
