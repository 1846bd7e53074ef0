"""The results views: a run's torque plot, summary and pictures; a study's table and curves; a
sizing's answer and table; the overlay of runs; the zip of a run folder."""

from __future__ import annotations

import base64
import json
from pathlib import Path

import pandas as pd
from nicegui import ui

from quiltroll import report, sizing_report
from quiltroll.errors import ScenarioError
from quiltroll.web import figures, jobs, labels, runs, safety

def _rows_table(rows: list[dict], columns, testid: str, wrap: bool = False) -> None:
    """A table of ``rows`` with ``columns`` ``(key, header, format)``, each cell as report.md
    writes it (:func:`quiltroll.report.cells`): numbers rounded to what they carry."""
    cols = [{"name": k, "label": h, "field": k, "align": "left"} for k, h, _ in columns]
    body = [dict(zip((k for k, _, _ in columns), report.cells(r, columns))) for r in rows]
    ui.table(columns=cols, rows=body).props(f"dense flat data-testid={testid}" + (" wrap-cells" if wrap else "")).classes(
        "w-full")


def _png(folder: Path, path: Path, width: str = "100%"):
    """The picture at ``path`` in run folder ``folder``, inlined, if it is a file inside the folder
    (:func:`quiltroll.web.safety.inside`); a link out of it is named, not read."""
    real = safety.inside(folder, path.relative_to(folder))
    if real is None:
        return ui.label(f"{path.name}: not shown (not a file inside the run folder)").classes("text-warning text-sm")
    data = base64.b64encode(real.read_bytes()).decode()
    return ui.image(f"data:image/png;base64,{data}").style(f"width: {width}").props(f"alt={path.name}")


def _zip_link(name: str) -> None:
    ui.link("download the whole run folder (zip)", f"/download/{name}.zip").props("data-testid=zip-link download")


def _animation(folder: Path, on_animate) -> None:
    ui.label("side-view animation (the roll along the shaft axis)").classes("text-bold")
    if (folder / jobs.ANIMATION).exists():
        ui.image(f"/media/{folder.name}/{jobs.ANIMATION}").style("width: 480px").props(
            f"alt={jobs.ANIMATION} data-testid=animation")
    elif (folder / "states.npz").exists() and on_animate is not None:
        ui.button("make the animation (a queued job)", icon="movie",
                  on_click=lambda: on_animate(folder.name)).props("data-testid=animate")


def show_run(folder: Path, on_animate=None) -> None:
    s = runs.summary(folder)
    ts = runs.timeseries(folder)
    ui.label(f"run {folder.name}: {report.stop_words(s['stop_reason'])}").classes("text-lg").props(
        "data-testid=result-title")
    _zip_link(folder.name)
    with ui.row().classes("w-full no-wrap items-start gap-6"):
        with ui.column().classes("w-1/3"):
            ui.label("summary (as report.md gives it)").classes("text-bold")
            _rows_table(report.run_summary_rows(s), (("quantity", "quantity", ""), ("value", "value", "")),
                        "run-summary", wrap=True)
            for w in s.get("warnings", []):
                ui.label(f"warning: {w}").classes("text-warning text-sm")
        with ui.column().classes("w-2/3"):
            if len(ts):
                ui.plotly(figures.torque(ts, runs.theory_path(folder), title="drive torque and theory")).classes(
                    "w-full").props("data-testid=torque-plot")
            else:
                ui.label("no records (the run stopped before its first record)")
    _animation(folder, on_animate)
    pics = runs.pictures(folder)
    if pics:
        ui.label("side view and snapshots").classes("text-bold")
        with ui.row().classes("w-full gap-2"):
            for p in pics:
                _png(folder, p, "32%" if p.name != "sideview.png" else "60%")


def _case_curves(folder: Path) -> dict[str, pd.DataFrame]:
    out = {}
    for sub in sorted(p for p in folder.iterdir() if p.is_dir() and not p.is_symlink()):
        path = safety.inside(folder, Path(sub.name) / "timeseries.csv")
        if path is not None:
            out[sub.name] = pd.read_csv(path)
    return out


def _table(df: pd.DataFrame, testid: str) -> None:
    df = df.copy()
    for c in df.columns:
        if pd.api.types.is_float_dtype(df[c]):
            df[c] = df[c].map(lambda v: "" if pd.isna(v) else f"{v:.4g}")
    cols = [{"name": c, "label": c, "field": c} for c in df.columns]
    ui.table(columns=cols, rows=df.astype(str).to_dict("records")).props(f"dense flat data-testid={testid}").classes(
        "w-full")


def show_study(folder: Path, kind: str) -> None:
    ui.label(f"{'Table 2' if kind == 'table2' else 'convergence'} study {folder.name}").classes("text-lg").props(
        "data-testid=result-title")
    _zip_link(folder.name)
    _table(pd.read_csv(safety.must_be_inside(folder, "table2.csv" if kind == "table2" else "convergence.csv")),
           "study-table")
    curves = _case_curves(folder)
    if curves:
        ui.plotly(figures.overlay(curves)).classes("w-full")
    for png in ("fig9_overlay.png", "convergence.png"):
        if (folder / png).exists():
            _png(folder, folder / png, "70%")


def show_sizing(folder: Path) -> None:
    info = json.loads(safety.must_be_inside(folder, "sizing.json").read_text())
    ui.label(f"sizing {folder.name}").classes("text-lg").props("data-testid=result-title")
    _zip_link(folder.name)
    ui.markdown(info["answer"]).props("data-testid=sizing-answer")
    _rows_table(info["rows"], sizing_report.DESIGN_COLS, "sizing-table")
    if info.get("condition_rows"):
        _rows_table(info["condition_rows"], sizing_report.COND_COLS, "sizing-conditions")
    for png in sorted(folder.glob("torque_*.png")):
        _png(folder, png, "48%")


def sizing_answer(folder: Path, prefix: str) -> None:
    """A sizing's answer paragraph and its designs, one per layout (the first page's side-by-side
    view; testids ``PREFIX-answer`` and ``PREFIX-table``)."""
    info = json.loads(safety.must_be_inside(folder, "sizing.json").read_text())
    ui.markdown(info["answer"]).props(f"data-testid={prefix}-answer")
    cols = [c for c in sizing_report.DESIGN_COLS if c[0] in SHORT_DESIGN]
    _rows_table(info["rows"], cols, f"{prefix}-table", wrap=True)  # half the page wide: cells wrap


SHORT_DESIGN = ("layout", "motors", "motor_kW", "motor_governing", "gear_ratio", "tube", "shaft_safety_factor",
                "edge_lag_mm", "brake_Nm", "governing")
"""The design columns the first page shows (the Results tab shows them all)."""


def show(runs_dir: Path, name: str, on_animate=None) -> None:
    """Render run folder ``name`` (a name from :func:`runs.listing`) into the current container;
    ``on_animate(name)`` queues a run's animation."""
    folder = safety.run_folder(runs_dir, name)
    if not folder.is_dir():
        ui.label(f"run: no run named {name!r}").classes("text-negative")
        return
    kind = runs.kind_of(folder)
    label = runs.meta(folder).get("label") or labels.folder_label(folder)
    ui.label(label).classes("text-h6").props("data-testid=result-label")  # what the user called it
    try:
        _show_kind(folder, kind, on_animate)
    except ScenarioError as exc:  # a file of the folder that links out of it: named, never read
        ui.label(safety.message(exc)).classes("text-negative").props("data-testid=result-refused")


def _show_kind(folder: Path, kind: str, on_animate) -> None:
    if kind == "run":
        show_run(folder, on_animate)
    elif kind in ("table2", "convergence"):
        show_study(folder, kind)
    elif kind == "size":
        show_sizing(folder)
    else:
        meta = runs.meta(folder)
        ui.label(f"{folder.name}: no results yet ({meta.get('status', 'incomplete')}"
                 f"{': ' + meta['message'] if meta.get('message') else ''})")


def overlay(runs_dir: Path, names: list[str]) -> None:
    """The torque of the runs ``names`` on one plot, each called by its label in the legend (two
    runs of one label told apart by their folders' tags)."""
    curves = {}
    for n in names:
        folder = safety.run_folder(runs_dir, n)
        if runs.kind_of(folder) == "run":
            curves[n] = runs.timeseries(folder)
    if len(curves) < 2:
        ui.label("pick two or more runs (of kind run) to overlay")
        return
    known = {r.name: r.label for r in runs.listing(runs_dir)}
    legend = labels.legend_names({n: known.get(n, n) for n in curves})
    ui.plotly(figures.overlay(curves, legend)).classes("w-full").props("data-testid=overlay-plot")
