"""The scenario's ``[sizing]`` section: how ``quiltroll size`` judges a design (duty, supply,
gearbox, tubes, brake, cost). Every default is reasoned in docs/assumptions.md ("Sizing")."""

from __future__ import annotations

from dataclasses import dataclass

from quiltroll.scenario_fields import _c, _f


@dataclass(frozen=True)
class Sizing:
    """Which conditions size the motor is each condition's ``operating`` (:mod:`quiltroll.conditions`).
    ``hours_per_day`` [h]
    of running and ``load_class`` (uniform, moderate, heavy) give the AGMA service factor.
    ``supply_hz`` [Hz] and ``poles`` of the motor; ``voltage_min`` [-] the lowest supply voltage
    (fraction of rated) at which the motor must still pull through its peak and start.
    ``gearbox`` the family (helical_worm, worm_worm, helical, cycloidal); a worm stage's
    ``worm_lead_angle_deg`` [deg] and its friction at rest and sliding (``worm_friction_static``,
    ``worm_friction_dynamic``; "auto": AGMA 6034's at the worm's sliding speed,
    :mod:`quiltroll.worm_rating`), how its bronze wheel is cast (``worm_wheel_casting``: sand,
    chill, centrifugal; the wheel's AGMA rating), and ``gear_peak_factor`` [-]: the momentary torque
    (a stall) a gearbox takes over its rating. ``brake_factor`` [-] on the holding torque. ``support_spacing_m``
    [m]: the roof's arches, between which the roll's weight bends the shaft (0: carried
    continuously). ``tube_series`` (en10255, gbt3091) the tubes a heavier shaft is chosen from.
    ``cost_per_kW`` and ``cost_per_kg`` [-]: the weights of installed power and tube steel in a
    design's cost (``quiltroll size --optimise``)."""

    hours_per_day: float = _f(0, 24, unit="h")
    load_class: str = _c("uniform", "moderate", "heavy")
    supply_hz: float = _c(50.0, 60.0)
    poles: int = _c(2, 4, 6, 8)
    voltage_min: float = _f(0, 1)
    gearbox: str = _c("helical_worm", "worm_worm", "helical", "cycloidal")
    worm_lead_angle_deg: float = _f(0, 45, unit="deg")
    worm_friction_static: float = _f(0, 1)
    worm_friction_dynamic: float | str = _f(0, 1, auto=True)
    worm_wheel_casting: str = _c("sand", "chill", "centrifugal")
    gear_peak_factor: float = _f(1, 10, lo_open=False)
    brake_factor: float = _f(1, 10, lo_open=False)
    support_spacing_m: float = _f(0, 100, lo_open=False, unit="m")
    tube_series: str = _c("gbt3091", "en10255")
    cost_per_kW: float = _f(0, 1e6, lo_open=False)
    cost_per_kg: float = _f(0, 1e6, lo_open=False)
