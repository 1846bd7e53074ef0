"""The summary of a run, computed afterwards from its records (and what the run reports of itself)."""

from __future__ import annotations

import numpy as np

from quiltroll.drive import RAMP_S
from quiltroll.result import smoothed, summarize

IN_STEP_DEG = 0.5
"""Slope deviation [deg] under which the two shaft ends count as back in step."""


def _startup(channels: dict[str, np.ndarray], record_interval_s: float) -> np.ndarray:
    """Which records are of the drive's speed ramp and the record interval that ends it."""
    return channels["t_s"] <= RAMP_S + record_interval_s + 1e-9


def rolling_up(channels: dict[str, np.ndarray], record_interval_s: float) -> np.ndarray:
    """Which records are of the roll-up after the drive's speed ramp (and the record interval that
    ends it): those its peak and mean figures cover."""
    return (channels["phase"] == 0) & ~_startup(channels, record_interval_s)


def roll_summary(channels: dict[str, np.ndarray], record_interval_s: float) -> dict:
    """Peak and mean figures of the roll-up after the drive's speed ramp (and the record interval
    that ends it); the start-up transient's peak apart."""
    up = rolling_up(channels, record_interval_s)
    summary = summarize({k: v[up] for k, v in channels.items()})
    start = _startup(channels, record_interval_s)
    summary["startup_max_torque_Nm"] = float(channels["torque_Nm"][start].max()) if start.any() else None
    return summary


RELEASE_SETTLE_S = 2.0
"""Time [s] after the drive's reversal ramp (``2 RAMP_S``) that the release's steady part starts.
The reversal transient lies within it: on the 60 m template with the 1:5 preset's soft servo it
decayed over 3 s from the reversal; with the template's own stiff servo there was none."""


def summarize_release(ch: dict[str, np.ndarray]) -> dict:
    """Torque figures of the release phase (drive reversed) [N m]. The torque (winding sense) stays
    positive while the motor holds the roll's weight on the slope; its power is then negative.
    ``holding_1s_Nm``: the largest 1 s mean of the torque in the steady part (from
    ``steady_from_s``, after the reversal and :data:`RELEASE_SETTLE_S`), which a brake or a
    self-locking gear must hold; None if the run ended before it."""
    rel = ch["phase"] == 1
    if not rel.any():
        return {"started": False}
    tq = ch["torque_Nm"][rel]
    t0 = float(ch["t_s"][rel][0])
    steady_from = t0 + 2.0 * RAMP_S + RELEASE_SETTLE_S
    steady = rel & (ch["t_s"] >= steady_from - 1e-9)
    holding = float(smoothed({k: v[steady] for k, v in ch.items()}, 1.0).max()) if steady.sum() > 1 else None
    return {"started": True, "t_start_s": t0, "min_torque_Nm": float(tq.min()),
            "max_torque_Nm": float(tq.max()), "mean_torque_Nm": float(tq.mean()),
            "steady_from_s": steady_from, "holding_1s_Nm": holding,
            "final_rolled_length_m": float(ch["rolled_length_m"][rel][-1])}


def _signed_max(x: np.ndarray) -> float:
    """The value of largest magnitude, with its sign."""
    return float(x[int(np.argmax(np.abs(x)))])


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
        "max_skew_deg": _signed_max(ch["skew_deg"]),
        "final_skew_deg": float(ch["skew_deg"][-1]),
        "max_twist_deg": _signed_max(ch["twist_deg"]),
        "max_bow_m": _signed_max(ch["bow_m"]),
        # the torque the two motors spend against each other through the shaft
        "max_circulating_torque_Nm": float(0.5 * np.abs(ch["torque_left_Nm"] - ch["torque_right_Nm"]).max()),
        "max_torsion_Nm": float(ch["torsion_max_Nm"].max()),
        "max_bending_Nm": float(ch["bending_max_Nm"].max()),
        "max_von_mises_Pa": stress,
        "min_safety_factor": yield_Pa / stress if stress > 0 else float("inf"),
        "t_at_min_safety_s": float(ch["t_s"][j]),
    }
