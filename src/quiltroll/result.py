"""Result of a simulation: named channels with units, a summary, the resolved scenario."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from quiltroll import atomic
from quiltroll.summary import RunSummary

CHANNEL_UNITS: dict[str, str] = {
    "t_s": "s",
    "phase": "-",
    "torque_Nm": "N m",
    "theory_torque_Nm": "N m",
    "theory_torque_angle_Nm": "N m",
    "rolled_length_m": "m",
    "rolled_length_angle_m": "m",
    "roll_radius_m": "m",
    "theory_radius_m": "m",
    "slope_deg": "deg",
    "shaft_y_m": "m",
    "shaft_z_m": "m",
    "shaft_angle_deg": "deg",
    "shaft_speed_deg_s": "deg/s",
    "contacts": "-",
    "max_penetration_m": "m",
    "motor_work_J": "J",
}
"""Channel name -> unit. ``torque_Nm`` is the total drive torque averaged over each record
interval (positive winds the quilt); ``theory_torque_Nm`` is Eq. 13 with the simulated rolled
length (the roll's travel along the roof) and the roof slope at the roll's contact point;
``theory_torque_angle_Nm`` the same with the rolled length from the shaft angle (Eq. 10);
``roll_radius_m`` the lever radius of the roll: distance from the shaft axis to the roof minus
half a thickness, i.e. to the midline of the quilt layer entering the roll, which lies between
roll and roof (a real roll grows in steps of one thickness per turn; Eq. 12's spiral radius is
the mean of this step curve); ``theory_radius_m`` Eq. 12 for the simulated rolled length; ``phase`` 0 while rolling up, 1 after
the drive reversed (release)."""

DERIVED_CHANNEL_UNITS = {"theory_bending_torque_Nm": "N m", "roll_model_torque_Nm": "N m"}
"""Channels computed from the records after the run: ``theory_bending_torque_Nm`` is
``theory_torque_Nm`` plus the torque that bends the quilt onto the roll, ``D L / (2 r)`` (not in
the paper; :func:`quiltroll.theory.with_bending`); ``roll_model_torque_Nm`` the semi-analytic
roll's torque on the simulated state (:func:`quiltroll.roll_model.on_records`)."""

DOUBLE_CHANNEL_UNITS: dict[str, str] = {
    "torque_left_Nm": "N m", "torque_right_Nm": "N m",
    "current_left_A": "A", "current_right_A": "A",
    "position_left_m": "m", "position_right_m": "m",
    "slope_left_deg": "deg", "slope_right_deg": "deg",
    "speed_left_deg_s": "deg/s", "speed_right_deg_s": "deg/s",
    "deviation_m": "m", "deviation_deg": "deg", "correction": "-",
    "torsion_max_Nm": "N m", "bending_max_Nm": "N m", "stress_max_Pa": "Pa",
    "skew_deg": "deg", "twist_deg": "deg", "bow_m": "m",
}
"""Extra channels of the double layout: per-side motor torque (winding positive) and current
(``I0 + |T|/K``), travel of each end up its track from the start, roof slope at each end, motor
speeds; ``deviation_m`` = left travel - right travel (positive: left leads) and
``deviation_deg`` = slope at the right end - slope at the left end; ``correction`` the
synchronisation controller's speed correction (fraction; the right motor's speed factor less
the left's); largest torsion and bending moment along the shaft and the largest von Mises stress
of the tube; ``skew_deg`` the shaft's angle in the roof plane, ``atan`` of the ends' arc
distance apart over their distance along the greenhouse, positive when the left end leads;
``twist_deg`` the right end's winding angle less the left's (the shaft's twist); ``bow_m`` its
in-plane bending: the largest distance of a junction of the shaft from the chord of its ends,
along the roof's up-slope direction at the centre (positive: the middle leads)."""


@dataclass
class Result:
    """Named channels (each an array, units in :data:`CHANNEL_UNITS`), ``summary`` (typed:
    :class:`quiltroll.summary.RunSummary`) and ``scenario`` (fully resolved TOML text)."""

    channels: dict[str, np.ndarray]
    summary: RunSummary
    scenario_toml: str
    states: dict[str, np.ndarray] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def to_pandas(self) -> pd.DataFrame:
        """Channels as a DataFrame with one column per channel (names carry the units)."""
        return pd.DataFrame(self.channels)

    def save(self, out_dir: str | Path, summary: bool = True) -> Path:
        """Write ``timeseries.csv``, ``scenario.toml``, if states were kept ``states.npz``
        (``t_s``, ``qpos``, ``record``; exact float64 for replay) and then (unless ``summary`` is
        False: :meth:`save_summary` later, after the figures) ``summary.json`` into ``out_dir``,
        each file atomically (:mod:`quiltroll.atomic`)."""
        out = atomic.begin(out_dir)
        with atomic.replacing(out / "timeseries.csv") as tmp:
            self.to_pandas().to_csv(tmp, index=False, float_format="%.6g")
        atomic.write_text(out / "scenario.toml", self.scenario_toml)
        if self.states:
            with atomic.replacing(out / "states.npz") as tmp:
                np.savez_compressed(tmp, **self.states)
        if summary:
            self.save_summary(out)
        return out

    def save_summary(self, out_dir: str | Path) -> Path:
        """Write ``summary.json`` (atomically): the mark of a complete run folder."""
        return atomic.write_text(Path(out_dir) / "summary.json", json.dumps(self.summary.to_dict(), indent=2) + "\n")


PEAK_WINDOW_S = 1.0
"""Window [s] of the moving mean whose largest value is the run's **1 s peak**, the figure that
sizes a motor: a layer's step takes the roll 1-2 s to climb, and a gear motor rides through
shorter spikes on its breakdown torque (issue 24; the raw peak's spikes of under 0.1 s move with
the grid and bound nothing physical)."""


def smoothed(ch: dict[str, np.ndarray], window_s: float) -> np.ndarray:
    """Centred moving mean of ``torque_Nm`` over ``window_s`` [s] (records evenly spaced)."""
    t, tq = ch["t_s"], ch["torque_Nm"]
    if len(t) < 2:
        return tq.copy()
    n = max(1, int(round(window_s / (t[1] - t[0]))))
    return pd.Series(tq).rolling(n, center=True, min_periods=1).mean().to_numpy()


def summarize(ch: dict[str, np.ndarray]) -> dict:
    """Peak load and deviation-from-theory figures of a run (keys carry units)."""
    tq = ch["torque_Nm"]
    if len(tq) == 0:
        return {"max_torque_Nm": None, "t_at_max_s": None, "slope_at_max_deg": None,
                "mean_torque_Nm": None, "mean_abs_dev_from_theory_Nm": None, "max_abs_dev_from_theory_Nm": None,
                "max_theory_torque_Nm": None, "peak_1s_Nm": None}
    i = int(np.argmax(tq))
    dev = tq - ch["theory_torque_Nm"]
    one_s = smoothed(ch, PEAK_WINDOW_S)
    j = int(np.argmax(one_s))
    return {
        "peak_1s_Nm": float(one_s[j]),
        "t_at_peak_1s_s": float(ch["t_s"][j]),
        "slope_at_peak_1s_deg": float(ch["slope_deg"][j]),
        "max_torque_Nm": float(tq[i]),
        "t_at_max_s": float(ch["t_s"][i]),
        "slope_at_max_deg": float(ch["slope_deg"][i]),
        "rolled_at_max_m": float(ch["rolled_length_m"][i]),
        "mean_torque_Nm": float(tq.mean()),
        "max_theory_torque_Nm": float(ch["theory_torque_Nm"].max()),
        "mean_abs_dev_from_theory_Nm": float(np.abs(dev).mean()),
        "max_abs_dev_from_theory_Nm": float(np.abs(dev).max()),
        "mean_ratio_to_theory": float(tq.mean() / ch["theory_torque_Nm"].mean()),
        # like with like: Eq. 13 plus the quilt's bending, on the same records
        **({"mean_theory_bending_torque_Nm": float(ch["theory_bending_torque_Nm"].mean()),
            "mean_ratio_to_theory_bending": float(tq.mean() / ch["theory_bending_torque_Nm"].mean())}
           if "theory_bending_torque_Nm" in ch else {}),
    }
