"""The cards of the Runs tab: a job's card (state, simulated time of total, torque now, wall
time, ETA, the live torque plot of a run, the case running and its torque of a study, cancel and
show-results buttons), and a past run folder's card (its label, kind, final state, show results)."""

from __future__ import annotations

from nicegui import ui

from quiltroll.web import figures, jobs, runs

STATUS_WORDS = {"queued": "waiting in the queue", "running": "running", "stopping": "stopping...",
                "done": "finished", "cancelled": "cancelled (results so far kept)", "failed": "failed"}


def state_words(status: str, message: str = "") -> str:
    """A job's state as its card says it: ``finished (stopped: duration)``, ``stopping...``,
    ``cancelled before it started``."""
    if status == "cancelled" and message == jobs.BEFORE_START:
        return jobs.BEFORE_START
    return STATUS_WORDS.get(status, status) + (f" ({message})" if message else "")


def _eta(job: jobs.Job) -> str:
    return duration_words(job.eta_s)


def duration_words(s: float | None) -> str:
    """Wall seconds as a person reads them: ``45 s``, ``12 min``, ``8.6 h`` ('-' for None)."""
    if s is None:
        return "-"
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


class JobCard:
    """One job's card: state, simulated time, torque so far, ETA, live plot, cancel."""

    def __init__(self, job: jobs.Job, on_show, on_cancel):
        """``on_cancel(job_id)`` cancels the job (:meth:`jobs.JobQueue.cancel`); the card shows
        its new state at once, without waiting for the page's next tick."""
        self.job = job
        self.n_points = -1
        self.was_active = job.active

        def cancel() -> None:
            on_cancel(job.id)
            self.update()

        with ui.card().classes("w-full").props(f"data-testid=job-{job.name} data-jobid={job.id}") as self.card:
            with ui.row().classes("items-center gap-4 w-full"):
                ui.label(f"{job.label}: {job.name}").classes("text-bold")
                self.state = ui.label("").props("data-testid=job-state")
                ui.space()
                self.cancel = ui.button("cancel", icon="stop", color="negative",
                                        on_click=cancel).props("data-testid=job-cancel")
                self.show = ui.button("show results", on_click=lambda: on_show(job.name)).props(
                    "data-testid=job-show")
            self.bar = ui.linear_progress(value=0.0, show_value=False).props("instant-feedback")
            self.text = ui.label("").props("data-testid=job-progress")
            self.plot = ui.plotly(figures.live([], [])).classes("w-full") if job.kind == "run" else None
        self.update()

    def update(self) -> None:
        j = self.job
        self.state.set_text(state_words(j.status, j.message))
        self.cancel.set_visibility(j.cancellable)
        self.show.set_visibility(not j.active and j.status != "failed" and j.message != jobs.BEFORE_START)
        if j.kind == "run":
            total = f"{j.total_s:.1f}" if j.total_s else "?"
            tq = f"{j.torque_points[-1]:.2f} N m" if j.torque_points else "-"
            self.text.set_text(f"simulated {j.t_s:.1f} s of {total} s; torque now {tq}; wall {j.elapsed_s:.0f} s; "
                               f"ETA {_eta(j)}")
            self.bar.set_value(j.fraction)
            if self.plot is not None and len(j.t_points) != self.n_points:
                self.n_points = len(j.t_points)
                self.plot.update_figure(figures.live(j.t_points, j.torque_points))
        elif j.kind == "animation":
            self.text.set_text(f"wall {j.elapsed_s:.0f} s")
            if j.status == "running":
                self.bar.props("indeterminate")
            else:
                self.bar.props(remove="indeterminate")
        else:  # a study or sizing: its cases in the shared pool, each reporting its time and torque
            self.text.set_text(study_progress(j))
            self.bar.set_value(j.fraction)


def _Nm(v: float | None) -> str:
    return "-" if v is None else f"{v:.2f} N m"


def study_progress(j: jobs.Job) -> str:
    """A study's progress line: the case last reported on (number, name, simulated time, torque
    now and peak so far), the cases done, wall time and ETA."""
    case = (f"case {j.case} of {j.n_cases} ({j.case_name}): simulated {j.t_s:.1f} s of {j.total_s:.1f} s; "
            f"torque now {_Nm(j.torque_Nm)}, peak {_Nm(j.peak_Nm)}; " if j.case else "")
    done = f"{j.cases_done} of {j.n_cases} cases done; " if j.n_cases else ""
    return f"{case}{done}wall {j.elapsed_s:.0f} s; ETA {_eta(j)}"


class PastCard:
    """A past run folder's card (a job of an earlier server, or a ``quiltroll run``): its label,
    name, kind, final state, and show results; no cancel (nothing of it runs here)."""

    def __init__(self, info: runs.RunInfo, on_show):
        with ui.card().classes("w-full").props(f"data-testid=past-{info.name}") as self.card:
            with ui.row().classes("items-center gap-4 w-full"):
                ui.label(f"{info.label}: {info.name}").classes("text-bold").props("data-testid=past-title")
                ui.label(jobs.KINDS.get(info.kind, info.kind)).props("data-testid=past-kind")
                ui.label(past_state(info)).props("data-testid=job-state")
                ui.space()
                if info.kind != "incomplete":
                    ui.button("show results", on_click=lambda: on_show(info.name)).props("data-testid=job-show")


def past_state(info: runs.RunInfo) -> str:
    """A past folder's final state as a job's card says it (``finished (stopped: duration)``);
    a stop reason alone (a ``quiltroll run`` folder) as ``stopped: ...``."""
    if info.status in ("queued", "running", "stopping"):  # its server stopped before the job ended
        return f"never ended (its server stopped while it was {STATUS_WORDS[info.status].rstrip('.')})"
    if info.status in STATUS_WORDS:
        return state_words(info.status, info.message)
    return f"stopped: {info.status}" if info.status else "no state recorded"


def one_job_a_press(button, handler) -> None:
    """Run ``handler()`` once a press of ``button``: the browser disables the button the moment it
    is clicked, so a double click sends one event, and the server enables it again once the handler
    is done (issue 40: a double click queued two identical jobs)."""
    def pressed() -> None:
        try:
            handler()
        finally:
            ui.run_javascript(f"const b = getElement({button.id}); if (b) b.$el.disabled = false;")
    button.on("click", lambda _: pressed(), js_handler="(e) => { e.currentTarget.disabled = true; emit(); }")
