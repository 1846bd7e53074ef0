"""Figures from results (never simulate here)."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from quiltroll import atomic

# Figures are made without pyplot: no global state, no backend to choose (savefig draws with Agg),
# nothing changed for a program that imports this module.


def torque_figure(ch: dict, title: str = "", theory: dict | None = None, model: dict | None = None):
    """Torque vs time with the quasi-static theory (top), slope and rolled length (bottom);
    ``model``: the channels of the semi-analytic roll's own path (:func:`quiltroll.roll_model.roll_up`).

    ``ch`` holds simulation channels (``t_s, torque_Nm, theory_torque_Nm, slope_deg,
    rolled_length_m``) or, for a theory-only figure, the channels of
    :func:`quiltroll.theory.theory_curve`.
    """
    fig = Figure(figsize=(9, 6.5))
    (ax, ax2) = fig.subplots(2, 1, sharex=True, height_ratios=[2, 1])
    if "torque_Nm" in ch:
        ax.plot(ch["t_s"], ch["torque_Nm"], color="C0", lw=0.9, label="simulated drive torque")
    ax.plot(ch["t_s"], ch["theory_torque_Nm"], color="C3", lw=1.6,
            label="theory Eq. 13 (simulated state)" if "torque_Nm" in ch else "theory Eq. 13")
    if "roll_model_torque_Nm" in ch:
        ax.plot(ch["t_s"], ch["roll_model_torque_Nm"], color="C5", lw=0.9,
                label="semi-analytic roll (simulated state)" if "torque_Nm" in ch else "semi-analytic roll")
    if theory is not None:
        ax.plot(theory["t_s"], theory["theory_torque_Nm"], color="C2", lw=1.0, ls="--",
                label="theory Eq. 13 (ideal roll path)")
    if model is not None:
        up = model["phase"] == 0
        ax.plot(model["t_s"][up], model["torque_Nm"][up], color="C5", lw=0.9, label="semi-analytic roll")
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


def _legend(ax, **kw) -> None:
    """The axes' legend, if anything on them is labelled (a study stopped before any case ran
    draws an empty figure, and matplotlib warns on a legend of nothing)."""
    if ax.get_legend_handles_labels()[1]:
        ax.legend(**kw)


def save(fig, path: str | Path) -> Path:
    with atomic.replacing(path) as tmp:
        fig.savefig(tmp, dpi=120)
    return Path(path)


def overlay_figure(channels: dict[str, dict], smoother, title: str = ""):
    """Several runs' drive torque (``smoother(ch)``) with their theory curves, one colour each."""
    fig = Figure(figsize=(9, 5))
    ax = fig.subplots()
    for i, (name, ch) in enumerate(channels.items()):
        ax.plot(ch["t_s"], smoother(ch), color=f"C{i}", lw=1.2, label=f"{name} simulated")
        ax.plot(ch["t_s"], ch["theory_torque_Nm"], color=f"C{i}", lw=1.0, ls="--", label=f"{name} theory")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("drive torque [N m]")
    ax.grid(alpha=0.3)
    _legend(ax, fontsize=8, ncol=2)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig


def convergence_figure(table):
    """Peak, 1 s peak and mean torque (and mean ratio to theory) against rows, per grading and time
    step; cases that diverged are crosses at their partial values, off the lines."""
    fig = Figure(figsize=(11, 4.5))
    (ax, ax2) = fig.subplots(1, 2)
    done = ~table["stop"].astype(str).str.startswith("diverged")
    # one line per grading and time step asked for (the automatic step moves with the rows where
    # there are bushings: grouped by the step used, each case was a point of its own)
    for i, ((grading, dt), grp) in enumerate(table.groupby(["grading", table["timestep_s"].astype(str)])):
        g = grp.sort_values("rows")
        ok = g[done[g.index]]
        tag = f"{grading}, dt {dt if dt == 'auto' else f'{float(dt) * 1e3:.2g} ms'}"
        ax.plot(ok["rows"], ok["peak_Nm"], "o-", color=f"C{i}", label=f"peak, {tag}")
        ax.plot(ok["rows"], ok["peak_1s_Nm"], "s--", color=f"C{i}", label=f"1 s peak, {tag}")
        ax.plot(ok["rows"], ok["mean_Nm"], "^:", color=f"C{i}", label=f"mean, {tag}")
        ax2.plot(ok["rows"], ok["mean_ratio"], "o-", color=f"C{i}", label=tag)
        bad = g[~done[g.index]]
        if len(bad):
            ax.plot(bad["rows"], bad["peak_1s_Nm"], "x", color=f"C{i}", ms=9, label=f"diverged (1 s peak so far), {tag}")
    finished = table[done]
    if len(finished):
        ax.axhline(float(finished["theory_peak_Nm"].max()), color="k", lw=0.8, label="theory peak")
    ax2.axhline(1.0, color="k", lw=0.8)
    for a in (ax, ax2):
        a.set_xscale("log")
        a.set_xlabel("rows of fragments per column")
        a.grid(alpha=0.3)
    ax.set_ylabel("torque [N m]")
    ax2.set_ylabel("mean torque / mean theory [-]")
    _legend(ax, fontsize=6)
    _legend(ax2, fontsize=7)
    fig.tight_layout()
    return fig


def validation_figure(v, theory_fitted_Nm=None, title: str = ""):
    """Measured tests (aligned), their mean +- 1 std band, the simulation and the fitted theory."""
    fig = Figure(figsize=(9, 6.5))
    (ax, ax2) = fig.subplots(2, 1, sharex=True, height_ratios=[2, 1])
    for i, (tid, tq) in enumerate(v.tests_Nm.items()):
        ax.plot(v.t_s, tq, lw=0.6, alpha=0.5, color="0.5", label="measured tests" if i == 0 else None)
    ax.fill_between(v.t_s, v.mean_Nm - v.std_Nm, v.mean_Nm + v.std_Nm, color="C1", alpha=0.3,
                    label="measured mean +- 1 std")
    ax.plot(v.t_s, v.mean_Nm, color="C1", lw=1.4, label="measured mean")
    ax.plot(v.t_s, v.simulated_Nm, color="C0", lw=1.0, label="simulated")
    if theory_fitted_Nm is not None:
        ax.plot(v.t_s, theory_fitted_Nm, color="C3", lw=1.4, ls="--", label=f"theory, fitted k = {v.fitted_k:.3f}")
    ax.set_ylabel("drive torque [N m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    err = v.mean_Nm - v.simulated_Nm
    ax2.plot(v.t_s, err, color="C2", lw=0.9, label="measured mean - simulated")
    ax2.axhspan(-2.0, 2.0, color="C2", alpha=0.1, label="paper's +-2 N m")
    ax2.set_ylabel("error [N m]")
    ax2.set_xlabel("time [s] (simulation clock)")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    return fig


def fig7_figure(ch: dict, title: str = ""):
    """Fig. 7-style plot of a double-side run: slope at both ends, both motors' torque and current,
    and the left-right deviation with the controller's speed correction."""
    fig = Figure(figsize=(9, 10.5))
    (a1, a2, a3, a4) = fig.subplots(4, 1, sharex=True)
    t = ch["t_s"]
    a1.plot(t, ch["slope_left_deg"], color="C0", label="left end")
    a1.plot(t, ch["slope_right_deg"], color="C3", ls="--", label="right end")
    a1.set_ylabel("roof slope at end [deg]")
    a1.legend(fontsize=8)
    a2.plot(t, ch["torque_left_Nm"], color="C0", lw=0.8, label="left motor torque")
    a2.plot(t, ch["torque_right_Nm"], color="C3", lw=0.8, label="right motor torque")
    a2.set_ylabel("torque [N m]")
    a2b = a2.twinx()
    a2b.plot(t, ch["current_left_A"], color="C0", lw=0.5, alpha=0.4)
    a2b.plot(t, ch["current_right_A"], color="C3", lw=0.5, alpha=0.4)
    a2b.set_ylabel("current [A] (faint)")
    a2.legend(fontsize=8)
    a3.plot(t, ch["deviation_deg"], color="C2", label="deviation (slope right - left)")
    a3.set_ylabel("deviation [deg]")
    a3b = a3.twinx()
    a3b.plot(t, 100 * ch["correction"], color="C4", lw=0.8, label="speed correction")
    a3b.set_ylabel("correction [%]", color="C4")
    a3.legend(fontsize=8, loc="upper left")
    a3b.legend(fontsize=8, loc="lower right")
    if "skew_deg" in ch:
        a4.plot(t, ch["skew_deg"], color="C1", label="skew in the roof plane (+: left leads)")
        a4.set_ylabel("skew [deg]")
        a4b = a4.twinx()
        a4b.plot(t, ch["twist_deg"], color="C5", lw=0.8, label="twist, right end - left")
        a4b.set_ylabel("twist [deg]", color="C5")
        a4.legend(fontsize=8, loc="upper left")
        a4b.legend(fontsize=8, loc="lower right")
    a4.set_xlabel("time [s]")
    for a in (a1, a2, a3, a4):
        a.grid(alpha=0.3)
    if title:
        a1.set_title(title)
    fig.tight_layout()
    return fig


def skew_figure(channels: dict[str, dict], cause_of):
    """The skew of the shaft in the roof plane against time for each case of a deviation study:
    one colour per cause (``cause_of(name)``), solid without and dashed with the correction (a
    name that is not its cause's)."""
    fig = Figure(figsize=(9, 5))
    ax = fig.subplots()
    colours: dict[str, str] = {}
    for name, ch in channels.items():
        cause = cause_of(name)
        colour = colours.setdefault(cause, f"C{len(colours)}")
        ax.plot(ch["t_s"], ch["skew_deg"], color=colour, ls="--" if name != cause else "-", lw=1.0, label=name)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("skew in the roof plane [deg] (+: left end leads)")
    ax.grid(alpha=0.3)
    _legend(ax, fontsize=8, ncol=2)
    fig.tight_layout()
    return fig
