"""Compressible layers: felt layers under a weight compress as the felt's pressure-strain law
says, whatever MuJoCo's mass normalisation and point count. The expected strain is the law
inverted by hand, eps = 1 - (1 + P / P0)^-b (the code uses secant springs inside MuJoCo's solver),
and at small strain it is Hooke's law of the layer, W h / (E_c A)."""

import mujoco
import numpy as np
import pytest

from quiltroll.felt_contact import FeltContacts, face_compliance
from quiltroll.model.options import set_friction

G = 9.81


def _stack(layers: int, block_kg: float, frag_kg: float, size=(0.15, 0.04, 0.0075), cone="pyramidal"):
    """``layers`` felt fragments stacked on the ground, a rigid block of ``block_kg`` on top, on
    friction cones ``cone`` (the default's elliptic cone at impratio 100, or pyramidal)."""
    spec = mujoco.MjSpec()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    set_friction(spec.option, cone, 100.0 if cone == "elliptic" else 1.0, 0)
    spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.1])
    h = 2 * size[2]
    for k in range(layers):
        body = spec.worldbody.add_body(name=f"layer{k}", pos=[0, 0, (k + 0.5) * h + 1e-4 * k])
        body.add_freejoint()
        body.add_geom(name=f"geom_layer{k}", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(size), mass=frag_kg)
    top = spec.worldbody.add_body(name="block", pos=[0, 0, layers * h + 0.01 + 1e-4 * layers])
    top.add_freejoint()
    top.add_geom(name="block_geom", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.03, 0.01], mass=block_kg)
    model = spec.compile()
    model.opt.timestep = 1e-3
    return model, h


@pytest.mark.parametrize("layers,block_kg,frag_kg,modulus,b", [
    (1, 2.0, 0.02, 5e3, 0.3),    # one light layer, a heavy block: the mass ratio MuJoCo normalises by
    (1, 0.2, 0.2, 5e3, 0.3),     # a heavy layer
    (3, 1.0, 0.05, 20e3, 0.3),   # a stack of three layers, stiffer felt
    (1, 2.0, 0.02, 5e3, 0.5),    # another exponent
    (1, 0.05, 0.02, 5e3, 0.3),   # small strain: Hooke's law
])
@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
def test_layers_under_a_weight_compress_by_their_law(layers, block_kg, frag_kg, modulus, b, cone):
    model, h = _stack(layers, block_kg, frag_kg, cone=cone)
    faces = [(f"geom_layer{k}", 2 * 0.15 * 2 * 0.04, h / 2) for k in range(layers)]
    felt = FeltContacts(*face_compliance(model, faces, modulus), b, model.opt.timestep, 1.0)
    data = mujoco.MjData(model)
    for _ in range(3000):  # 3 s: settled
        mujoco.mj_step1(model, data)
        felt.apply(model, data)
        mujoco.mj_step2(model, data)
    area = 2 * 0.15 * 2 * 0.04
    # each interface is two half-layers (a rigid side counts nothing); interface k from the ground
    # carries the block and the layers above it, each face of it at the strain of that pressure
    p0 = b * modulus
    compression = hooke = 0.0
    for k in range(layers + 1):  # interface k: below layer k (k = layers: below the block)
        load = (block_kg + frag_kg * (layers - k)) * G
        faces = (1 if k == 0 else 2) if k < layers else 1
        strain = 1.0 - (1.0 + load / area / p0) ** (-b)
        compression += faces * strain * h / 2
        hooke += load * faces * h / (2 * modulus * area)
    rigid_top = layers * h + 0.01
    measured = rigid_top - data.xpos[model.body("block").id][2]
    assert felt.capped == 0
    assert measured == pytest.approx(compression, rel=0.03)
    if block_kg < 0.1:  # under 1 % strain: the law is Hooke's
        assert measured == pytest.approx(hooke, rel=0.03)


def test_points_of_a_pair_are_written_together():
    """FeltContacts counts a pair's points as one run of the contact array: MuJoCo's narrow phase
    writes all points of a geom pair at once. Checked on the default roll, 1 s in (the laid quilt,
    the roll and the shaft in contact): no pair's points are split into two runs."""
    from quiltroll import scenario_io
    from quiltroll.engine import Run

    run = Run(scenario_io.default(), duration_s=1.0)
    run.advance()
    st = run.st
    checked = 0
    for _ in range(50):
        st.step()
        d = st.d
        key = d.contact.geom[:d.ncon, 0] * st.m.ngeom + d.contact.geom[:d.ncon, 1]
        starts = np.concatenate([[True], key[1:] != key[:-1]])
        assert len(np.unique(key)) == int(starts.sum())
        checked += int(starts.sum())
    assert checked > 50 * 10  # pairs seen each step: the laid quilt on the roof, the roll, the shaft
