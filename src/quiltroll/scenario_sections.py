"""The scenario's sections: one frozen dataclass each (SI units), every field with its type, range
and unit as metadata, which :mod:`quiltroll.scenario` checks a value against.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from quiltroll.scenario_fields import AUTO, _c, _f, _i, _s
from quiltroll.scenario_sizing import Sizing  # noqa: F401 -- a section


MIN_ROW_PER_THICKNESS = {"box": 1.0, "round": 0.25}
"""Shortest fragment, in quilt thicknesses, of each ``quilt.fragment_shape``; graded rows are held
at it near the shaft. Box fragments about as short as the quilt is thick fail: their corners
catch (measured on the default, one column: graded rows down to 0.5 cm sank 15 mm into the roll
by 28 s; 200 uniform rows of 1.5 cm sank 11 mm at 93 s; with felt contacts, 140 graded rows held
at 1.5 cm near the shaft chattered 6-16 mm deep at 31 s). Round fragments have no corners
(:mod:`quiltroll.model.quilt`); a quarter of the thickness bounds their count."""


MIN_THICKNESS_M = 0.005
"""Thinnest quilt [m] (a plausibility bound). Greenhouse quilts are at least 10 mm thick (quilted;
bonded 12 mm: DB11/T 820-2011, docs/assumptions.md); on the 1:5 model (one column, 35 rows) 4-5 mm
quilts ran, 3 mm and thinner (down to 1 um) drove contacts 10-17 mm deep within 3.6-17 s."""

MAX_FRAGMENTS = 4000
"""Most fragments of a grid (rows x built columns; a plausibility bound): the time-step analysis
holds two dense (6 bushings, dofs) matrices, about 1.5 GB at 4000 fragments. The paper's grid has
350, the full-scale 3D example 830."""


@dataclass(frozen=True)
class Greenhouse:
    """Greenhouse cross-section and roof profile.

    ``length_m`` along the shaft [m]; ``span_m`` foot-to-ridge horizontal distance [m];
    ``ridge_height_m`` [m]; ``profile`` "arc" (circle fitted to span, height and
    ``ridge_slope_deg``) or "points" (``profile_csv`` with columns ``y_m,z_m``); ``apron_m``
    flat ground in front of the foot [m].
    """

    length_m: float = _f(0, 500)
    span_m: float = _f(0, 100)
    ridge_height_m: float = _f(0, 50)
    profile: str = _c("arc", "points")
    ridge_slope_deg: float = _f(0, 90, lo_open=False, hi_open=True, unit="deg")
    profile_csv: str = _s()
    apron_m: float = _f(0, 100, lo_open=False)


@dataclass(frozen=True)
class Quilt:
    """Insulation quilt and its fragment grid.

    ``width_m`` along the shaft [m]; ``length_m`` down the roof [m]; ``thickness_m`` [m];
    ``density_kg_m3`` bulk density [kg/m^3] of the dry quilt (its areal density = density x
    thickness); ``added_load_kg_m2`` [kg/m^2] a uniform load the whole quilt carries besides
    (water taken up, snow wound in with the roll; what the operating conditions set): it adds to
    the fragments' mass and inertia and to the theory's areal mass, not to the thickness or the
    stiffness;
    ``youngs_modulus_Pa`` in-plane (tensile) modulus and ``poisson_ratio`` for Eq. 2 [Pa, -];
    ``bending_stiffness_Nm`` out-of-plane bending rigidity per unit width D [N m] (N m^2/m), or
    "auto" for an isotropic plate's ``E h^3 / 12``: it sets the bushings' out-of-plane bending and
    torsion and the stiffness of the hinges along each column; ``compression_modulus_Pa``
    through-thickness compression modulus E_c [Pa] that sets the stiffness of every contact of a
    fragment (:mod:`quiltroll.felt_contact`), or 0 for MuJoCo's contacts of
    ``contact.timeconst_s``; ``compression_exponent`` b of its stiffening, the thickness falling as
    ``P^-b`` under high pressure; ``fragment_shape`` "round" (each fragment a row of rods, capsules
    of radius ``h/2`` across the width: no corners, fragments may be as short as a quarter of the
    thickness) or "box" (the paper's rigid blocks, at least as long as the quilt is thick);
    ``clamp_length_m`` [m] the quilt's lower end held on the pipe by a clamp: the rows wholly within
    it are wrapped on the shaft and welded there (0: the paper's spherical tie of the last row's
    end); ``rows`` fragments down the roof per
    column, or "auto": the fewest whose angle on the roll is at most ``row_angle_deg`` [deg];
    ``row_grading`` "uniform" (equal rows) or "roll" (each row spans the same angle of the roll
    where it winds, :mod:`quiltroll.grid`); ``columns`` fragment columns across the width; ``grid`` "full" (``columns`` columns),
    "reduced": one column carrying the full width (its mass, inertia and contact), which gives
    the full grid's torque curve when quilt and drive are symmetric across the width (allowed only
    then; ``columns`` is ignored), or "auto": reduced where the run is uniform across the width
    (single layout, no left-right difference of the quilt), else full (:attr:`built_grid`); ``stiffness_model`` see
    :mod:`quiltroll.bushing`; ``bushing_damping_s`` beta in C = beta K [s];
    ``hinge_damping_Nms`` damping of the revolute joints [N m s/rad]; ``thickness_gradient`` and
    ``density_gradient`` [-]: a non-uniform quilt, each varying linearly across the width from
    ``1 + g/2`` times the nominal value at the left end (-x) to ``1 - g/2`` at the right;
    ``length_difference_m`` [m]: the quilt's length at its left end minus its length at the right
    (unequal pieces or ropes, a quilt hung crooked), varying linearly across the width, so that
    its lower edge and the shaft tied to it start skewed (double layout only); a local wet or
    snow-loaded patch: ``patch_load_kg_m2`` [kg/m^2] added to the quilt's areal mass over the band
    from ``patch_from_m`` to ``patch_to_m`` [m] along the shaft, measured from the left end, the
    whole length of the quilt.
    """

    width_m: float = _f(0, 500)
    length_m: float = _f(0, 100)
    thickness_m: float = _f(MIN_THICKNESS_M, 0.5, lo_open=False)
    density_kg_m3: float = _f(0, 2000)
    # up to 1e4: room for every legal condition on every legal quilt (5 x 1000 water + 2 m x 917 snow)
    added_load_kg_m2: float = _f(0, 1e4, lo_open=False, unit="kg/m^2")
    youngs_modulus_Pa: float = _f(0, 1e12)
    poisson_ratio: float = _f(-1, 0.5, lo_open=True, hi_open=True)
    bending_stiffness_Nm: float | str = _f(0, 1e6, lo_open=False, unit="N m", auto=True)
    compression_modulus_Pa: float = _f(0, 1e9, lo_open=False, unit="Pa")
    compression_exponent: float = _f(0, 2, unit="")
    fragment_shape: str = _c("round", "box")
    clamp_length_m: float = _f(0, 100, lo_open=False, unit="m")
    rows: int | str = _i(2, 2000, auto=True)
    row_grading: str = _c("uniform", "roll")
    row_angle_deg: float = _f(0, 180, unit="deg")
    columns: int = _i(1, 500)
    grid: str = _c("auto", "full", "reduced")
    stiffness_model: str = _c("rectangular", "circular", "paper")
    bushing_damping_s: float = _f(0, 1, lo_open=False)
    hinge_damping_Nms: float = _f(0, 100, lo_open=False)
    thickness_gradient: float = _f(-1, 1, lo_open=True, hi_open=True)
    density_gradient: float = _f(-1, 1, lo_open=True, hi_open=True)
    length_difference_m: float = _f(-100, 100, lo_open=True, hi_open=True, unit="m")
    patch_load_kg_m2: float = _f(0, 1000, lo_open=False, unit="kg/m^2")
    patch_from_m: float = _f(0, 500, lo_open=False, unit="m")
    patch_to_m: float = _f(0, 500, lo_open=False, unit="m")

    @property
    def patch_mass_kg(self) -> float:
        """Mass [kg] the patch adds to the quilt (0 without one)."""
        return self.patch_load_kg_m2 * max(self.patch_to_m - self.patch_from_m, 0.0) * self.length_m

    @property
    def dry_areal_density_kg_m2(self) -> float:
        """The dry quilt's mass per unit area [kg/m^2]: density x thickness."""
        return self.density_kg_m3 * self.thickness_m

    @property
    def areal_density_kg_m2(self) -> float:
        """Mass per unit area [kg/m^2] the quilt carries (the paper's rho in Eq. 8): the dry
        quilt's plus ``added_load_kg_m2`` (a patch's load not included)."""
        return self.dry_areal_density_kg_m2 + self.added_load_kg_m2

    @property
    def min_row_length_m(self) -> float:
        """Shortest fragment [m] of this quilt: :data:`MIN_ROW_PER_THICKNESS` of its shape x thickness."""
        return MIN_ROW_PER_THICKNESS[self.fragment_shape] * self.thickness_m

    @property
    def bending_rigidity_Nm(self) -> float:
        """Bending rigidity per unit width D [N m]: ``bending_stiffness_Nm``, or ``E h^3 / 12``."""
        if self.bending_stiffness_Nm == AUTO:
            return self.youngs_modulus_Pa * self.thickness_m**3 / 12.0
        return float(self.bending_stiffness_Nm)


    @property
    def left_right(self) -> list[tuple[str, float]]:
        """The quilt's own left-right differences, ``(field, value)`` of each that is not 0."""
        return [(f"quilt.{k}", getattr(self, k)) for k in
                ("thickness_gradient", "density_gradient", "length_difference_m", "patch_load_kg_m2")
                if getattr(self, k) != 0]

    @property
    def built_grid(self) -> str:
        """The grid built: ``grid``, or for "auto" the one :func:`from_dict` chose ("reduced" where
        the run is uniform across the width, else "full")."""
        if self.grid != AUTO:
            return self.grid
        return getattr(self, "_auto_grid", "full" if self.left_right else "reduced")

    @property
    def n_columns(self) -> int:
        """Columns actually built: ``columns``, or 1 for the reduced model."""
        return 1 if self.built_grid == "reduced" else self.columns

    @property
    def column_width_m(self) -> float:
        """Fragment extent along the shaft [m]."""
        return self.width_m / self.n_columns

    @property
    def column_centres_m(self) -> list[float]:
        """Each built column's centre along the shaft [m], the quilt centred on the shaft's middle."""
        return [-0.5 * self.width_m + (c + 0.5) * self.column_width_m for c in range(self.n_columns)]


@dataclass(frozen=True)
class Shaft:
    """Roller shaft (a tube; its length is the greenhouse length).

    ``mass_kg`` [kg]; ``diameter_m`` outer diameter [m]; ``inner_diameter_m`` [m] (0 = solid);
    ``youngs_modulus_Pa``, ``shear_modulus_Pa`` [Pa]; ``yield_strength_Pa`` [Pa];
    ``min_safety_factor`` warn when the von Mises safety factor against yield falls below it;
    ``max_edge_lag_m`` [m] how far the sizing lets the shaft's twist make a part of the roll trail
    the drive point in operation (the roll's radius times the twist).
    """

    mass_kg: float = _f(0, 1e4)
    diameter_m: float = _f(0, 2)
    inner_diameter_m: float = _f(0, 2, lo_open=False)
    youngs_modulus_Pa: float = _f(0, 1e13)
    shear_modulus_Pa: float = _f(0, 1e13)
    yield_strength_Pa: float = _f(0, 1e11)
    min_safety_factor: float = _f(0, 1000, lo_open=False)
    max_edge_lag_m: float = _f(0, 10, unit="m")

    @property
    def radius_m(self) -> float:
        return 0.5 * self.diameter_m


@dataclass(frozen=True)
class Drive:
    """Shaft drive: ``speed_deg_s`` [deg/s] (from 0.5: slower, a 60 m roll-up of about 20 turns would
    take four hours, and its gearbox's ratio pass 17000:1); ``direction`` "roll_up" or "release" (roll up, then
    reverse and unroll); position-servo gains ``servo_kp_Nm_rad`` [N m/rad] and
    ``servo_kv_Nms_rad`` [N m s/rad] of the single-drive layout; ``speed_mismatch`` [-] of the
    double layout: the left motor's command is ``(1 + m/2)`` and the right's ``(1 - m/2)`` times
    the speed."""

    speed_deg_s: float = _f(0.5, 360, lo_open=False, unit="deg/s")
    direction: str = _c("roll_up", "release")
    servo_kp_Nm_rad: float = _f(0, 1e7)
    servo_kv_Nms_rad: float = _f(0, 1e6, lo_open=False)
    speed_mismatch: float = _f(-1, 1, lo_open=True, hi_open=True)


@dataclass(frozen=True)
class Machine:
    """Machine layout.

    ``layout`` "single": rigid shaft turned by one ideal speed drive (the foundation model);
    "double": the paper's double-side machine: a gear motor at each end turning the shaft
    against its track-guided mounting frame, and a torsionally and flexurally compliant shaft of
    ``shaft_segments`` segments (docs/machine.md).
    """

    layout: str = _c("single", "double")
    shaft_segments: int = _i(2, 200)


@dataclass(frozen=True)
class Motor:
    """AC gear motor of the double layout (each side), linear slip characteristic.

    ``rated_power_W`` [W]; ``efficiency`` [-] (rated output torque = efficiency x power / speed);
    ``rated_slip`` [-] (speed drop at rated torque); ``breakdown_factor`` [-] (largest torque as a
    multiple of rated); ``locked_rotor_factor`` [-] (starting torque as a multiple of rated); ``torque_constant_Nm_A`` K = C_T Phi cos(phi) [N m/A] and
    ``no_load_current_A`` [A] for the current T = K (I - I0); ``rotor_inertia_kgm2`` [kg m^2]
    and ``gear_ratio`` [-]: the rotor's inertia reflected to the shaft end, J ratio^2.
    """

    rated_power_W: float = _f(0, 1e6)
    efficiency: float = _f(0, 1)
    rated_slip: float = _f(0, 1, hi_open=True)
    breakdown_factor: float = _f(1, 100, lo_open=False)
    locked_rotor_factor: float = _f(0, 100)
    torque_constant_Nm_A: float = _f(0, 1e6)
    no_load_current_A: float = _f(0, 1e4, lo_open=False)
    rotor_inertia_kgm2: float = _f(0, 1e3, lo_open=False)
    gear_ratio: float = _f(0, 1e6)


@dataclass(frozen=True)
class Frame:
    """Motor mounting frames, wheels and tracks of the double layout (Table 1, Fig. 4).

    Each side: a carriage of ``mass_kg`` [kg] (frame plus motor) with two wheel stations
    ``wheelbase_m`` [m] apart along the track, each a wheel above and below the rail (radius
    ``wheel_radius_m`` [m], mass ``wheel_mass_kg`` [kg], on revolute joints), that clamp a rail of
    ``rail_thickness_m`` [m] with ``wheel_clearance_m`` [m] play. The rail follows the roof at
    ``rail_offset_m`` [m] (centre line above the surface), ``rail_gap_m`` [m] beyond the shaft's
    end. The motor housing turns on the shaft end and slides on the carriage normal to the track
    (the roll grows), so the track takes the motor's reaction and the carriage's weight.
    """

    mass_kg: float = _f(0, 1e4)
    wheel_radius_m: float = _f(0, 1)
    wheel_mass_kg: float = _f(0, 100)
    wheelbase_m: float = _f(0, 10)
    rail_offset_m: float = _f(0, 10)
    rail_thickness_m: float = _f(0, 1)
    rail_gap_m: float = _f(0, 10)
    wheel_clearance_m: float = _f(0, 0.1, lo_open=False)


@dataclass(frozen=True)
class Control:
    """Synchronisation of the double layout: PI on the position deviation of the two ends.

    ``enabled``; ``kp_per_m`` [1/m] and ``ki_per_m_s`` [1/(m s)]: speed correction (fraction of the
    set speed) per metre of deviation along the track; ``max_correction`` [-] limit of the
    correction; ``period_s`` [s] position-detection period; ``start_s`` [s] when correction starts;
    ``max_twist_deg`` [deg] the twist of the tube (right end's winding angle less the left's, from
    the motors' encoders) past which the correction is held at zero rather than twist it further
    (0: no limit).
    """

    enabled: bool = field(metadata={"kind": "bool"})
    kp_per_m: float = _f(0, 1e4, lo_open=False)
    ki_per_m_s: float = _f(0, 1e4, lo_open=False)
    max_correction: float = _f(0, 1, lo_open=False)
    period_s: float = _f(0, 10)
    start_s: float = _f(0, 1e5, lo_open=False)
    max_twist_deg: float = _f(0, 3600, lo_open=False, unit="deg")


@dataclass(frozen=True)
class Contact:
    """Coulomb friction coefficients [-] and MuJoCo contact softness (``timeconst_s`` [s],
    ``dampratio`` [-] of ``solref``); the friction cone (``cone``: "elliptic" or "pyramidal") and
    ``impratio`` [-], the friction rows' impedance over the normal's, which sets how little a
    contact below its friction limit creeps (docs/numerics.md, "Static friction")."""

    friction_roof: float = _f(0, 5, lo_open=False)
    friction_shaft: float = _f(0, 5, lo_open=False)
    friction_quilt: float = _f(0, 5, lo_open=False)
    timeconst_s: float = _f(0, 1)
    dampratio: float = _f(0, 10)
    cone: str = _c("elliptic", "pyramidal")
    impratio: float = _f(1, 1e4, lo_open=False)


@dataclass(frozen=True)
class Numerics:
    """Integration settings.

    ``timestep_s`` [s] or "auto" (from the stiffest element); ``duration_s`` [s] or "auto";
    ``stop_margin_m`` stop when this much quilt is left unrolled [m]; ``record_interval_s`` [s];
    ``solver_iterations``; ``solver_tolerance``: the Newton solver stops a step when its cost
    falls by less than this, relative (MuJoCo's ``opt.tolerance``);
    ``max_penetration_m`` contact depth counted as divergence [m], or "auto": the quilt's
    thickness (a felt contact compresses at most a layer's thickness); ``sleep_ahead_m`` [m], "auto"
    or 0: laid quilt farther than this up the roof from the roll sleeps (:mod:`quiltroll.sleeping`);
    ``core_turns`` [-] or 0: a wound row this many turns under the roll's surface becomes part of
    the roll's rigid core (:mod:`quiltroll.roll_core`; needs a clamp); ``noslip_iterations``:
    MuJoCo's noslip pass after each solve (0: none).
    """

    timestep_s: float | str = _f(0, 0.05, auto=True)
    duration_s: float | str = _f(0, 1e5, auto=True)
    stop_margin_m: float = _f(0, 100, lo_open=False)
    record_interval_s: float = _f(0, 10)
    solver_iterations: int = _i(1, 10000)
    solver_tolerance: float = _f(0, 1)
    max_penetration_m: float | str = _f(0, 1, auto=True)
    sleep_ahead_m: float | str = _f(0, 1000, lo_open=False, auto=True)
    core_turns: float = _f(0, 100, lo_open=False, unit="")
    noslip_iterations: int = _i(0, 1000)


@dataclass(frozen=True)
class Theory:
    """Quasi-static theory: ``rolling_resistance_k`` k = d/r of Eq. 6 [-]."""

    rolling_resistance_k: float = _f(0, 1, lo_open=False)


SECTIONS: dict[str, type] = {
    "greenhouse": Greenhouse, "quilt": Quilt, "shaft": Shaft, "drive": Drive, "machine": Machine,
    "motor": Motor, "frame": Frame, "control": Control, "contact": Contact, "numerics": Numerics, "theory": Theory,
    "sizing": Sizing,
}


def choices(section: str, key: str) -> tuple[str, ...]:
    """The values a choice field ``section.key`` allows (``quilt.row_grading``: uniform, roll)."""
    meta = {f.name: f.metadata for f in fields(SECTIONS[section])}[key]
    return tuple(meta["choices"])
