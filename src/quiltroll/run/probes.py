"""Probes: what a run records at each record interval, one probe per layout.

:class:`RollProbe` records the channels of :data:`quiltroll.result.CHANNEL_UNITS` (both layouts),
:class:`DoubleProbe` adds :data:`quiltroll.result.DOUBLE_CHANNEL_UNITS` (the double layout's two
ends, motors, deviation and shaft stress). A probe reads the stepper's state and appends to its
rows; it changes nothing (the stepper wakes the sleepers, on a cadence of its own).
"""

from __future__ import annotations

import math

import numpy as np

from quiltroll import theory
from quiltroll.machine import TubeSection
from quiltroll.result import CHANNEL_UNITS, DOUBLE_CHANNEL_UNITS
from quiltroll.run.stepper import Stepper


class RollProbe:
    """The roll: drive torque, theory, rolled length, radius, slope, shaft position and angle,
    contacts and their depth, work."""

    def __init__(self, st: Stepper):
        sc, b, m = st.sc, st.b, st.m
        self.theory_kw = theory.scenario_parameters(sc) | {"k": sc.theory.rolling_resistance_k}
        self.rot_qadr = int(m.jnt_qposadr[m.joint("shaft_rot").id])
        self.twist_qadr = b.twist_qposadr()
        self.names = list(CHANNEL_UNITS)
        self.rows: dict[str, list] = {k: [] for k in self.names}

    def record(self, st: Stepper, phase: int, side_tq: np.ndarray) -> dict:
        """Append one record; returns what the stop conditions read: ``rolled`` [m], ``pen`` [m]
        (deepest contact), ``ends`` (each end's position, arc position, slope, roof distance) and
        ``u_center`` [m] (the arc position of the roll's contact below the centre)."""
        sc, b, d = st.sc, st.b, st.d
        q, sh = sc.quilt, sc.shaft
        ncon = d.ncon
        pen = float(-d.contact.dist[:ncon].min()) if ncon else 0.0
        ends = {k: st.end_position(k) for k in b.ends}
        if len(ends) == 1:  # single layout: the one "end" is the centre
            center, u_c, slope, axis_to_roof = ends["mid"]
        else:
            center = np.mean([e[0] for e in ends.values()], axis=0)
            u_c, _, slope, axis_to_roof = b.profile.touch(center)
        # lever radius: shaft axis to the midline of the quilt layer entering the roll
        radius = axis_to_roof - 0.5 * q.thickness_m
        rolled = b.u_end0_m - u_c
        # the shaft's own winding angle (about -x); double layout: the mean of its two ends, the
        # right end turned by the twist of every junction (the motors' angles are relative to
        # their housings, which pitch as the frames climb)
        angle = -float(d.qpos[self.rot_qadr] + 0.5 * d.qpos[self.twist_qadr].sum())
        rolled_angle = float(theory.rolled_length_m(max(angle, 0.0), sh.radius_m, q.thickness_m))
        rows, kw = self.rows, self.theory_kw
        rows["t_s"].append(d.time)
        rows["phase"].append(phase)
        rows["torque_Nm"].append(float(side_tq.sum()))
        rows["theory_torque_Nm"].append(float(theory.drive_torque_Nm(max(rolled, 0.0), slope, **kw)))
        rows["theory_torque_angle_Nm"].append(float(theory.drive_torque_Nm(rolled_angle, slope, **kw)))
        rows["rolled_length_m"].append(rolled)
        rows["rolled_length_angle_m"].append(rolled_angle)
        rows["roll_radius_m"].append(radius)
        rows["theory_radius_m"].append(float(theory.spiral_radius_m(max(rolled, 0.0), sh.radius_m, q.thickness_m)))
        rows["slope_deg"].append(math.degrees(slope))
        rows["shaft_y_m"].append(float(center[0]))
        rows["shaft_z_m"].append(float(center[1]))
        rows["shaft_angle_deg"].append(math.degrees(angle))
        rows["shaft_speed_deg_s"].append(math.degrees(float(np.mean(st.omega))))
        rows["contacts"].append(ncon)
        rows["max_penetration_m"].append(pen)
        rows["motor_work_J"].append(st.work_J)
        return {"rolled": rolled, "pen": pen, "ends": ends, "u_center": u_c}


class DoubleProbe(RollProbe):
    """The double layout: the roll's channels and each end's motor, travel and slope, the
    deviation of the two ends, the correction, and the shaft's largest moments and stress."""

    def __init__(self, st: Stepper):
        super().__init__(st)
        m, b, sh = st.m, st.b, st.sc.shaft
        self.tube = TubeSection(sh.diameter_m, sh.inner_diameter_m)
        twist, bend = np.array(b.twist_dofs, dtype=int), np.array(b.bend_dofs, dtype=int).reshape(-1, 2)
        self.n_twist = len(twist)
        # internal moments of the compliant shaft = spring + damper torque of its junction joints
        self.jdofs = np.concatenate([twist, bend.reshape(-1)])
        self.j_qadr = m.jnt_qposadr[m.dof_jntid[self.jdofs]]
        self.j_k = m.jnt_stiffness[m.dof_jntid[self.jdofs]]
        self.j_b = m.dof_damping[self.jdofs]
        self.seg_body = np.array([m.body(f"shaft_s{i:02d}").id for i in range(1, st.sc.machine.shaft_segments)], dtype=int)
        self.end_site = [m.site(f"end_{side}").id for side in ("left", "right")]
        self.names += list(DOUBLE_CHANNEL_UNITS)
        self.rows.update({k: [] for k in DOUBLE_CHANNEL_UNITS})

    def record(self, st: Stepper, phase: int, side_tq: np.ndarray) -> dict:
        out = super().record(st, phase, side_tq)
        sc, b, d, rows, ends = st.sc, st.b, st.d, self.rows, out["ends"]
        for i, side in enumerate(st.sides):
            _, u_s, sl_s, _ = ends[side]
            rows[f"torque_{side}_Nm"].append(float(side_tq[i]))
            rows[f"current_{side}_A"].append(sc.motor.no_load_current_A + abs(side_tq[i]) / sc.motor.torque_constant_Nm_A)
            rows[f"position_{side}_m"].append(b.u_end0_m - u_s)
            rows[f"slope_{side}_deg"].append(math.degrees(sl_s))
            rows[f"speed_{side}_deg_s"].append(math.degrees(float(st.omega[i])))
        rows["deviation_m"].append(ends["right"][1] - ends["left"][1])
        rows["deviation_deg"].append(math.degrees(ends["right"][2] - ends["left"][2]))
        rows["correction"].append(st.correction)
        # the shaft in the roof plane: the skew of the chord of its ends, and how far its
        # junctions bow off that chord, up the roof positive (the largest, signed)
        p_l, p_r = d.site_xpos[self.end_site[0]], d.site_xpos[self.end_site[1]]
        chord = p_r - p_l
        rows["skew_deg"].append(math.degrees(math.atan2(ends["right"][1] - ends["left"][1], float(chord[0]))))
        off = d.xpos[self.seg_body] - p_l
        off -= np.outer(off @ chord / (chord @ chord), chord)
        up = -b.profile.downhill(out["u_center"])  # the centre: the mean of the two ends
        bow = off[:, 1:] @ up
        rows["bow_m"].append(float(bow[np.argmax(np.abs(bow))]) if len(bow) else 0.0)
        # winding angle of the right end less the left's (the motors wind about -x)
        rows["twist_deg"].append(-math.degrees(float(d.qpos[self.twist_qadr].sum())))
        moment = self.j_k * d.qpos[self.j_qadr] + self.j_b * d.qvel[self.jdofs]
        m_twist = moment[: self.n_twist]
        m_bend = moment[self.n_twist:].reshape(-1, 2)
        torsion = np.concatenate([np.abs(side_tq), np.abs(m_twist)])
        bending = np.hypot(m_bend[:, 0], m_bend[:, 1])
        rows["torsion_max_Nm"].append(float(torsion.max()))
        rows["bending_max_Nm"].append(float(bending.max()) if len(bending) else 0.0)
        s_end = self.tube.von_mises_Pa(np.abs(side_tq), 0.0)
        s_mid = self.tube.von_mises_Pa(m_twist, bending)
        rows["stress_max_Pa"].append(float(max(s_end.max(), s_mid.max() if len(s_mid) else 0.0)))
        return out


def probe_for(st: Stepper) -> RollProbe:
    """The probe of the stepper's layout."""
    return DoubleProbe(st) if st.double else RollProbe(st)
