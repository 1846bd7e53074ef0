"""A run's summary, typed: every figure a run reports, units in the field names.

:class:`RunSummary` is what :meth:`quiltroll.engine.Run.result` returns as ``Result.summary``;
``summary.json`` is its :meth:`~RunSummary.to_dict` (the JSON keys are the field names; the
double layout's figures stand at the top level, as they always have). Readers of a folder's
``summary.json`` (the report, the web app) take that dict; :meth:`RunSummary.from_dict` reads it
back. How each figure is computed: :mod:`quiltroll.result` and :mod:`quiltroll.run.summary`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields


@dataclass
class DoubleFigures:
    """A double-side run's deviation and shaft-strength figures (:func:`quiltroll.run.summary.summarize_double`)."""

    max_deviation_deg: float
    t_at_max_deviation_s: float
    max_deviation_m: float
    t_back_in_step_s: float | None
    final_deviation_deg: float
    max_torque_left_Nm: float
    max_torque_right_Nm: float
    max_current_left_A: float
    max_current_right_A: float
    max_skew_deg: float
    final_skew_deg: float
    max_twist_deg: float
    max_bow_m: float
    max_circulating_torque_Nm: float
    max_torsion_Nm: float
    max_bending_Nm: float
    max_von_mises_Pa: float
    min_safety_factor: float
    t_at_min_safety_s: float


OPTIONAL = ("t_at_peak_1s_s", "slope_at_peak_1s_deg", "rolled_at_max_m", "mean_ratio_to_theory",
            "mean_theory_bending_torque_Nm", "mean_ratio_to_theory_bending", "release", "energy", "grid",
            "grid_error")
"""Fields left out of :meth:`RunSummary.to_dict` while None (a run without them has no such key)."""


@dataclass
class RunSummary:
    """The figures of one run. Torques [N m] are of the roll-up after the drive's speed ramp."""

    # how the run went
    sim_s: float
    wall_s: float
    wall_s_per_sim_s: float | None
    dt_s: float
    dt_limits_s: dict
    steps: int
    stable: bool
    stop_reason: str
    """"wound", "released", "duration", "interrupted" or "diverged: ..."."""
    layout: str
    fragments: int
    bushings: int
    bushing_stiffness: dict
    felt_contacts: dict | None
    mean_contacts: float
    final_rolled_length_m: float
    motor_work_J: float
    warnings: list[str]
    versions: dict
    sleep: dict
    core: dict | None
    # the drive torque (None where the run has no record after its start-up)
    peak_1s_Nm: float | None
    max_torque_Nm: float | None
    t_at_max_s: float | None
    slope_at_max_deg: float | None
    mean_torque_Nm: float | None
    max_theory_torque_Nm: float | None
    mean_abs_dev_from_theory_Nm: float | None
    max_abs_dev_from_theory_Nm: float | None
    startup_max_torque_Nm: float | None
    t_at_peak_1s_s: float | None = None
    slope_at_peak_1s_deg: float | None = None
    rolled_at_max_m: float | None = None
    mean_ratio_to_theory: float | None = None
    mean_theory_bending_torque_Nm: float | None = None
    mean_ratio_to_theory_bending: float | None = None
    roll_model: dict | None = None
    """The semi-analytic roll's figures and the run's over them (:func:`quiltroll.roll_figures.compared`)."""
    release: dict | None = None
    energy: dict | None = None
    double: DoubleFigures | None = None
    grid: str | None = None
    """The grid in words (:func:`quiltroll.grid_error.grid_name`), where the run wrote its folder."""
    grid_error: dict | None = None
    """The companion run's estimate of the grid error (:func:`quiltroll.grid_error.estimate`)."""
    extra: dict = field(default_factory=dict)
    """Keys of a ``summary.json`` this version does not know (read back by :meth:`from_dict`)."""

    def to_dict(self) -> dict:
        """The summary as ``summary.json`` holds it."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("double", "extra"):
                continue
            if f.name in OPTIONAL and value is None:
                continue
            out[f.name] = value
        if self.double is not None:
            out |= asdict(self.double)
        return out | self.extra

    @classmethod
    def from_dict(cls, data: dict) -> "RunSummary":
        """A ``summary.json`` of this version read back (TypeError if it lacks a figure this version
        always writes, as one of an older version may)."""
        own = {f.name for f in fields(cls)} - {"double", "extra"}
        double = {f.name for f in fields(DoubleFigures)}
        kw = {k: v for k, v in data.items() if k in own}
        kw["double"] = DoubleFigures(**{k: data[k] for k in double}) if double <= set(data) else None
        kw["extra"] = {k: v for k, v in data.items() if k not in own and k not in double}
        return cls(**kw)
