"""Where the contacts dissipate (issue 37): the energy ledger's constraint work split by contact
class and by row.

The energy ledger books the contact and equality forces' work, ``efc_force . J qvel`` per step
(:class:`quiltroll.run.ledger.EnergyLedger`). Here the same sum is split into classes: the quilt on
the roof or ground, layer on layer, the quilt on the shaft, and the equalities (the clamp's welds).
Each class is split again into the contacts' normal rows (the felt springs' damping, as the felt is
pressed and let go) and their friction rows (sliding). That takes an elliptic cone, whose normal and
friction rows are separate; on a pyramid every row mixes both, and only the class total is printed.

The semi-analytic roll's work by term is printed beside it. Its conservative terms (lift, pickup,
curvature, bending) are set against MuJoCo's potential energy gained, and its dissipative ones
(rolling resistance ``k``, the step) against the contacts' loss.

    python bench/contact_dissipation.py           # the default's whole roll-up, about 2 minutes
    python bench/contact_dissipation.py --set contact.cone=pyramidal --set contact.impratio=1
"""

from __future__ import annotations

import argparse

import mujoco
import numpy as np

from quiltroll import roll_model, scenario_io
from quiltroll.engine import Run
from quiltroll.geometry import build_profile

CLASSES = ("roof", "layers", "shaft", "other")
"""Quilt on roof or ground, quilt on quilt, quilt on the machine, the machine on the world."""


def _classes(m, frag_bodies: set[int]) -> np.ndarray:
    """Per geom: 0 world (roof, ground), 1 fragment, 2 the machine (the shaft; in the double layout
    its frames and wheels too)."""
    return np.array([0 if b == 0 else 1 if b in frag_bodies else 2 for b in m.geom_bodyid])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", action="append", default=[], help="section.key=value overrides")
    args = ap.parse_args()
    sc = scenario_io.default()
    for item in args.set:
        key, value = item.split("=", 1)
        sec, name = key.split(".")
        try:
            value = float(value)
        except ValueError:
            pass
        sc = sc.replace(**{sec: {name: value}})
    run = Run(sc, energy=True)
    st = run.st
    m, d = st.m, st.d
    frags = {int(b) for b in st.b.frag_body.ravel()}
    kind = _classes(m, frags)
    elliptic = m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    work = {(c, part): 0.0 for c in CLASSES for part in ("normal", "friction", "all")}
    work[("equality", "all")] = 0.0
    per_row = np.zeros(st.b.frag_body.shape[0])
    row_of_body = {int(b): i for i, b in enumerate(st.b.frag_body[:, 0])}
    step = st.step
    dt = st.dt

    def booked_step():
        step()
        n = d.nefc
        if n == 0:
            return
        jv = np.zeros(n)
        mujoco.mj_mulJacVec(m, d, jv, d.qvel)
        power = d.efc_force[:n] * jv * dt
        types = d.efc_type[:n]
        ids = d.efc_id[:n]
        is_contact = ((types == mujoco.mjtConstraint.mjCNSTR_CONTACT_ELLIPTIC)
                      | (types == mujoco.mjtConstraint.mjCNSTR_CONTACT_PYRAMIDAL)
                      | (types == mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS))
        eq = types == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        work[("equality", "all")] += float(power[eq].sum())
        if not is_contact.any():
            return
        rows = np.nonzero(is_contact)[0]
        con = ids[rows]
        g = d.contact.geom[con]
        k = np.sort(kind[g], axis=1)
        pair = k[:, 0] * 3 + k[:, 1]  # (0, 1) roof, (1, 1) layers, (1, 2) shaft, else the machine on the world
        cls = np.select([pair == 1, pair == 4, pair == 5], [0, 1, 2], 3)
        first = d.contact.efc_address[con] == rows
        for c, name in enumerate(CLASSES):
            sel = cls == c
            if sel.any():
                p = power[rows[sel]]
                work[(name, "all")] += float(p.sum())
                if elliptic:
                    work[(name, "normal")] += float(p[first[sel]].sum())
                    work[(name, "friction")] += float(p[~first[sel]].sum())
        lay = cls == 1
        if lay.any():
            for side in (0, 1):
                bodies = m.geom_bodyid[g[lay, side]]
                np.add.at(per_row, [row_of_body.get(int(b), 0) for b in bodies], 0.5 * power[rows[lay]])

    st.step = booked_step
    run.advance()
    s = run.result().summary.to_dict()
    e = s["energy"]
    print(f"{sc.n_rows} rows, {s['sim_s']:.2f} s, {s['stop_reason']}; contact {sc.contact.cone} impratio "
          f"{sc.contact.impratio}; 1 s peak {s['peak_1s_Nm']:.2f} N m, mean {s['mean_torque_Nm']:.2f} N m")
    print(f"ledger: motor {e['motor_J']:.1f} J, potential gained {e['potential_J'] - e['potential0_J']:.1f} J, "
          f"constraints {e['constraint_J']:.1f} J, hinge damping {e['hinge_damping_J']:.2f} J, residual {e['residual_J']:.2f} J")
    total = sum(work[(c, "all")] for c in CLASSES) + work[("equality", "all")]
    print(f"constraint work split (sum {total:.1f} J):")
    for c in CLASSES:
        extra = (f" (normal rows {work[(c, 'normal')]:.1f}, friction rows {work[(c, 'friction')]:.1f})"
                 if elliptic else "")
        print(f"  {c:8s} {work[(c, 'all')]:8.1f} J{extra}")
    print(f"  equality {work[('equality', 'all')]:8.1f} J")
    worst = np.argsort(per_row)[:5]
    print("rows losing most on layer contacts:", ", ".join(f"row {i} {per_row[i]:.1f} J" for i in worst))
    inp = roll_model.RollInputs.from_scenario(sc)
    ch = roll_model.roll_up(inp, build_profile(sc.greenhouse, sc.base_dir))
    angle = np.radians(ch["shaft_angle_deg"])
    terms = {c: float(np.trapezoid(ch[f"torque_{c}_Nm"], angle)) for c in roll_model.COMPONENTS}
    conservative = terms["lift"] + terms["pickup"] + terms["curvature"] + terms["bending"]
    print("semi-analytic roll, work by term [J]: " + ", ".join(f"{c} {v:.1f}" for c, v in terms.items())
          + f"; conservative {conservative:.1f}, dissipative (rolling + step) {terms['rolling'] + terms['step']:.1f}")


if __name__ == "__main__":
    main()
