"""Why the wound rows turn relative to the shaft (issue 37 item 2): a measurement on the default.

A covered row (a turn wound over it) keeps turning against the shaft by some degrees. The quilt's
chain is hinged and inextensible and its end is welded to the shaft, so a row's angle about the
axis, counted from the clamp, is fixed by the hinges' distances from the axis alone: a row of
length ``l`` between hinges at radii ``a`` and ``b`` spans the angle ``acos((a^2 + b^2 - l^2) /
(2 a b))``. Summing that over the rows between the clamp and a row predicts its angle from the
radii only. If the prediction follows the measured drift, the drift is the roll reshaping (its
turns pressed smaller or larger), not rows slipping past a stuck chain: they cannot.

The script runs the roll-up (default: the default scenario, whole roll-up) and every second
records, for each row, its angle about the shaft's axis relative to the shaft (``hinge`` angles
from the chain, measured from the fragment bodies' frames), the hinge radii, and the friction
used by the row's contacts with other rows (tangential over ``mu`` times normal force). It prints,
per row covered before the end, the drift from when it was covered to the end (measured against
the shaft and against the clamp's hinge, and predicted from the radii), the change of its hinge's
radius, and the largest and mean friction use of its contacts with other rows while covered (1 is
sliding).

    python bench/roll_drift.py                      # the default, about 1-2 minutes
    python bench/roll_drift.py --set contact.cone=pyramidal --set contact.impratio=1
"""

from __future__ import annotations

import argparse
import math

import mujoco
import numpy as np

from quiltroll import scenario_io
from quiltroll.engine import Run


def _parse_set(items):
    out: dict = {}
    for item in items:
        key, value = item.split("=", 1)
        sec, name = key.split(".")
        try:
            value = float(value) if "." in value or "e" in value else int(value)
        except ValueError:
            pass
        out.setdefault(sec, {})[name] = value
    return out


def _hinge_points(m, d, bodies) -> np.ndarray:
    """(rows + 1, 2) the y, z of each row's upper joint anchor and of the lowest row's far end (the
    rows' local y axis along the quilt, ``ly`` long: the anchor is at the body's origin side)."""
    pts = []
    for b in bodies:
        jid = m.body_jntadr[b]
        anchor = d.xanchor[jid] if jid >= 0 else d.xpos[b]
        pts.append(anchor[1:].copy())
    return np.array(pts)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=None)
    ap.add_argument("--set", action="append", default=[], help="section.key=value overrides")
    ap.add_argument("--every", type=float, default=1.0, help="seconds between samples")
    args = ap.parse_args()
    sc = scenario_io.load(args.scenario) if args.scenario else scenario_io.default()
    if args.set:
        sc = sc.replace(**_parse_set(args.set))
    run = Run(sc)
    st, b = run.st, run.st.b
    m, d = st.m, st.d
    bodies = [int(x) for x in b.frag_body[:, 0]]
    rot = run.probe.rot_qadr
    lengths = np.asarray(sc.row_lengths_m)
    frag_geoms = {}
    for i, body in enumerate(bodies):
        for g in range(m.ngeom):
            if m.geom_bodyid[g] == body:
                frag_geoms[g] = i
    samples = []
    t = 0.0
    while not run.finished and t < run.duration_s:
        t = min(t + args.every, run.duration_s)
        n_total = run.n_steps
        run.n_steps = min(n_total, int(round(t / st.dt)))
        run.advance()
        run.n_steps = n_total
        if run.stop_reason.startswith("diverged"):
            break
        c = b.center_yz(d)
        hinge = _hinge_points(m, d, bodies)
        rel = hinge - c
        radius = np.hypot(rel[:, 0], rel[:, 1])
        polar = np.arctan2(rel[:, 1], rel[:, 0])
        shaft = -float(d.qpos[rot])
        use = np.full((len(bodies), 2), np.nan)  # max, mean friction use of each row's layer contacts
        per_row: dict[int, list[float]] = {}
        f = np.zeros(6)
        for k in range(d.ncon):
            g1, g2 = d.contact.geom[k]
            if g1 in frag_geoms and g2 in frag_geoms:
                mujoco.mj_contactForce(m, d, k, f)
                if f[0] > 1e-9:
                    ratio = math.hypot(f[1], f[2]) / (d.contact.friction[k][0] * f[0])
                    for g in (g1, g2):
                        per_row.setdefault(frag_geoms[g], []).append(ratio)
        for i, vals in per_row.items():
            use[i] = (max(vals), float(np.mean(vals)))
        samples.append({"t": d.time, "radius": radius, "polar": polar, "shaft": shaft, "use": use})
    # the polar angles unwrapped in time, the shaft's winding sense from the last (clamped) row
    polar = np.unwrap(np.array([s["polar"] for s in samples]), axis=0)
    shaft = np.array([s["shaft"] for s in samples])
    radius = np.array([s["radius"] for s in samples])
    ts = np.array([s["t"] for s in samples])
    sense = np.sign((polar[-1, -1] - polar[0, -1]) / (shaft[-1] - shaft[0]))
    rel = sense * polar - shaft[:, None]  # each hinge's angle relative to the shaft [rad]
    # prediction from the radii alone: the angle each row spans between its two hinges, summed from
    # the clamp (the last hinge) up
    a, bb = radius[:, :-1], radius[:, 1:]
    span = np.arccos(np.clip((a ** 2 + bb ** 2 - lengths[None, :-1] ** 2) / (2 * a * bb), -1, 1))
    from_clamp = np.concatenate([np.cumsum(span[:, ::-1], axis=1)[:, ::-1], np.zeros((len(ts), 1))], axis=1)
    print(f"{sc.n_rows} rows, {ts[-1]:.1f} s, {run.stop_reason}; contact {sc.contact.cone} impratio {sc.contact.impratio}")
    print("row  covered at  drift against the shaft, against the clamp's hinge, from the radii alone;"
          "  radius change  friction use max / mean (covered)")
    wound_angle = shaft - shaft[0]
    n_hinge = radius.shape[1]
    for i in range(n_hinge - 1):
        # on the roll: its relative angle stops following the laid quilt, i.e. it has turned with the
        # shaft since; covered one turn later
        turning = np.abs(np.diff(rel[:, i])) < 0.02 * np.abs(np.diff(wound_angle)).clip(1e-9)
        if not turning.any():
            continue
        j = int(np.argmax(turning))
        after = np.nonzero(wound_angle >= wound_angle[j] + 2 * math.pi)[0]
        if len(after) == 0:
            continue
        k = int(after[0])
        drift = math.degrees(rel[-1, i] - rel[k, i])
        to_clamp = math.degrees((rel[-1, i] - rel[-1, -1]) - (rel[k, i] - rel[k, -1]))
        pred = math.degrees(sense * (from_clamp[-1, i] - from_clamp[k, i]))
        use = np.array([s["use"][min(i, len(bodies) - 1)] for s in samples[k:]])
        print(f"{i:3d}  {ts[k]:8.1f} s  {drift:+9.2f} deg  {to_clamp:+9.2f} deg  {pred:+9.2f} deg  "
              f"{1e3 * (radius[-1, i] - radius[k, i]):+7.2f} mm"
              f"   {np.nanmax(use[:, 0]):.2f} / {np.nanmean(use[:, 1]):.2f}")


if __name__ == "__main__":
    main()
