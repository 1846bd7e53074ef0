"""Figures from results (never simulate here)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def torque_figure(ch: dict, title: str = "", theory: dict | None = None):
    """Torque vs time with the quasi-static theory (top), slope and rolled length (bottom).

    ``ch`` holds simulation channels (``t_s, torque_Nm, theory_torque_Nm, slope_deg,
    rolled_length_m``) or, for a theory-only figure, the channels of
    :func:`quiltroll.theory.theory_curve`.
    """
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, height_ratios=[2, 1])
    if "torque_Nm" in ch:
        ax.plot(ch["t_s"], ch["torque_Nm"], color="C0", lw=0.9, label="simulated drive torque")
    ax.plot(ch["t_s"], ch["theory_torque_Nm"], color="C3", lw=1.6,
            label="theory Eq. 13 (simulated state)" if "torque_Nm" in ch else "theory Eq. 13")
    if theory is not None:
        ax.plot(theory["t_s"], theory["theory_torque_Nm"], color="C2", lw=1.0, ls="--",
                label="theory Eq. 13 (ideal roll path)")
    ax.set_ylabel("torque [N m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    if title:
        ax.set_title(title)
    ax2.plot(ch["t_s"], ch["slope_deg"], color="C1", label="roof slope at roll contact")
    ax2.set_ylabel("slope [deg]", color="C1")
    ax2.set_xlabel("time [s]")
    ax2.grid(alpha=0.3)
    ax3 = ax2.twinx()
    ax3.plot(ch["t_s"], ch["rolled_length_m"], color="C4", label="rolled length")
    ax3.set_ylabel("rolled length [m]", color="C4")
    fig.tight_layout()
    return fig


def save(fig, path: str | Path) -> Path:
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
