"""The scenario editor (one per browser tab): templates, every field grouped by TOML section, in
words with its display unit, allowed range and help note (the chosen template's own), inline
errors (an upload's too, beside its uploader, until the next upload), roof CSV and TOML upload,
TOML download. The values are SI; :mod:`quiltroll.web.fields` converts at the form's edge."""

from __future__ import annotations

import re
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

import tomli_w
from nicegui import ui

from quiltroll import scenario, scenario_io
from quiltroll.errors import ScenarioError
from quiltroll.web import fields, safety


class Editor:
    """The form's values (a full two-level scenario dict), its widgets and its errors."""

    def __init__(self, on_change: Callable[[], None] | None = None):
        self.specs = fields.specs()
        self.values: dict[str, dict] = fields.template_dict(fields.PAPER)
        self.template = fields.PAPER
        """The template (or uploaded TOML's name) the form was last loaded from (a job's default label)."""
        self.template_select = None  # the template picker, once built
        self._quiet = False  # True while the picker is set without loading its template
        self.folder = Path(tempfile.mkdtemp(prefix="quiltroll-web-"))  # the uploaded roof CSV lives here
        self.widgets: dict[str, object] = {}
        self.tooltips: dict[str, object] = {}
        self.notes = fields.template_notes(fields.PAPER)  # section.key -> (note, the value it describes)
        self.errors: dict[str, str] = {}
        self.general_error: str | None = None
        self.on_change = on_change
        self.conditions: dict[str, dict] = {}  # [conditions.NAME] tables of an uploaded TOML (sizing)
        self.conditions_label = None
        self.csv_label = None
        self.csv_error = None
        self.csv_upload_error = ""  # the last roof CSV upload's error, shown until the next upload
        self.toml_error = None
        self.banner = None

    def close(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)

    # --- state -------------------------------------------------------------------------------

    @property
    def csv_path(self) -> Path | None:
        p = self.folder / fields.UPLOADED_CSV
        return p if p.exists() else None

    def validate(self) -> None:
        """Each field alone, then (all valid) the whole scenario: the CLI's checks (a number out of
        range says its range in the form's words and unit; a check across fields goes on each
        field it names)."""
        self.errors = {}
        for spec in self.specs:
            msg = fields.check(spec, self.values[spec.section][spec.key])
            if msg is not None:
                self.errors[spec.name] = msg
        self.general_error = None
        if not self.errors:
            try:
                scenario.from_dict(self.values, base_dir=self.folder)
            except ScenarioError as exc:
                # a check across fields goes on every field it names (quilt.rows x quilt.columns)
                involved = [n for n in self.widgets
                            if n == exc.field or re.search(rf"(?<![\w.]){re.escape(n)}(?!\w)", str(exc))]
                for name in involved:
                    self.errors[name] = str(exc)
                if not involved:
                    self.general_error = str(exc)
        self._show_errors()
        if self.on_change is not None:
            self.on_change()

    @property
    def valid(self) -> bool:
        return not self.errors and self.general_error is None

    @property
    def first_error(self) -> str | None:
        return next(iter(self.errors.values()), None) or self.general_error

    def scenario(self) -> scenario.Scenario:
        """The form's scenario (raises the first error's ScenarioError)."""
        return scenario.from_dict(self.values, base_dir=self.folder)

    def toml_text(self) -> str:
        """The form as a scenario TOML, with the uploaded sizing conditions; ``profile_csv`` stays
        the uploaded file's plain name."""
        return tomli_w.dumps(self.values | ({"conditions": self.conditions} if self.conditions else {}))

    def set_conditions(self, conds: dict) -> None:
        self.conditions = dict(conds)
        if self.conditions_label is not None:
            self.conditions_label.set_text(
                f"sizing conditions from the uploaded TOML: {', '.join(self.conditions)}" if self.conditions
                else "sizing conditions: dry, wet, snow, icy (the defaults; a TOML upload may set its own)")

    def set_values(self, data: dict, notes: dict | None = None) -> None:
        """Overlay ``data`` (a scenario dict or a TOML upload's tables) on the paper default and
        show it, with ``notes`` (:func:`fields.template_notes`; default: the paper preset's);
        unknown sections or keys raise the CLI's ScenarioError."""
        from quiltroll.presets import default_dict

        merged = scenario.merge(default_dict(), data)
        gh = merged["greenhouse"]
        gh["profile_csv"] = fields.UPLOADED_CSV if self.csv_path is not None and gh.get("profile") == "points" else ""
        self.values = merged
        self.notes = fields.template_notes(fields.PAPER) if notes is None else notes
        for spec in self.specs:
            w = self.widgets.get(spec.name)
            if w is None:
                continue
            v = self.values[spec.section][spec.key]
            w.value = fields.to_text(v, spec) if spec.kind in ("float", "int") else v
        self._show_csv()
        self.validate()

    # --- UI ----------------------------------------------------------------------------------

    def build(self) -> None:
        with ui.row().classes("items-end gap-4"):
            self.template_select = ui.select(
                fields.template_names(), value=fields.PAPER, label="greenhouse template",
                on_change=lambda e: None if self._quiet else self._template(e.value)).props(
                "data-testid=template").classes("w-64")
            with ui.column().classes("gap-0"):
                up = ui.upload(label="upload scenario TOML", auto_upload=True, max_file_size=safety.MAX_TOML_BYTES,
                               on_upload=self._upload_toml).props("accept=.toml data-testid=toml-upload").classes("w-64")
                _on_refusal(up, lambda why: self._toml_failed(
                    safety.refusal_words("scenario upload", why, ".toml", safety.MAX_TOML_BYTES)))
                self.toml_error = ui.label("").classes("text-negative text-xs w-64").props("data-testid=toml-error")
            ui.button("download TOML", icon="download", on_click=self._download_toml).props("data-testid=toml-download")
        self.conditions_label = ui.label("").classes("text-sm").props("data-testid=conditions")
        self.set_conditions(self.conditions)
        self.banner = ui.label("").classes("text-negative").props("data-testid=scenario-error")
        for sec in scenario.SECTIONS:
            with ui.expansion(sec, value=sec in ("greenhouse", "quilt")).classes("w-full").props(
                    f"data-testid=section-{sec} dense header-class=text-bold"):
                with ui.grid(columns=3).classes("w-full gap-x-6 gap-y-1"):
                    for spec in (s for s in self.specs if s.section == sec):
                        self._field(spec)
        self.validate()

    def _field(self, spec: fields.FieldSpec) -> None:
        v = self.values[spec.section][spec.key]
        label = spec.label
        if spec.kind == "choice":
            w = ui.select(list(spec.choices), value=v, label=label,
                          on_change=lambda e, s=spec: self._set(s, e.value))
        elif spec.kind == "bool":
            w = ui.switch(label, value=v, on_change=lambda e, s=spec: self._set(s, e.value))
        elif spec.kind == "str":  # greenhouse.profile_csv: uploaded, never a path typed in
            with ui.column().classes("gap-0"):
                self.csv_label = ui.label("").props("data-testid=csv-state")
                up = ui.upload(label="upload roof profile CSV (y_m,z_m)", auto_upload=True,
                               max_file_size=safety.MAX_CSV_BYTES, on_upload=self._upload_csv
                               ).props("accept=.csv data-testid=csv-upload")
                _on_refusal(up, lambda why: self._csv_failed(
                    safety.refusal_words("greenhouse.profile_csv", why, ".csv", safety.MAX_CSV_BYTES)))
                self.csv_error = ui.label("").classes("text-negative text-xs").props("data-testid=csv-error")
                self._show_csv()
            self.widgets[spec.name] = None
            return
        else:
            w = ui.input(label, value=fields.to_text(v, spec),
                         on_change=lambda e, s=spec: self._set(s, fields.from_text(e.value, s)))
        w.props(f"data-testid={spec.name} dense")
        if hasattr(w, "without_auto_validation"):
            w.without_auto_validation()  # the editor sets every field's error itself (_show_errors)
        if spec.kind in ("float", "int"):
            w.props["hint"] = spec.allowed  # the error message takes its place when the value is out of range
        with w:
            self.tooltips[spec.name] = ui.tooltip(self._tooltip(spec))
        self.widgets[spec.name] = w

    def _tooltip(self, spec: fields.FieldSpec) -> str:
        """The field's TOML key, range and note: the note of the TOML its value came from, while
        the field still holds the value the note was written beside."""
        return fields.tooltip(spec, fields.note_for(spec, self.notes, self.values[spec.section][spec.key]))

    def _set(self, spec: fields.FieldSpec, value) -> None:
        if self.values[spec.section][spec.key] == value and type(self.values[spec.section][spec.key]) is type(value):
            return
        self.values[spec.section][spec.key] = value
        if spec.name == "greenhouse.profile":
            self.values["greenhouse"]["profile_csv"] = (fields.UPLOADED_CSV if value == "points" and self.csv_path
                                                        else "")
            self._show_csv()
        self.validate()

    def _show_errors(self) -> None:
        for name, w in self.widgets.items():
            if w is not None and hasattr(w, "error"):
                w.error = self.errors.get(name)
        for spec in self.specs:  # a note goes when its value does (only the changed ones sent)
            tip = self.tooltips.get(spec.name)
            if tip is not None and tip.text != (text := self._tooltip(spec)):
                tip.set_text(text)
        if self.csv_error is not None:
            self.csv_error.set_text(self.csv_upload_error or self.errors.get("greenhouse.profile_csv", ""))
        if self.banner is not None:
            first = self.first_error
            self.banner.set_text(f"cannot run: {first}" if first else "")

    def _show_csv(self) -> None:
        if self.csv_label is None:
            return
        p = self.csv_path
        if p is None:
            self.csv_label.set_text("profile_csv: none uploaded")
        else:
            n = max(0, len(p.read_text().splitlines()) - 1)
            self.csv_label.set_text(f"profile_csv: uploaded, {n} points"
                                    + ("" if self.values["greenhouse"]["profile"] == "points"
                                       else ' (used with profile = "points")'))

    def load_house(self, d: dict, template: str) -> None:
        """The first page's scenario ``d``, built on ``template``: its values, the template's notes,
        and the template named in the picker (without loading the template over the values)."""
        self._quiet = True
        try:
            if self.template_select is not None:
                self.template_select.set_value(template)
        finally:
            self._quiet = False
        self.set_values(d, fields.template_notes(template))
        self.set_conditions({})
        self._loaded(template)

    def _template(self, name: str) -> None:
        try:
            self.set_values(fields.template_dict(name), fields.template_notes(name))
            self.set_conditions({})
            self._loaded(name)
        except ScenarioError as exc:
            ui.notify(str(exc), type="negative")

    def _toml_failed(self, message: str) -> None:
        """A scenario upload refused: its message beside the uploader (until the next upload) and
        in a toast."""
        if self.toml_error is not None:
            self.toml_error.set_text(message)
        ui.notify(message, type="negative", multi_line=True)

    def _csv_failed(self, message: str) -> None:
        """A roof CSV upload refused: its message under the uploader until the next upload."""
        self.csv_upload_error = message
        ui.notify(message, type="negative", multi_line=True)
        self._show_errors()

    def _loaded(self, name: str) -> None:
        """The form now holds template (or uploaded TOML) ``name``, with its conditions."""
        self.template = name
        if self.on_change is not None:
            self.on_change()

    async def _upload_toml(self, e) -> None:
        try:
            safety.check_length(e.file.size(), safety.MAX_TOML_BYTES, "scenario upload")  # before reading it
            raw = await e.file.read()
            data, conds = safety.read_toml_upload(raw)
            # the upload's own comments are its notes, over the preset's (its text read as the upload was)
            self.set_values(data, fields.template_notes(fields.PAPER) | fields.toml_notes(scenario_io.decode(raw, "scenario upload")))
            self.set_conditions(conds)
            self.toml_error.set_text("")
            self._loaded(Path(e.file.name).stem or self.template)
            ui.notify(f"loaded {e.file.name}")
        except ScenarioError as exc:
            self._toml_failed(str(exc))
        finally:
            e.sender.reset()

    async def _upload_csv(self, e) -> None:
        self.csv_upload_error = ""
        try:
            safety.check_length(e.file.size(), safety.MAX_CSV_BYTES, "greenhouse.profile_csv")
            safety.read_csv_upload(await e.file.read(), self.folder, fields.UPLOADED_CSV)
        except ScenarioError as exc:
            self._csv_failed(str(exc))
        else:
            if self.values["greenhouse"]["profile"] == "points":
                self.values["greenhouse"]["profile_csv"] = fields.UPLOADED_CSV
            ui.notify(f"roof profile {e.file.name} uploaded")
        finally:
            e.sender.reset()
        self._show_csv()
        self.validate()

    def _download_toml(self) -> None:
        ui.download.content(self.toml_text(), "scenario.toml", media_type="application/toml")


def _on_refusal(upload, say) -> None:
    """Call ``say(reasons)`` when the browser refuses a file for ``upload``: Quasar's ``rejected``
    event names each file's failed check (``accept``, ``max-file-size``), which NiceGUI's own
    ``on_rejected`` drops."""
    upload.on("rejected", lambda e: say(list(e.args or [])),
              js_handler="(entries) => emit(entries.map(x => x.failedPropValidation))")
