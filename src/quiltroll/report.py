"""Markdown reports: tables, embedded figures, resolved scenarios, software versions."""

from __future__ import annotations

import platform
from collections.abc import Sequence
from pathlib import Path

from quiltroll import atomic


def md_table(rows: Sequence[dict], columns: Sequence[tuple[str, str, str]]) -> str:
    """Markdown table; ``columns`` are ``(key, header, format)`` with a ``str.format`` spec."""
    head = "| " + " | ".join(h for _, h, _ in columns) + " |"
    sep = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(cells(r, columns)) + " |" for r in rows]
    return "\n".join([head, sep, *body])


def cells(row: dict, columns: Sequence[tuple[str, str, str]]) -> list[str]:
    """The cells of one row of a table of ``columns`` (as :func:`md_table` writes them): each value
    by its ``str.format`` spec, '' where it is missing."""
    out = []
    for key, _, fmt in columns:
        v = row.get(key)
        out.append("" if v is None else (format(v, fmt) if fmt else str(v)))
    return out


def versions() -> str:
    """Software versions (quiltroll, Python, every declared dependency) and the machine, as a
    Markdown bullet list."""
    from quiltroll.provenance import versions as installed

    items = installed() | {"machine": f"{platform.machine()}, {platform.system()}"}
    return "\n".join(f"- {k}: {v}" for k, v in items.items())


def scenario_block(name: str, toml_text: str) -> str:
    """A collapsible block with a resolved scenario."""
    return f"<details><summary>scenario {name}</summary>\n\n```toml\n{toml_text}```\n\n</details>\n"


def write(path: str | Path, title: str, sections: Sequence[tuple[str, str]]) -> Path:
    """Write ``# title`` and ``## heading`` + text for each section; figures are linked relative."""
    parts = [f"# {title}\n"]
    for heading, text in sections:
        parts.append(f"## {heading}\n\n{text.rstrip()}\n")
    return atomic.write_text(path, "\n".join(parts))


def stop_words(reason: str) -> str:
    """A run's stop reason as a sentence for a person."""
    if reason == "wound":
        return "the quilt was wound up (all but numerics.stop_margin_m of it)"
    if reason == "released":
        return "the quilt was wound up and released again"
    if reason == "duration":
        return "the run reached its set duration"
    if reason == "interrupted":
        return "the run was stopped before its end (cancelled, or interrupted); everything up to then is kept"
    if reason.startswith("diverged"):
        return f"the run diverged ({reason.partition(': ')[2]}); everything up to then is kept"
    return reason


def _num(value: float | None, digits: int, unit: str = "") -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}f}" + (f" {unit}" if unit else "")


def _with_error(s: dict, key: str, digits: int = 1) -> str:
    """``X +- e N m (grid)`` with the grid error of summary ``s`` (:mod:`quiltroll.grid_error`), or
    ``X N m`` and why there is none."""
    value = _num(s.get(key), digits)
    ge = s.get("grid_error")
    if not ge:
        return f"{value} N m"
    if not ge["available"]:
        return f"{value} N m (grid error not estimated: {ge['reason']})"
    e = ge["estimate"][key]
    return f"{value} +- {_num(e, digits)} N m (grid)" if e is not None else f"{value} N m"


def band_words(m: dict, digits: int = 1) -> str:
    """The semi-analytic roll's band (a summary's ``roll_model``), as words to follow its mean;
    empty where it has none (a rigid quilt)."""
    if not m.get("peak_1s_band_Nm"):
        return ""
    (p0, p1), (m0, m1) = m["peak_1s_band_Nm"], m["mean_band_Nm"]
    return (f" (band over the winding tension and the step's drape: 1 s peak {p0:.{digits}f}-{p1:.{digits}f} N m, "
            f"mean {m0:.{digits}f}-{m1:.{digits}f} N m)")


def roll_model_words(m: dict) -> str:
    """The semi-analytic roll's figures (a summary's ``roll_model``) in a line."""
    ratio = ""
    if m.get("sim_over_model_peak_1s") is not None:
        ratio = (f"; simulation / model {m['sim_over_model_peak_1s']:.2f} (1 s peak), "
                 f"{m['sim_over_model_mean']:.2f} (mean)")
    return (f"1 s peak {m['peak_1s_Nm']:.1f} N m at slope {m['slope_at_peak_1s_deg']:.1f} deg, mean "
            f"{m['mean_torque_Nm']:.1f} N m{band_words(m)}{ratio}; rigid-step bound {m['rigid_step_bound_Nm']:.1f} N m "
            f"(the upper bound of the peak)")


def run_summary_rows(s: dict) -> list[dict]:
    """The summary of a run as (quantity, value) rows, each rounded to the digits it carries
    (torques to 0.1 N m on the 1:5 model's 10-30 N m, times to the 0.1 s of the records)."""
    rows = []
    if s.get("grid"):
        rows.append({"quantity": "grid", "value": s["grid"]})
    if s.get("max_torque_Nm") is not None:
        rows += [
            {"quantity": "1 s peak drive torque (sizes the motor)",
             "value": f"{_with_error(s, 'peak_1s_Nm')} at t = {_num(s.get('t_at_peak_1s_s'), 1, 's')}, roof slope "
                      f"{_num(s.get('slope_at_peak_1s_deg'), 1, 'deg')}"},
            {"quantity": "mean drive torque", "value": _with_error(s, "mean_torque_Nm")},
            {"quantity": "raw peak (grid-dependent: spikes under 0.1 s)",
             "value": f"{_num(s['max_torque_Nm'], 1, 'N m')} at t = {_num(s['t_at_max_s'], 1, 's')}, roof slope "
                      f"{_num(s['slope_at_max_deg'], 1, 'deg')}"},
            {"quantity": "theory peak (Eq. 13)", "value": _num(s["max_theory_torque_Nm"], 1, "N m")},
            *([{"quantity": f"second method: the semi-analytic roll ({s['roll_model']['contacts']} quilt, quiltroll.roll_model)",
                "value": roll_model_words(s["roll_model"])}] if s.get("roll_model") else []),
            {"quantity": "mean / theory on the same records: Eq. 13, Eq. 13 plus bending",
             "value": f"{_num(s.get('mean_ratio_to_theory'), 3)}, {_num(s.get('mean_ratio_to_theory_bending'), 3)}"},
            {"quantity": "mean / max abs(simulation - theory)",
             "value": f"{_num(s['mean_abs_dev_from_theory_Nm'], 1)} / {_num(s['max_abs_dev_from_theory_Nm'], 1, 'N m')}"},
        ]
    if s.get("min_safety_factor") is not None:
        rows += [{"quantity": "largest deviation of the two ends",
                  "value": f"{_num(s['max_deviation_deg'], 2, 'deg')} at t = {_num(s['t_at_max_deviation_s'], 1, 's')}"},
                 {"quantity": "least shaft safety factor (von Mises)", "value": _num(s["min_safety_factor"], 1)}]
    rows += [
        {"quantity": "rolled length at the end", "value": _num(s.get("final_rolled_length_m"), 2, "m")},
        {"quantity": "simulated", "value": f"{_num(s['sim_s'], 1, 's')} in {_num(s['wall_s'], 0, 's')} wall, "
                                           f"time step {_num(s['dt_s'] * 1e3, 3, 'ms')}"},
        {"quantity": "stop", "value": stop_words(s["stop_reason"])},
    ]
    return rows


def run_report(out: Path, sc, res, built=None, snapshots: int | None = 3) -> list[str]:
    """``report.md`` of a run: summary, torque plot, side view and (if OpenGL works) snapshots;
    returns the warnings it met (no snapshots where there is no OpenGL). ``built``: the run's
    :class:`quiltroll.model.Built` (``run.st.b``), which the pictures then use instead of
    building the model again; ``snapshots``: how many of the side view's three times (start,
    middle, end) are rendered, the last ones (1 to 3; None: neither side view nor snapshots)."""
    import numpy as np

    from quiltroll import plots, render

    warnings = []
    pics = ""
    if snapshots is not None and not 1 <= snapshots <= 3:
        raise ValueError(f"snapshots must be 1 to 3 or None; got {snapshots}")
    if len(res.channels["t_s"]) and res.states and snapshots is not None:
        rep = render.Replay.from_result(sc, res, built)
        times = tuple(np.linspace(rep.t_s[0], rep.t_s[-1], 3))
        plots.save(render.side_view_figure(rep, times), out / "sideview.png")
        pics = "![side view](sideview.png)\n\n"
        try:
            snaps = render.snapshots(rep, times[-snapshots:], out / "snapshots", width=480, height=360)
            pics += " ".join(f"![{f.stem}](snapshots/{f.name})" for f in snaps)
        except Exception as exc:  # noqa: BLE001 -- no OpenGL here: the side view stands in, and we say so
            warnings.append(f"no snapshots ({type(exc).__name__}: {exc}); side view only")
            pics += f"(no rendered snapshots: {type(exc).__name__})"
    double = sc.machine.layout == "double"
    write(out / "report.md", "quiltroll run", [
        ("Summary", md_table(run_summary_rows(res.summary.to_dict()), [("quantity", "quantity", ""), ("value", "value", "")])),
        ("Drive torque", "![torque](torque.png)" + ("\n\n![Fig. 7](fig7.png)" if double else "")),
        ("Roll-up", pics or ("not drawn" if snapshots is None else "no states")),
        ("Scenario", scenario_block("resolved", res.scenario_toml)),
        ("Software", versions()),
    ])
    return warnings


def run_lines(s: dict) -> list[str]:
    """The few lines ``quiltroll run`` prints of a run's summary ``s``: peak and theory, the two
    ends and the shaft (double layout), the release."""
    lines: list[str] = []
    if s.get("grid"):
        ge = s.get("grid_error")
        lines.append(f"grid: {s['grid']}" + (f"; error from a companion on {ge['companion_rows']} rows"
                                            if ge and ge["available"] else ""))
    if s["max_torque_Nm"] is not None:
        lines.append(
            f"1 s peak {_with_error(s, 'peak_1s_Nm')} at t = {s['t_at_peak_1s_s']:.1f} s (slope "
            f"{s['slope_at_peak_1s_deg']:.1f} deg); mean {_with_error(s, 'mean_torque_Nm')}; raw peak "
            f"{s['max_torque_Nm']:.1f} N m (grid-dependent); theory peak {s['max_theory_torque_Nm']:.1f} N m; mean / "
            f"theory {s['mean_ratio_to_theory']:.2f} (Eq. 13), {s.get('mean_ratio_to_theory_bending', float('nan')):.2f} "
            f"(Eq. 13 plus bending)")
    if s.get("roll_model"):
        lines.append(f"second method, the semi-analytic roll ({s['roll_model']['contacts']} quilt): "
                     + roll_model_words(s["roll_model"]))
    if s.get("min_safety_factor") is not None:
        back = s["t_back_in_step_s"]
        lines.append(
            f"deviation: max {s['max_deviation_deg']:.2f} deg at t = {s['t_at_max_deviation_s']:.1f} s, "
            f"back in step {'at t = %.1f s' % back if back is not None else 'not reached'}; motors max "
            f"{s['max_torque_left_Nm']:.1f} / {s['max_torque_right_Nm']:.1f} N m; shaft safety factor "
            f"{s['min_safety_factor']:.1f}")
    if "release" in s and s["release"].get("started"):
        r = s["release"]
        lines.append(f"release from t = {r['t_start_s']:.1f} s: torque {r['min_torque_Nm']:.2f} .. "
                      f"{r['max_torque_Nm']:.1f} N m, mean {r['mean_torque_Nm']:.1f} N m")
    return lines
