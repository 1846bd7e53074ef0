"""The first page: what quiltroll is, a greenhouse in five numbers, and the drive it needs.

"size" queues two sizings of the house (:mod:`quiltroll.web.house`) in the server's job queue: the
quick one on the semi-analytic roll (issue 17; seconds, in a thread of the server, not the pool)
and, if asked, the MuJoCo one that confirms it (each condition simulated; it waits its turn in the
pool). The page shows the quick answer as soon as it is written and the simulated one beside it
when it ends, each read from its run folder's ``sizing.json``. Both jobs have cards on the Runs
tab, and the full editor opens on the same scenario with one click.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import tomli_w
from nicegui import ui

from quiltroll.web import cards, house, jobs, results, safety

INTRO = """\
**quiltroll** answers what drive an insulation-quilt rolling machine needs: the motor and gearbox,
the shaft tube and the brake, for dry, wet, snowy and icy weather. It simulates the quilt as a grid
of small fragments rolled up by the shaft (MuJoCo), beside the paper's theory and a semi-analytic
roll of the felt.

Here: pick a template, change the numbers of your house and press **size**. The answer on the
semi-analytic roll comes in seconds; the simulation that confirms it (tick **confirm by simulation**)
takes hours for a full-scale house and appears beside it when it ends.

The other jobs, on the **Scenario** tab (every field of the scenario): **run** simulates one roll-up
and release (torque, slope, snapshots); **convergence study** reruns it on finer grids; **Table 2
study** repeats the paper's four quilt cases; **sizing** is this page's job on any scenario.
**Runs** shows the jobs' progress, **Results** what they wrote.
"""


class StartPage:
    """The first tab's form and answers; ``on_edit(dict, template)`` opens the full editor on a scenario dict,
    ``on_queued(job)`` tells the page a job was queued."""

    def __init__(self, queue: jobs.JobQueue, runs_dir: Path, on_edit: Callable[[dict, str], None],
                 on_queued: Callable[[jobs.Job], None]):
        self.queue, self.runs_dir, self.on_edit, self.on_queued = queue, runs_dir, on_edit, on_queued
        self.inputs: dict[str, ui.input] = {}
        self.quick: jobs.Job | None = None
        self.sim: jobs.Job | None = None
        self.shown: set[str] = set()

    def build(self) -> None:
        ui.markdown(INTRO).classes("text-sm").props("data-testid=intro")
        names = house.templates()
        with ui.row().classes("items-end gap-4"):
            self.template = ui.select(names, value=names[0], label="greenhouse template",
                                      on_change=lambda e: self._load(e.value)).props(
                "data-testid=house-template").classes("w-56")
            for key, words, _ in house.INPUTS:
                self.inputs[key] = ui.input(f"{words} [{house.unit(key)}]").props(
                    f"data-testid=house-{key} dense hint='{house.allowed(key)}'").classes("w-56")
                self.inputs[key].without_auto_validation()
        with ui.row().classes("items-center gap-4"):
            # off by default: a full-scale sizing's simulations take hours on 2 cores (bench/NOTES.md:
            # the 60 m template's icy roll-up and release alone took 2371 s)
            self.confirm = ui.checkbox("confirm by simulation (MuJoCo: hours on 2 cores for a full-scale house; "
                                       "one 60 m roll-up and release alone takes about 40 min)",
                                       value=False).props("data-testid=house-confirm")
            cards.one_job_a_press(ui.button("size", icon="calculate").props("data-testid=house-size"), self.size)
            ui.button("open in the full editor", icon="edit", on_click=self._edit).props(
                "data-testid=house-edit").props("flat")
        self.error = ui.label("").classes("text-negative").props("data-testid=house-error")
        # side by side from 1024 px; below that one above the other (at 800 px the table of designs
        # ran 577 px wide in a 368 px half)
        with ui.row().classes("w-full flex-wrap lg:flex-nowrap items-start gap-6"):
            with ui.column().classes("w-full lg:w-1/2"):
                ui.label("at once: the semi-analytic roll").classes("text-bold")
                self.quick_state = ui.label("").classes("text-sm").props("data-testid=quick-state")
                self.quick_box = ui.column().classes("w-full")
            with ui.column().classes("w-full lg:w-1/2"):
                ui.label("confirmed: the simulation (MuJoCo)").classes("text-bold")
                self.sim_state = ui.label("").classes("text-sm").props("data-testid=sim-state")
                self.sim_box = ui.column().classes("w-full")
        self._load(names[0])
        if self.queue.last_house is not None:  # a reloaded page: the house last sized, and its answers
            h, self.quick, self.sim = self.queue.last_house
            self._show_house(h)
        ui.timer(0.5, self.tick)

    # --- the form ----------------------------------------------------------------------------

    def _show_house(self, h: house.House) -> None:
        """The form showing house ``h`` (its template picked without loading the template's numbers)."""
        self.template.set_value(h.template)  # loads the template's numbers ...
        for key, _, _ in house.INPUTS:  # ... then the house's own
            self.inputs[key].value = house.text(key, getattr(h, key))

    def _load(self, name: str) -> None:
        h = house.of_template(name)
        for key, _, _ in house.INPUTS:
            self.inputs[key].value = house.text(key, getattr(h, key))
            self.inputs[key].error = None
        self.error.set_text("")

    def house(self) -> tuple[house.House, dict]:
        """The form's house and its scenario dict; a number that does not parse, or is out of
        range, raises HouseError with its input named."""
        for w in self.inputs.values():
            w.error = None
        h = house.House(self.template.value, **{key: house.value(key, self.inputs[key].value or "")
                                                for key, _, _ in house.INPUTS})
        return h, house.scenario_dict(h)  # every range, named on its input

    def _fail(self, exc: house.HouseError) -> None:
        if exc.input in self.inputs:
            self.inputs[exc.input].error = exc.text
        self.error.set_text(f"cannot size: {exc.text}")

    def _edit(self) -> None:
        try:
            h, d = self.house()
        except house.HouseError as exc:
            self._fail(exc)
            return
        self.on_edit(d, h.template)

    def size(self) -> None:
        try:
            h, d = self.house()
        except house.HouseError as exc:
            self._fail(exc)
            return
        self.error.set_text("")
        toml, label = tomli_w.dumps(d), house.label(h)
        try:
            self.quick = self.queue.submit("size", toml, options={"quick": True}, label=f"{label}, semi-analytic")
            self.sim = (self.queue.submit("size", toml, label=f"{label}, simulated") if self.confirm.value else None)
        except Exception as exc:  # noqa: BLE001 -- one line, never a traceback
            self.error.set_text(f"cannot size: {safety.message(exc)}")
            return
        self.queue.last_house = (h, self.quick, self.sim)
        self.on_queued(self.sim or self.quick)
        self.shown.clear()
        self.quick_box.clear()
        self.sim_box.clear()
        self.tick()

    # --- the answers -------------------------------------------------------------------------

    def tick(self) -> None:
        for job, state, box, prefix in ((self.quick, self.quick_state, self.quick_box, "quick"),
                                        (self.sim, self.sim_state, self.sim_box, "sim")):
            if job is None:
                state.set_text("not asked" if prefix == "sim" and self.quick is not None else "")
                continue
            words = cards.state_words(job.status, job.message)
            if job.active:
                state.set_text(f"{job.label}: {words}; " + cards.study_progress(job))
                continue
            state.set_text(f"{job.label}: {words}, wall {job.elapsed_s:.0f} s")
            if job.id in self.shown:
                continue
            self.shown.add(job.id)
            folder = safety.run_folder(self.runs_dir, job.name)
            with box:
                if (folder / "sizing.json").exists():
                    results.sizing_answer(folder, prefix)
                else:
                    ui.label(f"no answer: {job.message or job.status}").classes("text-negative")
