"""Induction gear motors for the sizing (no MuJoCo): the standard ratings, a motor's rated speed,
and the duty criteria a rating must meet (IEC 60034-1), each as the rated output torque it asks.

Every torque here is at the gearbox's output shaft, per motor [N m]. Sources and ranges:
docs/assumptions.md ("Sizing"); ``../shared/notes/drive-sizing-sources.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

IEC_RATED_POWER_W: tuple[float, ...] = (
    60.0, 90.0, 120.0, 180.0, 250.0, 370.0, 550.0, 750.0, 1100.0, 1500.0, 2200.0, 3000.0, 4000.0,
    5500.0, 7500.0, 11000.0, 15000.0, 18500.0, 22000.0, 30000.0, 37000.0, 45000.0, 55000.0, 75000.0,
)
"""Standard rated outputs of induction motors [W]: the IEC 60072-1 series; 120 W is the paper's
1:5 motor (Section 4.4), a common small gear-motor rating outside the IEC list, kept so the 1:5
model sizes to what it used."""

OVERLOAD_TORQUE = 1.6
"""Occasional excess torque [-] an induction motor carries for :data:`OVERLOAD_S` without stalling
or an abrupt change of speed: IEC 60034-1 (clause 9.5, 60 % above rated torque for 15 s)."""

OVERLOAD_S = 15.0
"""How long [s] the excess torque of :data:`OVERLOAD_TORQUE` may last (IEC 60034-1, 9.5)."""


def synchronous_speed_rpm(poles: int, supply_hz: float) -> float:
    """Synchronous speed [r/min] of a ``poles``-pole motor on ``supply_hz`` [Hz]: 120 f / p."""
    return 120.0 * supply_hz / poles


def rated_speed_rpm(poles: int, supply_hz: float, slip: float) -> float:
    """Rated speed [r/min]: the synchronous speed less the rated ``slip`` [-]."""
    return synchronous_speed_rpm(poles, supply_hz) * (1.0 - slip)


def rated_output_torque_Nm(power_W: float, output_speed_rad_s: float, efficiency: float) -> float:
    """Rated torque [N m] at a gearbox output turning at ``output_speed_rad_s`` [rad/s] when the
    motor gives its rated power ``power_W`` [W] through ``efficiency`` [-]: :math:`\\eta P / \\omega`
    (the ratio cancels: :math:`\\eta i P / \\omega_m` with :math:`\\omega = \\omega_m / i`)."""
    return efficiency * power_W / output_speed_rad_s


@dataclass(frozen=True)
class Duty:
    """What one motor's gearbox output sees in a condition [N m]: ``rms_Nm`` over the roll-up (the
    thermal load), ``peak_Nm`` the design peak (the 1 s peak plus its grid error), ``start_Nm`` the
    largest torque of the start-up, and ``climb_s`` [s] how long the peak lasts (None: unknown);
    ``recurs``: the peak comes back every turn of the roll."""

    rms_Nm: float
    peak_Nm: float
    start_Nm: float
    climb_s: float | None = None
    recurs: bool = False


@dataclass(frozen=True)
class MotorLimits:
    """A motor design's capabilities relative to its rated torque and the supply: the
    ``thermal_factor`` [-] on the thermal load (1: an S1 rating carries the duty's RMS torque; the
    AGMA service factor of :func:`service_factor` rates the gearbox, not the motor), ``breakdown_factor``
    and ``locked_rotor_factor`` [-] (breakdown and locked-rotor torque over rated), and the lowest
    supply voltage ``voltage_min`` [-] (a fraction of rated) at which it must still pull through: an
    induction motor's torque goes with the voltage squared."""

    thermal_factor: float
    breakdown_factor: float
    locked_rotor_factor: float
    voltage_min: float


def requirements(duty: Duty, lim: MotorLimits) -> dict[str, float]:
    """The rated output torque [N m] each criterion asks of a motor:

    - ``thermal``: the thermal factor times the roll-up's RMS torque (an S1 rating against the
      duty's RMS: no credit for the short daily running of an S2/S3 duty, IEC 60034-1);
    - ``overload``: the design peak within the 60 % excess torque of IEC 60034-1 for 15 s, where the
      peak lasts no longer and does not recur (the standard's excess torque is an occasional
      withstand, clause 9.5); a peak that lasts longer, or comes back every turn, at rated torque;
    - ``breakdown``: the peak below the breakdown torque at the lowest voltage;
    - ``starting``: the start-up's torque below the locked-rotor torque at the lowest voltage (at
      the gearbox's running efficiency: :mod:`quiltroll.drive_design` scales it to the efficiency
      from rest)."""
    v2 = lim.voltage_min ** 2
    short = not duty.recurs and (duty.climb_s is None or duty.climb_s <= OVERLOAD_S)
    return {"thermal": lim.thermal_factor * duty.rms_Nm,
            "overload": duty.peak_Nm / (OVERLOAD_TORQUE if short else 1.0),
            "breakdown": duty.peak_Nm / (lim.breakdown_factor * v2),
            "starting": duty.start_Nm / (lim.locked_rotor_factor * v2)}


AGMA_HOURS: tuple[float, ...] = (0.5, 2.0, 10.0, 24.0)
"""The rows of :data:`AGMA_SERVICE_FACTORS`: running hours a day, at most [h]."""

AGMA_SERVICE_FACTORS: dict[str, tuple[float, ...]] = {
    "uniform": (0.8, 1.0, 1.0, 1.25),
    "moderate": (0.8, 1.0, 1.25, 1.5),
    "heavy": (1.0, 1.25, 1.5, 1.75),
}
"""AGMA service factors of gear motors by load class and running hours a day (under 10 starts an
hour): Nord's AGMA table (www.nord.com, "AGMA gear reducer load classifications", after AGMA
6010-E88): 1/2 h or less, 2 h intermittently, 10 h, 24 h."""


def service_factor(hours_per_day: float, load_class: str) -> float:
    """The AGMA service factor [-] for ``hours_per_day`` [h] of running and ``load_class``
    (uniform, moderate, heavy): the row of :data:`AGMA_HOURS` that covers the hours."""
    row = next((i for i, h in enumerate(AGMA_HOURS) if hours_per_day <= h), len(AGMA_HOURS) - 1)
    return AGMA_SERVICE_FACTORS[load_class][row]


@dataclass(frozen=True)
class MotorChoice:
    """The smallest standard motor that meets every criterion: ``power_W`` [W], ``rated_Nm`` its
    rated output torque [N m], ``required`` each criterion's rated torque [N m] (from
    :func:`requirements`), ``governing`` the criterion that asks the most."""

    power_W: float
    rated_Nm: float
    required: dict[str, float]

    @property
    def governing(self) -> str:
        return max(self.required, key=self.required.get)

    @property
    def margin(self) -> float:
        """Rated torque over the governing criterion's [-]."""
        return self.rated_Nm / self.required[self.governing]


def select_motor(required: dict[str, float], output_speed_rad_s: float, efficiency: float,
                 series_W=IEC_RATED_POWER_W) -> MotorChoice | None:
    """The smallest rating of ``series_W`` whose rated output torque covers every criterion of
    ``required``; None if even the largest does not."""
    need = max(required.values())
    for power in sorted(series_W):
        rated = rated_output_torque_Nm(power, output_speed_rad_s, efficiency)
        if rated >= need * (1.0 - 1e-12):
            return MotorChoice(power, rated, dict(required))
    return None


def rpm(rad_s: float) -> float:
    """Revolutions per minute of an angular speed [rad/s]."""
    return rad_s * 60.0 / (2.0 * math.pi)
