"""A drive design judged against every limit (no MuJoCo): for a layout, a gearbox family and a
tube, the smallest standard motor (duty, overload, breakdown, start), the gearbox from the motor's
rated speed, the shaft's strength (all conditions) and twist (operating conditions), the brake at
the motor side and the worm's self-locking; and the lightest tube that carries the load.

The loads (:class:`CaseLoad`) come from simulations (:mod:`quiltroll.sizing_study`) or the
semi-analytic roll (:mod:`quiltroll.design_search`); they are the whole shaft's torques at the
gearbox outputs together [N m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from quiltroll import gearbox, motors, sizing, tubes, worm_rating
from quiltroll.scenario import AUTO
from quiltroll.theory import G_M_S2

NAMES = {"one_end": "one motor at one end", "middle": "one motor in the middle", "two_ends": "two-end drive"}


@dataclass(frozen=True)
class CaseLoad:
    """One condition's load on the whole shaft [N m]: ``rms_Nm`` over the roll-up, ``design_Nm``
    (the 1 s peak plus its grid error), ``start_Nm`` (the start-up's largest), ``holding_Nm`` (the
    larger of the release's steady torque and the roll at rest), with the quilt's
    ``areal_density_kg_m2``, the roll's ``radius_m`` at the peak and the peak's ``climb_s``
    (None: unknown). ``operating``: a condition the machine is run in (it sizes the motor).
    ``start_Nm`` is the torque a start must overcome: an operator stops and restarts anywhere
    along the path (a quilt rolled part way up to ventilate), so the loads take the larger of the
    start-up's torque and the design peak (:func:`quiltroll.sizing_loads.case_loads`). ``recurs``:
    the peak comes back every turn (a roll-up of more than one turn; None of the row's turns:
    assumed so), so it is no occasional overload (:func:`quiltroll.motors.requirements`)."""

    name: str
    operating: bool
    rms_Nm: float
    design_Nm: float
    start_Nm: float
    holding_Nm: float
    areal_density_kg_m2: float
    radius_m: float | None = None
    climb_s: float | None = None
    recurs: bool = True


def given_tube(sc) -> tubes.Tube:
    """The scenario's own shaft as a :class:`quiltroll.tubes.Tube` (series "given")."""
    sh = sc.shaft
    return tubes.Tube("given", 0, sh.diameter_m, 0.5 * (sh.diameter_m - sh.inner_diameter_m), sh.yield_strength_Pa)


def tube_name(t: tubes.Tube) -> str:
    return (f"{t.d_out_m * 1e3:.1f} x {t.wall_m * 1e3:.1f} mm (given, yield {t.yield_Pa / 1e6:.0f} MPa)"
            if t.series == "given" else t.describe())


def tube_mass_kg(sc, t: tubes.Tube) -> float:
    """The tube's mass over the greenhouse [kg] (the given shaft: the scenario's own mass)."""
    return sc.shaft.mass_kg if t.series == "given" else t.mass_kg_m * sc.greenhouse.length_m


@dataclass
class Design:
    """A design and how it meets each limit. ``checks``: criterion -> (utilisation, case), where a
    utilisation above 1 fails: the motor's thermal, overload, breakdown and starting torques over
    its rated one; the shaft's ``strength`` (the least safety factor asked over the reached one)
    and ``twist`` (the edge lag over ``shaft.max_edge_lag_m``). The brake is the smallest standard
    size that holds the largest holding torque (``brake_case``); a design without one fails."""

    layout: str
    gear: gearbox.Gearbox
    tube: tubes.Tube
    motor: motors.MotorChoice | None
    motors: int
    output_speed_rad_s: float
    motor_speed_rpm: float
    checks: dict[str, tuple[float, str]] = field(default_factory=dict)
    shaft: dict = field(default_factory=dict)
    brake_required_Nm: float = 0.0
    brake_Nm: float | None = None
    brake_case: str = ""
    tube_mass_kg: float = 0.0
    cost: float = math.inf
    worms: tuple[worm_rating.WormStage, ...] = ()

    @property
    def feasible(self) -> bool:
        return self.motor is not None and self.brake_Nm is not None and all(u <= 1.0 + 1e-9 for u, _ in self.checks.values())

    @property
    def carries(self) -> bool:
        """A motor was found and the tube carries the load: strength and twist within their limits
        (the brake and the motor's own criteria aside)."""
        return self.motor is not None and all(self.checks[k][0] <= 1.0 + 1e-9 for k in ("strength", "twist")
                                              if k in self.checks)

    @property
    def installed_kW(self) -> float | None:
        return self.motors * self.motor.power_W / 1e3 if self.motor else None

    @property
    def governing_utilisation(self) -> float:
        """The utilisation of the criterion nearest its limit."""
        return max((u for u, _ in self.checks.values()), default=math.inf)

    @property
    def governing(self) -> tuple[str, str]:
        """The criterion nearest its limit and its case."""
        name = max(self.checks, key=lambda k: self.checks[k][0])
        return name, self.checks[name][1]

    def row(self) -> dict:
        """The design as a table row (keys carry units)."""
        m = self.motor
        out = {"layout": self.layout, "motors": self.motors, "motor_kW": m.power_W / 1e3 if m else None,
               "installed_kW": self.installed_kW, "motor_rated_Nm": m.rated_Nm if m else None,
               "motor_governing": m.governing if m else None, "gearbox": self.gear.describe(),
               "gear_ratio": self.gear.ratio, "gear_efficiency": self.gear.efficiency,
               "gear_start_efficiency": self.gear.start_efficiency,
               "motor_speed_rpm": self.motor_speed_rpm, "output_speed_rpm": motors.rpm(self.output_speed_rad_s),
               "self_locking_static": self.gear.locks_static, "self_locking_dynamic": self.gear.locks_dynamic,
               "tube": tube_name(self.tube), "tube_mass_kg": self.tube_mass_kg,
               "brake_required_Nm": self.brake_required_Nm, "brake_Nm": self.brake_Nm,
               "cost": self.cost, "feasible": self.feasible, "governing": "{} ({})".format(*self.governing)}
        if self.worms:  # the output's worm stage (the last), the one that carries the most
            w = self.worms[-1]
            out.update(worm_centre_mm=1e3 * w.centre_m, worm_diameter_mm=1e3 * w.worm_m, worm_sliding_m_s=w.sliding_m_s,
                       worm_friction=w.friction, worm_rating_Nm=w.rating_Nm, worm_slender=w.slender)
        out.update(self.shaft)
        for k, (u, case) in self.checks.items():
            out[f"{k}_utilisation"] = u
            out[f"{k}_case"] = case
        return out


def _weight_N_m(sc, load: CaseLoad, t: tubes.Tube) -> float:
    """The fully wound roll's weight per metre of shaft [N/m], quilt and tube."""
    quilt = load.areal_density_kg_m2 * sc.quilt.length_m * sc.quilt.width_m / sc.greenhouse.length_m
    return G_M_S2 * (quilt + tube_mass_kg(sc, t) / sc.greenhouse.length_m)


def shaft_checks(sc, loads: list[CaseLoad], layout: str, t: tubes.Tube, stall_Nm: float = math.inf) -> tuple[dict, dict]:
    """The tube's strength over every case and its twist over the operating ones: the checks
    (:class:`Design`) and the figures (least safety factor, largest twist per metre and in all,
    the torque of a case the motors cannot drive: at most ``stall_Nm``, their breakdown torque
    together, where they stall;
    the edge lag :math:`r \\theta` at the peak, judged against ``shaft.max_edge_lag_m``)."""
    sh, sz = sc.shaft, sc.sizing
    out, checks = {}, {}
    worst_sf, worst_twist, worst_lag = (math.inf, ""), (0.0, ""), (0.0, "")
    capped = []
    for c in loads:
        bend = sizing.bending_moment_Nm(_weight_N_m(sc, c, t), sz.support_spacing_m)
        torque = c.design_Nm if c.operating else min(c.design_Nm, stall_Nm)
        if torque < c.design_Nm:
            capped.append(c.name)
        ld = sizing.tube_load(layout, torque, sc.greenhouse.length_m, sh.shear_modulus_Pa, t.d_out_m, t.d_in_m,
                              t.yield_Pa, bend)
        worst_sf = min(worst_sf, (ld.safety_factor, c.name))
        if c.operating:
            worst_twist = max(worst_twist, (math.degrees(ld.twist_rate_rad_m), c.name))
            if c.radius_m is not None:
                worst_lag = max(worst_lag, (1e3 * c.radius_m * ld.twist_rad, c.name))
        out["shaft_twist_deg"] = max(out.get("shaft_twist_deg", 0.0), math.degrees(ld.twist_rad))
        out["bending_MPa"] = max(out.get("bending_MPa", 0.0), ld.bending_Pa / 1e6)
    out.update(shaft_safety_factor=worst_sf[0], twist_deg_per_m=worst_twist[0], edge_lag_mm=worst_lag[0],
               stall_Nm=stall_Nm if capped else None, stalls_in=", ".join(capped))
    checks["strength"] = (sh.min_safety_factor / worst_sf[0], worst_sf[1])
    if worst_lag[1]:
        checks["twist"] = (worst_lag[0] / (1e3 * sh.max_edge_lag_m), worst_lag[1])
    return checks, out


def _requirements(loads: list[CaseLoad], n: int, lim: motors.MotorLimits, gear: gearbox.Gearbox):
    """Each motor criterion's rated output torque over the operating cases, and its case; the
    start at the gearbox's efficiency from rest (a worm starts at its friction at rest)."""
    required, case_of = {}, {}
    for c in loads:
        if not c.operating:
            continue
        req = motors.requirements(motors.Duty(c.rms_Nm / n, c.design_Nm / n, c.start_Nm / n, c.climb_s, c.recurs), lim)
        req["starting"] *= gear.efficiency / gear.start_efficiency
        for k, v in req.items():
            if v > required.get(k, -math.inf):
                required[k], case_of[k] = v, c.name
    return required, case_of


def _gear(sc, family: str, ratio: float, n_motor: float, sizes: list[int] | None):
    """The gearbox of ``family`` for ``ratio``, its worm stages rated at the centre distances
    ``sizes`` (indices of :data:`quiltroll.worm_rating.CENTRE_DISTANCES_M`, from the input on; None:
    the smallest): the gearbox, and the worm stages' ratings (a worm's friction from its sliding
    speed where ``worm_friction_dynamic`` is "auto")."""
    sz = sc.sizing
    lead = math.radians(sz.worm_lead_angle_deg)
    shape = gearbox.design(family, ratio, lead, sz.worm_friction_static, 0.0)
    speeds = shape.input_rpm(n_motor)
    at = [i for i, s in enumerate(shape.stages) if s.kind == "worm"]
    sizes = sizes or [0] * len(at)
    worms = [worm_rating.stage(worm_rating.CENTRE_DISTANCES_M[k], shape.stages[i].ratio, lead, speeds[i],
                               sz.worm_wheel_casting) for k, i in zip(sizes, at)]
    mu = tuple(w.friction for w in worms) if sz.worm_friction_dynamic == AUTO else sz.worm_friction_dynamic
    return gearbox.design(family, ratio, lead, sz.worm_friction_static, mu), worms, at


def _gear_checks(sc, loads, n: int, gear: gearbox.Gearbox, worms, at, stall_Nm: float):
    """Each worm stage's torques against its rating (worst stage): ``gear_duty`` the AGMA service
    factor times the RMS torque, ``gear_peak`` the design peak (a peak that recurs every turn, not
    an occasional one: no factor), ``gear_stall`` the motors' breakdown torque (per motor, at the
    output) within ``gear_peak_factor`` times the rating. Returns the checks and each stage's
    worst utilisation."""
    sz = sc.sizing
    sf = motors.service_factor(sz.hours_per_day, sz.load_class)
    op = [c for c in loads if c.operating]
    checks, worst = {}, [0.0] * len(worms)
    cases = {"gear_duty": [(sf * c.rms_Nm / n, c.name) for c in op],
             "gear_peak": [(c.design_Nm / n, c.name) for c in op],
             "gear_stall": [(stall_Nm / sz.gear_peak_factor, "the motor's breakdown torque")] if math.isfinite(stall_Nm) else []}
    for key, pairs in cases.items():
        best = (0.0, "")
        for torque, name in pairs:
            stage_t = gear.output_torques_Nm(torque)
            for j, (w, i) in enumerate(zip(worms, at)):
                u = stage_t[i] / w.rating_Nm
                worst[j] = max(worst[j], u)
                best = max(best, (u, name))
        if pairs:
            checks[key] = best
    return checks, worst


def evaluate(sc, loads: list[CaseLoad], layout: str, family: str, t: tubes.Tube, power_W: float | None = None) -> Design:
    """The design of ``layout``, gearbox ``family`` and tube ``t`` for ``loads``: the smallest motor
    that meets every motor criterion over the operating cases (or the rating ``power_W``), each worm
    stage the smallest size whose rating carries it (the motor chosen again on each size's
    efficiency), and every check."""
    sz, mo = sc.sizing, sc.motor
    n = 2 if layout == "two_ends" else 1
    omega = math.radians(sc.drive.speed_deg_s)
    n_motor = motors.rated_speed_rpm(sz.poles, sz.supply_hz, mo.rated_slip)
    ratio = gearbox.ratio_for(n_motor, omega)
    lim = motors.MotorLimits(1.0, mo.breakdown_factor, mo.locked_rotor_factor, sz.voltage_min)
    series = [power_W] if power_W is not None else motors.IEC_RATED_POWER_W
    sizes = None
    while True:
        gear, worms, at = _gear(sc, family, ratio, n_motor, sizes)
        required, case_of = _requirements(loads, n, lim, gear)
        choice = motors.select_motor(required, omega, gear.efficiency, series) if required else None
        if choice is None and power_W is not None and required:  # the given rating, short: judged as it is
            choice = motors.MotorChoice(power_W, motors.rated_output_torque_Nm(power_W, omega, gear.efficiency), required)
        stall = mo.breakdown_factor * choice.rated_Nm if choice is not None else math.inf  # per motor, at the output
        gchecks, worst = _gear_checks(sc, loads, n, gear, worms, at, stall)
        sizes = list(sizes or [0] * len(worms))
        grow = [j for j, u in enumerate(worst) if u > 1.0 + 1e-9 and sizes[j] + 1 < len(worm_rating.CENTRE_DISTANCES_M)]
        if not grow:
            break
        for j in grow:
            sizes[j] += 1
    d = Design(layout, gear, t, choice, n, omega, n_motor, tube_mass_kg=tube_mass_kg(sc, t), worms=tuple(worms))
    if choice is not None:
        for k, v in required.items():
            d.checks[k] = (v / choice.rated_Nm, case_of[k])
    d.checks.update(gchecks)
    checks, d.shaft = shaft_checks(sc, loads, layout, t, n * stall)
    d.checks.update(checks)
    hold = max(c.holding_Nm for c in loads) / n
    d.brake_required_Nm = sizing.brake_at_motor_Nm(hold, gear.ratio, sz.brake_factor)
    d.brake_Nm = sizing.brake_size_Nm(d.brake_required_Nm)
    d.brake_case = max(loads, key=lambda c: c.holding_Nm).name
    if d.installed_kW is not None:
        d.cost = sz.cost_per_kW * d.installed_kW + sz.cost_per_kg * d.tube_mass_kg
    return d


def candidate_tubes(sc, series: str | None = None) -> list[tubes.Tube]:
    """The given shaft, then the series' tubes from the lightest."""
    return [given_tube(sc)] + tubes.tubes(series or sc.sizing.tube_series)


def lightest(sc, loads: list[CaseLoad], layout: str, family: str | None = None, series: str | None = None,
             given_first: bool = True) -> Design | None:
    """The layout's design on the given shaft if it carries the load, else on the lightest tube of
    the series that does (strength and twist); if none does, the design on the heaviest tube (it
    fails: its checks say by how much). None only where there is no tube to try."""
    family = family or sc.sizing.gearbox
    pool = candidate_tubes(sc, series)
    if not given_first:
        pool = pool[1:]
    d = None
    for t in pool:
        d = evaluate(sc, loads, layout, family, t)
        if d.carries:
            return d
    return d
