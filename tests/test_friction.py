"""Static friction that holds (issue 37): felt below its friction limit stays put, felt past it
slides by Coulomb's law.

MuJoCo's friction is a soft constraint: a contact below its limit creeps at a speed that scales
with its friction rows' regularisation ``R``. The scenes here are felt fragments (boxes of the
default's 1.5 cm quilt, 100 kg/m^3, 5 kPa, on felt contacts: :class:`FeltContacts`), stepped at the
default's 2 ms with the options :func:`set_friction` gives the roll-up:

- a block on a slope with tan a = 0.5 mu and 0.9 mu, 10 s;
- a stack of three layers whose top one is pushed sideways by 0.5 mu N, 10 s;
- the same block and stack past their limit (1.5 mu), whose acceleration is Coulomb's.

The expected values come from elsewhere than the code: the creep of the old friction (pyramidal,
impratio 1) measured in the same test, the soft-constraint law (an elliptic cone's friction rows
are regularised ``impratio`` times less than its normal, so the creep speed scales as 1/impratio),
and Newton's law with Coulomb friction for the slide.
"""

import math

import mujoco
import numpy as np
import pytest

from quiltroll import scenario_io
from quiltroll.felt_contact import FeltContacts, face_compliance
from quiltroll.model.options import set_friction

G = 9.81
H_M, RHO, EC_PA, B, DT_S = 0.015, 100.0, 5000.0, 0.3, 2e-3  # the default quilt and step
SOFT = ("pyramidal", 1.0, 0)  # the friction until issue 37
_c = scenario_io.default().contact
DEFAULT = (_c.cone, _c.impratio, scenario_io.default().numerics.noslip_iterations)


def _scene(friction, slope_rad: float, mu: float, layers: int = 1):
    """``layers`` felt boxes (10 x 10 cm; a lower layer 2 m long, so the top one can slide on it)
    resting on a rigid slab tilted by ``slope_rad`` about y (down the slope is +x)."""
    spec = mujoco.MjSpec()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.timestep = DT_S
    set_friction(spec.option, *friction)
    quat = [math.cos(slope_rad / 2), 0, math.sin(slope_rad / 2), 0]
    normal = np.array([math.sin(slope_rad), 0.0, math.cos(slope_rad)])
    spec.worldbody.add_geom(name="slab", type=mujoco.mjtGeom.mjGEOM_BOX, size=[50, 1, 0.05],
                            pos=list(-0.05 * normal), quat=quat, friction=[mu, 0.005, 0.0001])
    faces = []
    for k in range(layers):
        length = 0.1 if k == layers - 1 else 2.0
        body = spec.worldbody.add_body(name=f"layer{k}", pos=list(normal * (k + 0.5) * H_M), quat=quat)
        body.add_freejoint()
        body.add_geom(name=f"felt{k}", type=mujoco.mjtGeom.mjGEOM_BOX, size=[length / 2, 0.05, H_M / 2],
                      mass=RHO * length * 0.1 * H_M, friction=[mu, 0.005, 0.0001])
        faces.append((f"felt{k}", length * 0.1, H_M / 2))
    model = spec.compile()
    felt = FeltContacts(*face_compliance(model, faces, EC_PA), B, DT_S, 1.0)
    return model, mujoco.MjData(model), felt, np.array([math.cos(slope_rad), 0.0, -math.sin(slope_rad)])


def _step(model, data, felt, seconds: float, push=None):
    for _ in range(int(round(seconds / DT_S))):
        mujoco.mj_step1(model, data)
        felt.apply(model, data)
        if push is not None:
            data.xfrc_applied[push[0], :3] = push[1]
        mujoco.mj_step2(model, data)


def _block_creep_m(friction, fraction: float) -> float:
    """How far a block slides down a slope of tan a = ``fraction`` mu in 10 s, after 1 s to settle."""
    mu = 0.5
    model, data, felt, down = _scene(friction, math.atan(fraction * mu), mu)
    _step(model, data, felt, 1.0)
    x0 = data.xpos[1] @ down
    _step(model, data, felt, 10.0)
    return float(data.xpos[1] @ down - x0)


def _stack_slip_m(friction, fraction: float, seconds: float = 10.0) -> float:
    """How far the top of three layers slides over the one below in ``seconds`` when pushed sideways
    by ``fraction`` mu times its weight, after 1 s to settle."""
    mu = 0.7
    model, data, felt, _ = _scene(friction, 0.0, mu, layers=3)
    _step(model, data, felt, 1.0)
    top = model.nbody - 1
    gap0 = data.xpos[top, 0] - data.xpos[top - 1, 0]
    _step(model, data, felt, seconds, push=(top, [fraction * mu * model.body_mass[top] * G, 0, 0]))
    return float(data.xpos[top, 0] - data.xpos[top - 1, 0] - gap0)


@pytest.mark.parametrize("fraction", [0.5, 0.9])
def test_a_block_below_its_limit_holds(fraction):
    """On the default's friction a block creeps less than 1 % of what it did on the old one (9 mm
    and 28 mm in 10 s at 0.5 and 0.9 of the limit), and under 0.1 mm."""
    soft, held = _block_creep_m(SOFT, fraction), _block_creep_m(DEFAULT, fraction)
    assert soft > 5e-3  # the old friction did creep: millimetres
    assert 0 <= held < 0.01 * soft
    assert held < 1e-4


def test_a_stack_under_a_sideways_load_holds():
    """The top of three layers pushed by half its friction limit slips over the layer below less
    than 1 % of what it did on the old friction (11 mm in 10 s)."""
    soft, held = _stack_slip_m(SOFT, 0.5), _stack_slip_m(DEFAULT, 0.5)
    assert soft > 5e-3
    assert abs(held) < 0.01 * soft


def test_creep_scales_as_one_over_impratio():
    """The soft-constraint law: an elliptic cone's friction rows are regularised impratio times less
    than its normal, and a stuck contact creeps at a speed proportional to that regularisation: ten
    times the impratio, a tenth of the creep."""
    c10 = _block_creep_m(("elliptic", 10.0, 0), 0.5)
    c100 = _block_creep_m(("elliptic", 100.0, 0), 0.5)
    assert c100 / c10 == pytest.approx(0.1, rel=0.02)


def test_noslip_does_not_hold_felt_near_its_limit():
    """Why the default is not MuJoCo's noslip pass on the old cones: it holds a block at half its
    limit, but at 0.9 of it the block creeps as far as with no noslip pass at all."""
    noslip = ("pyramidal", 1.0, 10)
    assert _block_creep_m(noslip, 0.5) < 0.02 * _block_creep_m(SOFT, 0.5)
    assert _block_creep_m(noslip, 0.9) > 0.9 * _block_creep_m(SOFT, 0.9)


def _fit_acceleration(times, positions) -> float:
    return 2.0 * float(np.polyfit(times, positions, 2)[0])


@pytest.mark.parametrize("friction", [SOFT, DEFAULT], ids=["old", "default"])
def test_past_its_limit_a_block_slides_by_coulomb(friction):
    """On a slope of tan a = 1.5 mu a block accelerates at g (sin a - mu cos a), within 1 %."""
    mu = 0.5
    slope = math.atan(1.5 * mu)
    model, data, felt, down = _scene(friction, slope, mu)
    _step(model, data, felt, 0.2)
    times, xs = [], []
    for _ in range(400):
        _step(model, data, felt, DT_S)
        times.append(data.time)
        xs.append(data.xpos[1] @ down)
    assert _fit_acceleration(times, xs) == pytest.approx(G * (math.sin(slope) - mu * math.cos(slope)), rel=0.01)


@pytest.mark.parametrize("friction", [SOFT, DEFAULT], ids=["old", "default"])
def test_past_its_limit_a_pushed_layer_slides_by_coulomb(friction):
    """The top layer pushed by 1.5 mu its weight slides over the one below at (F - mu N) / m =
    0.5 mu g relative to it, within 2 % (the layer below, dragged by mu N, stays held on its own
    larger load)."""
    mu = 0.7
    model, data, felt, _ = _scene(friction, 0.0, mu, layers=3)
    _step(model, data, felt, 1.0)
    top = model.nbody - 1
    push = (top, [1.5 * mu * model.body_mass[top] * G, 0, 0])
    _step(model, data, felt, 0.1, push=push)
    times, gaps = [], []
    for _ in range(300):
        _step(model, data, felt, DT_S, push=push)
        times.append(data.time)
        gaps.append(data.xpos[top, 0] - data.xpos[top - 1, 0])
    assert _fit_acceleration(times, gaps) == pytest.approx(0.5 * mu * G, rel=0.02)
