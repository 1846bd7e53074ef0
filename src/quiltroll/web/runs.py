"""The run folders under ``--runs``: list them, read one, zip one (no UI here).

A folder is listed when it is a run of ``quiltroll run`` (``summary.json`` and
``timeseries.csv``), a study (``table2.csv`` or ``convergence.csv``) or a sizing
(``sizing.json``), whether the web app or the command line wrote it, so past runs are there
after a restart. Folders are named by :func:`quiltroll.web.safety.run_folder` only.
"""

from __future__ import annotations

import io
import json
import os
import queue
import sys
import threading
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from quiltroll.errors import ScenarioError, one_line
from quiltroll.web import jobs, labels, safety

MAX_ZIP_BYTES = 512 * 1024 * 1024
"""Largest run folder zipped for a download (a 1:5 run with its states is a few MB)."""


@dataclass(frozen=True)
class RunInfo:
    """A run folder as the listing gives it."""

    name: str
    kind: str  # run, table2, convergence, size, or "incomplete"
    label: str
    """The job's label (web.json), else one from the folder's scenario (:func:`labels.folder_label`)."""
    status: str
    """The job's final state (web.json: done, cancelled, failed...), else a run's stop reason."""
    mtime: float
    message: str = ""
    """What web.json says of how it ended (``stopped: duration``), if anything."""
    when: float = 0.0
    """When it was started: web.json's ``submitted``, else the folder's modification time [s since the epoch]."""


def kind_of(folder: Path) -> str:
    if (folder / "sizing.json").exists():
        return "size"
    if (folder / "table2.csv").exists():
        return "table2"
    if (folder / "convergence.csv").exists():
        return "convergence"
    if (folder / "summary.json").exists() and (folder / "timeseries.csv").exists():
        return "run"
    return "incomplete"


def meta(folder: Path) -> dict:
    path = safety.inside(folder, jobs.META)
    try:
        return json.loads(path.read_text()) if path is not None else {}
    except (OSError, ValueError):
        return {}


def listing(runs_dir: str | Path) -> list[RunInfo]:
    """Run folders directly under ``runs_dir``, newest first (by :attr:`RunInfo.when`; incomplete
    ones too: a job still running or stopped before it wrote anything)."""
    root = Path(runs_dir)
    out = []
    if not root.is_dir():
        return out
    for p in root.iterdir():
        if not p.is_dir() or not safety.RUN_NAME.match(p.name) or p.is_symlink():
            continue
        m = meta(p)
        kind = kind_of(p)
        status = m.get("status", "")
        if kind == "run" and not status:
            try:
                status = summary(p).get("stop_reason", "")
            except ScenarioError:  # a summary that links out of the folder: listed, never read
                status = "unreadable"
        mtime = p.stat().st_mtime
        when = m.get("submitted")
        out.append(RunInfo(p.name, kind, m.get("label") or labels.folder_label(p), status, mtime,
                           str(m.get("message", "")), float(when) if isinstance(when, (int, float)) else mtime))
    return sorted(out, key=lambda r: (r.when, r.name), reverse=True)


def picker_text(info: RunInfo) -> str:
    """A folder as the Results tab's run picker offers it: label, kind and state, folder name."""
    return f"{info.label} ({info.kind}{', ' + info.status if info.status else ''}) · {info.name}"


def overlay_text(info: RunInfo) -> str:
    """A run as the overlay picker offers it: label and the folder's short tag."""
    return f"{info.label} · {labels.short_tag(info.name)}"


def summary(folder: Path) -> dict:
    return json.loads(safety.must_be_inside(folder, "summary.json").read_text())


def timeseries(folder: Path) -> pd.DataFrame:
    return pd.read_csv(safety.must_be_inside(folder, "timeseries.csv"))


def theory_path(folder: Path) -> dict | None:
    """The theory on the ideal roll path (Eq. 13) for the run's resolved scenario."""
    from quiltroll import scenario_io, theory

    path = safety.inside(folder, "scenario.toml")
    if path is None:
        return None
    try:
        sc = scenario_io.load(path)
    except Exception:  # noqa: BLE001 -- a folder from another version: the plot goes without it
        return None
    return theory.theory_curve(sc)


def pictures(folder: Path) -> list[Path]:
    """The run's side view and snapshots (PNG), as ``quiltroll run`` wrote them."""
    pics = [folder / "sideview.png"] if (folder / "sideview.png").exists() else []
    snaps = folder / "snapshots"
    if snaps.is_dir() and not snaps.is_symlink():
        pics += sorted(snaps.glob("*.png"))
    return pics  # each read through safety.inside (results._png): a link out is named, not read


ZIP_CHUNK_BYTES = 1024 * 1024
"""Size of the pieces a zip download is sent in [bytes]."""

ZIP_QUEUE_CHUNKS = 8
"""How many pieces of a zip may wait for a slow client (memory held per download: 8 MB)."""


def zip_members(folder: Path) -> list[tuple[Path, str]]:
    """The files of run folder ``folder`` a zip of it holds, each with its name in the zip
    (``FOLDER/relative/path``): plain files only, no links (nor what they lead to), none named
    ``.*``, each resolved inside the resolved folder. Raises ScenarioError past
    :data:`MAX_ZIP_BYTES`."""
    root = folder.resolve()
    members, total = [], 0
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        here = Path(dirpath)
        dirnames[:] = sorted(d for d in dirnames if not (here / d).is_symlink())
        for f in sorted(filenames):
            p = here / f
            if f.startswith(".") or p.is_symlink() or not p.is_file() or not p.resolve().is_relative_to(root):
                continue
            members.append((p, f"{root.name}/{p.relative_to(root).as_posix()}"))
            total += p.stat().st_size
    if total > MAX_ZIP_BYTES:
        raise ScenarioError("run", f"is {total // 2**20} MB; the download is limited to "
                                   f"{MAX_ZIP_BYTES // 2**20} MB")
    return sorted(members, key=lambda m: m[1])


class _Pipe(io.RawIOBase):
    """A write-only, unseekable file whose bytes go out in pieces of :data:`ZIP_CHUNK_BYTES` onto
    ``chunks`` (zipfile then writes each member's sizes after its data, as to a socket);
    ``cancelled`` set stops the writer at its next piece."""

    def __init__(self, chunks: queue.Queue, cancelled: threading.Event):
        self.chunks, self.cancelled, self.buf = chunks, cancelled, bytearray()

    def writable(self) -> bool:
        return True

    def write(self, b) -> int:
        self.buf += b
        while len(self.buf) >= ZIP_CHUNK_BYTES:
            self._put(bytes(self.buf[:ZIP_CHUNK_BYTES]))
            del self.buf[:ZIP_CHUNK_BYTES]
        return len(b)

    def _put(self, item) -> None:
        while True:
            if self.cancelled.is_set():
                raise _Cancelled
            try:
                self.chunks.put(item, timeout=0.5)
                return
            except queue.Full:
                continue

    def finish(self) -> None:
        if self.buf:
            self._put(bytes(self.buf))
        self._put(None)


class _Cancelled(Exception):
    """The download's client went away: the zip's writer stops."""


def zip_stream(members: list[tuple[Path, str]]) -> Iterator[bytes]:
    """The zip of ``members`` (:func:`zip_members`) in pieces, written by a thread of its own while
    they are read (a 200 MB folder is never whole in memory, and the server's event loop is not
    held up: Starlette reads a plain iterator in its thread pool). A file that cannot be read
    ends the zip early, with one line on the server's log."""
    chunks: queue.Queue = queue.Queue(maxsize=ZIP_QUEUE_CHUNKS)
    cancelled = threading.Event()

    def write() -> None:
        pipe = _Pipe(chunks, cancelled)
        try:
            with zipfile.ZipFile(pipe, "w", zipfile.ZIP_DEFLATED) as zf:
                for path, arcname in members:
                    zf.write(path, arcname)
            pipe.finish()
        except _Cancelled:
            pass
        except Exception as exc:  # noqa: BLE001 -- a file gone or unreadable: one line, the zip cut short
            try:
                pipe._put(exc)
            except _Cancelled:
                pass

    writer = threading.Thread(target=write, name="quiltroll zip", daemon=True)
    writer.start()
    try:
        while (item := chunks.get()) is not None:
            if isinstance(item, Exception):
                print(f"quiltroll serve: zip of {members[0][1].split('/')[0]} cut short: "  # members: not empty
                      f"{one_line(f'{type(item).__name__}: {item}')[:300]}", file=sys.stderr, flush=True)
                return
            yield item
    finally:
        cancelled.set()  # a client gone: the writer stops at its next piece (not waited for here, where
        # a closed download's iterator may be collected: in the event loop's thread)


def zip_bytes(folder: Path) -> bytes:
    """The whole run folder as a zip (as :func:`zip_members` chooses its files), in memory: for
    small folders and tests; the web app streams it (:func:`zip_stream`)."""
    return b"".join(zip_stream(zip_members(folder)))
