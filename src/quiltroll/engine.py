"""Stepping, bushing forces and sensors -> :class:`~quiltroll.result.Result` (the only mj_step caller).

Each step: ``mj_step1`` (positions, velocities), the lateral bushing wrenches in numpy written to
``xfrc_applied``, ``mj_step2`` (forces, constraint solve, integration). The drive is a position
servo following the speed ramp ``theta_ref(t)`` (speed ramped up linearly over
:data:`quiltroll.drive.RAMP_S`), so ``actuator_force`` is the motor torque the roll-up needs.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from quiltroll import theory
from quiltroll.drive import RAMP_S, reference_angle_rad
from quiltroll.felt_contact import FeltContacts
from quiltroll.model import Built, build
from quiltroll.provenance import versions
from quiltroll.result import CHANNEL_UNITS, DOUBLE_CHANNEL_UNITS, Result, summarize
from quiltroll.scenario import AUTO, Scenario
from quiltroll.sleeping import LaidQuilt, sleep_ahead_m



@dataclass
class EnergyLedger:
    """Energy bookkeeping [J] of a run (with ``energy=True``).

    ``motor_J`` work of the drive; ``constraint_J`` work of contact and equality forces (negative:
    dissipated by friction and soft contacts); ``hinge_damping_J``, ``bushing_damping_J``
    dissipated by joint and bushing damping; ``bushing_elastic_J`` stored in the bushings;
    ``potential_J``, ``kinetic_J`` MuJoCo's gravitational potential and kinetic energy.
    """

    motor_J: float = 0.0
    constraint_J: float = 0.0
    hinge_damping_J: float = 0.0
    bushing_damping_J: float = 0.0
    bushing_elastic_J: float = 0.0
    potential_J: float = 0.0
    kinetic_J: float = 0.0
    potential0_J: float = 0.0
    kinetic0_J: float = 0.0

    @property
    def residual_J(self) -> float:
        """Motor work not accounted for by energy gained or dissipated (0 for a perfect balance)."""
        gained = (self.potential_J - self.potential0_J) + (self.kinetic_J - self.kinetic0_J) + self.bushing_elastic_J
        lost = -self.constraint_J + self.hinge_damping_J + self.bushing_damping_J
        return self.motor_J - gained - lost


IN_STEP_DEG = 0.5
"""Slope deviation [deg] under which the two shaft ends count as back in step."""

RELEASED_M = 0.05
"""A release stops when less than this much quilt [m] is left on the roll."""


def auto_duration_s(sc: Scenario) -> float:
    """1.5x the theory's time to wind all but ``stop_margin_m`` of the quilt (Eq. 11) [s];
    twice that for a release (wind, then unwind)."""
    q = sc.quilt
    angle = theory.spiral_angle_rad(q.length_m - sc.numerics.stop_margin_m, sc.shaft.radius_m, q.thickness_m)
    one_way = 1.5 * (float(angle) / math.radians(sc.drive.speed_deg_s) + RAMP_S)
    return 2.0 * one_way if sc.drive.direction == "release" else one_way


class _SpeedProgramme:
    """Winding-positive speed set-point [rad/s] and its integral: ramp up; for a release, on
    :meth:`reverse` ramp over ``2 RAMP_S`` to the reverse speed."""

    def __init__(self, speed_rad_s: float):
        self.speed = speed_rad_s
        self.t_rev: float | None = None
        self.angle_rev = 0.0

    def reverse(self, t_s: float) -> None:
        self.t_rev = t_s
        self.angle_rev = reference_angle_rad(t_s, self.speed)

    def omega(self, t_s: float) -> float:
        if self.t_rev is None:
            return self.speed * min(t_s / RAMP_S, 1.0)
        return self.speed * max(1.0 - (t_s - self.t_rev) / RAMP_S, -1.0)

    def angle(self, t_s: float) -> float:
        if self.t_rev is None:
            return reference_angle_rad(t_s, self.speed)
        tau = t_s - self.t_rev
        ramp = 2.0 * RAMP_S
        if tau < ramp:
            return self.angle_rev + self.speed * (tau - 0.5 * tau * tau / RAMP_S)
        return self.angle_rev + self.speed * (ramp - 0.5 * ramp * ramp / RAMP_S) - self.speed * (tau - ramp)


def simulate(sc: Scenario, *, duration_s: float | None = None,
             progress: Callable[[float, float], None] | None = None,
             should_stop: Callable[[], bool] | None = None,
             energy: bool = False, keep_states: bool | float = False, built: Built | None = None) -> Result:
    """Run the roll-up (or roll-up and release) of scenario ``sc`` and return its :class:`Result`.

    ``duration_s`` overrides ``numerics.duration_s``; ``progress(t_s, duration_s)`` is called
    about every simulated half second; ``energy`` fills ``summary["energy"]`` with the energy
    ledger; ``keep_states`` stores ``qpos`` in ``result.states`` (``t_s``, ``qpos``, ``record``: the
    row of the channels it belongs to), at every record if ``True`` or about every
    ``keep_states`` seconds if a number (for replay and rendering).
    A run stops when the quilt is wound (``stop_reason = "wound"``; with ``direction =
    "release"`` the drive then reverses and the run stops when it is unwound, ``"released"``),
    at the duration (``"duration"``), on divergence (``"diverged: ..."``, ``stable = false``), or
    at the first record after ``should_stop()`` turns true (``"interrupted"``, e.g. a
    :class:`quiltroll.interrupt.StopRequest`), keeping what was recorded up to then.
    """
    from quiltroll.machine import SyncController, TubeSection

    wall0 = time.perf_counter()
    b = built or build(sc, energy=energy)
    ahead_m = sleep_ahead_m(sc)
    energy_off = energy and not b.model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_ENERGY
    # the laid quilt's sleep changes model fields, and a model built without energies gets them:
    # on a copy the run owns
    m = copy.copy(b.model) if ahead_m > 0 or energy_off else b.model
    if energy_off:
        m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    d = mujoco.MjData(m)
    q, sh = sc.quilt, sc.shaft
    dt = m.opt.timestep
    if duration_s is None:
        duration_s = auto_duration_s(sc) if sc.numerics.duration_s == AUTO else float(sc.numerics.duration_s)
    double = sc.machine.layout == "double"
    prog = _SpeedProgramme(math.radians(sc.drive.speed_deg_s))
    n_steps = int(round(duration_s / dt))
    n_rec = max(1, int(round(sc.numerics.record_interval_s / dt)))
    n_ctl = max(1, int(round(sc.control.period_s / dt)))
    wound_at = q.length_m - sc.numerics.stop_margin_m
    theory_kw = theory.scenario_parameters(sc) | {"k": sc.theory.rolling_resistance_k}
    bush = b.bushings
    has_bush = len(bush) > 0
    xfrc = d.xfrc_applied
    max_pen = sc.max_penetration_m
    felt = (FeltContacts(*b.felt_compliance, q.compression_exponent, dt, sc.contact.dampratio)
            if b.felt_compliance is not None else None)
    sides = list(b.drives)
    acts = np.array([b.drives[k][0] for k in sides])
    signs = np.array([b.drives[k][1] for k in sides])
    mismatch = np.array([1 + 0.5 * sc.drive.speed_mismatch, 1 - 0.5 * sc.drive.speed_mismatch]) if double else np.ones(1)
    sync = SyncController(sc.control.kp_per_m, sc.control.ki_per_m_s, sc.control.max_correction)
    correction = 0.0
    tube = TubeSection(sh.diameter_m, sh.inner_diameter_m)
    twist, bend = np.array(b.twist_dofs, dtype=int), np.array(b.bend_dofs, dtype=int).reshape(-1, 2)
    # internal moments of the compliant shaft = spring + damper torque of its junction joints
    jdofs = np.concatenate([twist, bend.reshape(-1)])
    j_qadr = m.jnt_qposadr[m.dof_jntid[jdofs]]
    j_k = m.jnt_stiffness[m.dof_jntid[jdofs]]
    j_b = m.dof_damping[jdofs]
    damping = m.dof_damping  # live: sleeping fragments' lock damping included
    bad_state = {mujoco.mjtWarning.mjWARN_BADQPOS: "position", mujoco.mjtWarning.mjWARN_BADQVEL: "velocity",
                 mujoco.mjtWarning.mjWARN_BADQACC: "acceleration"}
    ledger = EnergyLedger() if energy else None
    jv = np.zeros(0)
    if energy:
        mujoco.mj_forward(m, d)
        ledger.potential0_J, ledger.kinetic0_J = float(d.energy[0]), float(d.energy[1])

    def end_position(side):
        """Position (y, z), arc position u [m], slope [rad] and roof distance of a shaft end."""
        yz = b.end_yz(d, side)
        u, _, slope, dist = b.profile.touch(yz)
        return yz, u, slope, dist

    laid = None
    if ahead_m > 0:
        laid = LaidQuilt(b, m, d, ahead_m)
        laid.start(min(end_position(k)[1] for k in b.ends))
        xfrc[:] = laid.support
    rot_qadr = int(m.jnt_qposadr[m.joint("shaft_rot").id])
    twist_qadr = j_qadr[: len(twist)]

    names = list(CHANNEL_UNITS) + (list(DOUBLE_CHANNEL_UNITS) if double else [])
    rows: dict[str, list] = {k: [] for k in names}
    states: list[np.ndarray] = []
    state_rows: list[int] = []
    n_state = 1 if keep_states is True else max(1, int(round(float(keep_states) / (n_rec * dt)))) if keep_states else 0
    torque_acc = np.zeros(len(sides))
    work = 0.0
    stop_reason = "duration"
    stable = True
    next_progress = 0.0
    phase = 0
    for step in range(1, n_steps + 1):
        t_next = d.time + dt
        if double:
            if sc.control.enabled and d.time >= sc.control.start_s and (step - 1) % n_ctl == 0:
                _, u_l, _, _ = end_position("left")
                _, u_r, _, _ = end_position("right")
                correction = sync.update(u_r - u_l, n_ctl * dt)
            cmd = prog.omega(t_next) * mismatch * np.array([1 - 0.5 * correction, 1 + 0.5 * correction])
            d.ctrl[acts] = signs * cmd
        else:
            d.ctrl[acts[0]] = signs[0] * prog.angle(t_next)
        mujoco.mj_step1(m, d)
        if felt is not None:
            felt.apply(m, d)
        if has_bush:
            bush.add_to(xfrc, d.xmat, d.xipos, d.cvel, d.subtree_com)
        mujoco.mj_step2(m, d)
        if has_bush:  # back to the sleepers' carried weight (or nothing) for the next step
            xfrc[:] = 0.0 if laid is None else laid.support
        tau = signs * d.actuator_force[acts]
        omega = signs * d.actuator_velocity[acts]
        torque_acc += tau
        work += float(tau @ omega) * dt
        if energy:
            if jv.shape[0] != d.nefc:
                jv = np.zeros(d.nefc)
            mujoco.mj_mulJacVec(m, d, jv, d.qvel)
            ledger.constraint_J += float(d.efc_force @ jv) * dt
            ledger.hinge_damping_J += float(damping @ (d.qvel * d.qvel)) * dt
            ledger.bushing_damping_J += bush.power_W * dt
        if step % n_rec and step != n_steps:
            continue
        # --- record
        n_in = step % n_rec or n_rec
        bad = [what for w, what in bad_state.items() if d.warning[w].number > 0]
        if bad or not np.all(np.isfinite(d.qpos)):
            stop_reason, stable = f"diverged: bad {' and '.join(bad or ['position'])} at t = {d.time:.3f} s", False
            break
        ncon = d.ncon
        pen = float(-d.contact.dist[:ncon].min()) if ncon else 0.0
        ends = {k: end_position(k) for k in b.ends}
        # wake the sleepers the roll has come near (its end farthest up the roof)
        if laid is not None:
            laid.track_creep()
            if laid.update(min(e[1] for e in ends.values())):
                xfrc[:] = laid.support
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
        angle = -float(d.qpos[rot_qadr] + 0.5 * d.qpos[twist_qadr].sum())
        rolled_angle = float(theory.rolled_length_m(max(angle, 0.0), sh.radius_m, q.thickness_m))
        side_tq = torque_acc / n_in
        rows["t_s"].append(d.time)
        rows["phase"].append(phase)
        rows["torque_Nm"].append(float(side_tq.sum()))
        rows["theory_torque_Nm"].append(float(theory.drive_torque_Nm(max(rolled, 0.0), slope, **theory_kw)))
        rows["theory_torque_angle_Nm"].append(float(theory.drive_torque_Nm(rolled_angle, slope, **theory_kw)))
        rows["rolled_length_m"].append(rolled)
        rows["rolled_length_angle_m"].append(rolled_angle)
        rows["roll_radius_m"].append(radius)
        rows["theory_radius_m"].append(float(theory.spiral_radius_m(max(rolled, 0.0), sh.radius_m, q.thickness_m)))
        rows["slope_deg"].append(math.degrees(slope))
        rows["shaft_y_m"].append(float(center[0]))
        rows["shaft_z_m"].append(float(center[1]))
        rows["shaft_angle_deg"].append(math.degrees(angle))
        rows["shaft_speed_deg_s"].append(math.degrees(float(np.mean(omega))))
        rows["contacts"].append(ncon)
        rows["max_penetration_m"].append(pen)
        rows["motor_work_J"].append(work)
        if double:
            for i, side in enumerate(sides):
                _, u_s, sl_s, _ = ends[side]
                rows[f"torque_{side}_Nm"].append(float(side_tq[i]))
                rows[f"current_{side}_A"].append(sc.motor.no_load_current_A + abs(side_tq[i]) / sc.motor.torque_constant_Nm_A)
                rows[f"position_{side}_m"].append(b.u_end0_m - u_s)
                rows[f"slope_{side}_deg"].append(math.degrees(sl_s))
                rows[f"speed_{side}_deg_s"].append(math.degrees(float(omega[i])))
            rows["deviation_m"].append(ends["right"][1] - ends["left"][1])
            rows["deviation_deg"].append(math.degrees(ends["right"][2] - ends["left"][2]))
            rows["correction"].append(correction)
            moment = j_k * d.qpos[j_qadr] + j_b * d.qvel[jdofs]
            m_twist = moment[: len(twist)]
            m_bend = moment[len(twist):].reshape(-1, 2)
            torsion = np.concatenate([np.abs(side_tq), np.abs(m_twist)])
            bending = np.hypot(m_bend[:, 0], m_bend[:, 1])
            rows["torsion_max_Nm"].append(float(torsion.max()))
            rows["bending_max_Nm"].append(float(bending.max()) if len(bending) else 0.0)
            s_end = tube.von_mises_Pa(np.abs(side_tq), 0.0)
            s_mid = tube.von_mises_Pa(m_twist, bending)
            rows["stress_max_Pa"].append(float(max(s_end.max(), s_mid.max() if len(s_mid) else 0.0)))
        if n_state and (len(rows["t_s"]) - 1) % n_state == 0:
            states.append(d.qpos.copy())
            state_rows.append(len(rows["t_s"]) - 1)
        torque_acc[:] = 0.0
        if progress is not None and d.time >= next_progress:
            progress(d.time, duration_s)
            next_progress = d.time + 0.5
        if should_stop is not None and should_stop():  # SIGINT / SIGTERM: keep this record, stop
            stop_reason = "interrupted"
            break
        if pen > max_pen:
            stop_reason, stable = (f"diverged: penetration {pen * 1e3:.1f} mm > numerics.max_penetration_m "
                                   f"at t = {d.time:.3f} s"), False
            break
        if phase == 0 and rolled >= wound_at:
            if sc.drive.direction == "release":
                phase = 1
                prog.reverse(d.time)
            else:
                stop_reason = "wound"
                break
        elif phase == 1 and rolled <= RELEASED_M:
            stop_reason = "released"
            break
    if progress is not None:
        progress(min(d.time, duration_s), duration_s)
    last = len(rows["t_s"]) - 1
    if n_state and last >= 0 and state_rows[-1] != last and rows["t_s"][last] == d.time:
        states.append(d.qpos.copy())  # always keep the final state
        state_rows.append(last)

    channels = {k: np.asarray(v, dtype=float) for k, v in rows.items()}
    # roll-up statistics after the drive's speed ramp (and the record interval that ends it); the
    # start-up transient is reported apart
    ramp_end = RAMP_S + sc.numerics.record_interval_s
    up = (channels["phase"] == 0) & (channels["t_s"] > ramp_end + 1e-9)
    summary = summarize({k: v[up] for k, v in channels.items()})
    start = channels["t_s"] <= ramp_end + 1e-9
    summary["startup_max_torque_Nm"] = float(channels["torque_Nm"][start].max()) if start.any() else None
    summary.update({
        "sim_s": float(d.time),
        "wall_s": time.perf_counter() - wall0,
        "dt_s": dt,
        "dt_limits_s": b.dt_limits_s,
        "steps": int(round(d.time / dt)),
        "stable": stable,
        "stop_reason": stop_reason,
        "layout": sc.machine.layout,
        "fragments": int(sc.n_rows * q.n_columns),
        "bushings": len(bush),
        "bushing_stiffness": bush.stiffness_summary(),
        "felt_contacts": ({"compression_modulus_Pa": q.compression_modulus_Pa, "points_per_step":
                           felt.points / max(1, int(round(d.time / dt))),
                           "capped_fraction": felt.capped / felt.points if felt.points else 0.0}
                          if felt is not None else None),
        "mean_contacts": float(channels["contacts"].mean()) if len(channels["contacts"]) else 0.0,
        "final_rolled_length_m": float(channels["rolled_length_m"][-1]) if len(channels["t_s"]) else 0.0,
        "motor_work_J": work,
        "warnings": list(b.warnings),
        "versions": versions(),
        "sleep": ({"ahead_m": ahead_m, "asleep_at_start": laid.n_at_start, "asleep_at_end": laid.n_asleep,
                   "max_creep_m": laid.max_creep_m}
                  if laid is not None else {"ahead_m": 0.0}),
    })
    summary["wall_s_per_sim_s"] = summary["wall_s"] / summary["sim_s"] if summary["sim_s"] > 0 else None
    if sc.drive.direction == "release":
        summary["release"] = summarize_release(channels)
    if double and len(channels["t_s"]):
        summary.update(summarize_double(channels, sh.yield_strength_Pa))
        if summary["min_safety_factor"] < sh.min_safety_factor:
            summary["warnings"].append(
                f"shaft safety factor {summary['min_safety_factor']:.2f} at t = {summary['t_at_min_safety_s']:.1f} s "
                f"is below shaft.min_safety_factor = {sh.min_safety_factor}")
    if energy:
        ledger.bushing_elastic_J = bush.energy_J
        ledger.potential_J, ledger.kinetic_J = float(d.energy[0]), float(d.energy[1])
        ledger.motor_J = work
        summary["energy"] = {k: getattr(ledger, k) for k in ledger.__dataclass_fields__} | {
            "residual_J": ledger.residual_J}
    st = ({"qpos": np.array(states), "record": np.array(state_rows, dtype=int),
           "t_s": channels["t_s"][state_rows]} if n_state else {})
    return Result(channels=channels, summary=summary, scenario_toml=sc.dumps(), states=st)


def summarize_release(ch: dict[str, np.ndarray]) -> dict:
    """Torque figures of the release phase (drive reversed) [N m]. The torque (winding sense) stays
    positive while the motor holds the roll's weight on the slope; its power is then negative."""
    rel = ch["phase"] == 1
    if not rel.any():
        return {"started": False}
    tq = ch["torque_Nm"][rel]
    return {"started": True, "t_start_s": float(ch["t_s"][rel][0]), "min_torque_Nm": float(tq.min()),
            "max_torque_Nm": float(tq.max()), "mean_torque_Nm": float(tq.mean()),
            "final_rolled_length_m": float(ch["rolled_length_m"][rel][-1])}


def summarize_double(ch: dict[str, np.ndarray], yield_Pa: float) -> dict:
    """Deviation and shaft-strength figures of a double-layout run."""
    dev = ch["deviation_deg"]
    i = int(np.argmax(np.abs(dev)))
    back = np.nonzero(np.abs(dev[i:]) < IN_STEP_DEG)[0]
    j = int(np.argmax(ch["stress_max_Pa"]))
    stress = float(ch["stress_max_Pa"][j])
    return {
        "max_deviation_deg": float(dev[i]),
        "t_at_max_deviation_s": float(ch["t_s"][i]),
        "max_deviation_m": float(ch["deviation_m"][int(np.argmax(np.abs(ch["deviation_m"])))]),
        "t_back_in_step_s": float(ch["t_s"][i + back[0]]) if len(back) and abs(dev[i]) >= IN_STEP_DEG else None,
        "final_deviation_deg": float(dev[-1]),
        "max_torque_left_Nm": float(ch["torque_left_Nm"].max()),
        "max_torque_right_Nm": float(ch["torque_right_Nm"].max()),
        "max_current_left_A": float(ch["current_left_A"].max()),
        "max_current_right_A": float(ch["current_right_A"].max()),
        "max_torsion_Nm": float(ch["torsion_max_Nm"].max()),
        "max_bending_Nm": float(ch["bending_max_Nm"].max()),
        "max_von_mises_Pa": stress,
        "min_safety_factor": yield_Pa / stress if stress > 0 else float("inf"),
        "t_at_min_safety_s": float(ch["t_s"][j]),
    }
