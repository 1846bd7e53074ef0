"""Stepping, bushing forces and sensors -> :class:`~quiltroll.result.Result` (the only mj_step caller).

Each step: ``mj_step1`` (positions, velocities), the lateral bushing wrenches in numpy written to
``xfrc_applied``, ``mj_step2`` (forces, constraint solve, integration). The drive is a position
servo following the speed ramp ``theta_ref(t)`` (speed ramped up linearly over
:data:`quiltroll.drive.RAMP_S`), so ``actuator_force`` is the motor torque the roll-up needs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from quiltroll import theory
from quiltroll.drive import RAMP_S, reference_angle_rad
from quiltroll.model import Built, build
from quiltroll.result import CHANNEL_UNITS, Result, summarize
from quiltroll.scenario import AUTO, Scenario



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


def auto_duration_s(sc: Scenario) -> float:
    """1.5x the theory's time to wind all but ``stop_margin_m`` of the quilt (Eq. 11) [s]."""
    q = sc.quilt
    angle = theory.spiral_angle_rad(q.length_m - sc.numerics.stop_margin_m, sc.shaft.radius_m, q.thickness_m)
    return 1.5 * (float(angle) / math.radians(sc.drive.speed_deg_s) + RAMP_S)


def simulate(sc: Scenario, *, duration_s: float | None = None,
             progress: Callable[[float, float], None] | None = None,
             energy: bool = False, keep_states: bool = False, built: Built | None = None) -> Result:
    """Run the roll-up of scenario ``sc`` and return its :class:`Result`.

    ``duration_s`` overrides ``numerics.duration_s``; ``progress(t_s, duration_s)`` is called
    about every simulated half second; ``energy`` fills ``summary["energy"]`` with the energy
    ledger; ``keep_states`` stores ``qpos`` at each record in ``result.states``.
    A run stops when the quilt is wound (``stop_reason = "wound"``), at the duration
    (``"duration"``), or on divergence (``"diverged: ..."``, ``stable = false``), keeping what was
    recorded up to then.
    """
    wall0 = time.perf_counter()
    b = built or build(sc, energy=energy)
    m = b.model
    d = mujoco.MjData(m)
    q, sh = sc.quilt, sc.shaft
    dt = m.opt.timestep
    if duration_s is None:
        duration_s = auto_duration_s(sc) if sc.numerics.duration_s == AUTO else float(sc.numerics.duration_s)
    speed = math.radians(sc.drive.speed_deg_s)
    n_steps = int(round(duration_s / dt))
    n_rec = max(1, int(round(sc.numerics.record_interval_s / dt)))
    iy, iz, ia = b.shaft_qpos
    dof = b.shaft_dof
    wound_at = q.length_m - sc.numerics.stop_margin_m
    theory_kw = dict(width_m=q.width_m, areal_density_kg_m2=q.areal_density_kg_m2, shaft_mass_kg=sh.mass_kg,
                     shaft_radius_m=sh.radius_m, thickness_m=q.thickness_m, k=sc.theory.rolling_resistance_k)
    bush = b.bushings
    implicit = sc.numerics.bushing_integration == "implicit"
    xfrc = d.xfrc_applied
    damping = m.dof_damping.copy()
    damping[dof] = 0.0
    badqacc = mujoco.mjtWarning.mjWARN_BADQACC
    ledger = EnergyLedger() if energy else None
    jv = np.zeros(0)
    if energy:
        mujoco.mj_forward(m, d)
        ledger.potential0_J, ledger.kinetic0_J = float(d.energy[0]), float(d.energy[1])

    rows: dict[str, list] = {k: [] for k in CHANNEL_UNITS}
    states: list[np.ndarray] = []
    torque_acc = 0.0
    work = 0.0
    stop_reason = "duration"
    stable = True
    next_progress = 0.0
    for step in range(1, n_steps + 1):
        d.ctrl[0] = -reference_angle_rad(d.time + dt, speed)
        mujoco.mj_step1(m, d)
        if len(bush):
            fi, ti, fj, tj = bush.wrench(d.xmat, d.xipos, d.cvel, d.subtree_com, dt, implicit)
            xfrc[bush.bi, :3] = fi
            xfrc[bush.bi, 3:] = ti
            xfrc[bush.bj, :3] += fj
            xfrc[bush.bj, 3:] += tj
        mujoco.mj_step2(m, d)
        if len(bush):
            xfrc[:] = 0.0
        tau = -float(d.actuator_force[0])
        omega = -float(d.qvel[dof])
        torque_acc += tau
        work += tau * omega * dt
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
        if not np.all(np.isfinite(d.qpos)) or d.warning[badqacc].number > 0:
            stop_reason, stable = f"diverged: non-finite acceleration at t = {d.time:.3f} s", False
            break
        ncon = d.ncon
        pen = float(-d.contact.dist[:ncon].min()) if ncon else 0.0
        center = np.array([d.qpos[iy], d.qpos[iz]]) + b.shaft_center0
        u_c, _, slope, axis_to_roof = b.profile.touch(center)
        # lever radius: shaft axis to the midline of the quilt layer entering the roll
        radius = axis_to_roof - 0.5 * q.thickness_m
        rolled = b.u_end0_m - u_c
        angle = -float(d.qpos[ia])
        rolled_angle = float(theory.rolled_length_m(max(angle, 0.0), sh.radius_m, q.thickness_m))
        rows["t_s"].append(d.time)
        rows["torque_Nm"].append(torque_acc / n_in)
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
        rows["shaft_speed_deg_s"].append(math.degrees(-float(d.qvel[dof])))
        rows["contacts"].append(ncon)
        rows["max_penetration_m"].append(pen)
        rows["motor_work_J"].append(work)
        if keep_states:
            states.append(d.qpos.copy())
        torque_acc = 0.0
        if progress is not None and d.time >= next_progress:
            progress(d.time, duration_s)
            next_progress = d.time + 0.5
        if pen > sc.numerics.max_penetration_m:
            stop_reason, stable = (f"diverged: penetration {pen * 1e3:.1f} mm > numerics.max_penetration_m "
                                   f"at t = {d.time:.3f} s"), False
            break
        if rolled >= wound_at:
            stop_reason = "wound"
            break
    if progress is not None:
        progress(min(d.time, duration_s), duration_s)

    channels = {k: np.asarray(v, dtype=float) for k, v in rows.items()}
    summary = summarize(channels)
    summary.update({
        "sim_s": float(d.time),
        "wall_s": time.perf_counter() - wall0,
        "dt_s": dt,
        "dt_limits_s": b.dt_limits_s,
        "steps": int(round(d.time / dt)),
        "stable": stable,
        "stop_reason": stop_reason,
        "fragments": int(q.rows * q.columns),
        "bushings": len(bush),
        "mean_contacts": float(channels["contacts"].mean()) if len(channels["contacts"]) else 0.0,
        "final_rolled_length_m": float(channels["rolled_length_m"][-1]) if len(channels["t_s"]) else 0.0,
        "motor_work_J": work,
        "warnings": list(b.warnings),
    })
    summary["wall_s_per_sim_s"] = summary["wall_s"] / summary["sim_s"] if summary["sim_s"] > 0 else None
    if energy:
        ledger.bushing_elastic_J = bush.energy_J
        ledger.potential_J, ledger.kinetic_J = float(d.energy[0]), float(d.energy[1])
        ledger.motor_J = work
        summary["energy"] = {k: getattr(ledger, k) for k in ledger.__dataclass_fields__} | {
            "residual_J": ledger.residual_J}
    st = {"qpos": np.array(states)} if keep_states else {}
    return Result(channels=channels, summary=summary, scenario_toml=sc.dumps(), states=st)
