"""What the web app accepts from a browser, checked in one place (no UI here).

Nothing from the browser names a server path: a run is named by the folder name the server gave
it, and :func:`run_folder` confines that name to the ``--runs`` folder. Uploads are size-limited
and parsed here into values, each error a one-line :class:`~quiltroll.errors.ScenarioError`
naming the field, as the CLI's errors do: nesting, encodings (a byte-order mark accepted), NUL
bytes, non-finite points. A file is served only if its resolved path stays in its run folder
(:func:`file_in`). ``quiltroll serve`` checks here that it can listen (:func:`check_listen`) and
warns of a host beyond this machine (:func:`host_warning`).
"""

from __future__ import annotations

import errno
import ipaddress
import re
import socket
from pathlib import Path

from quiltroll import scenario_io
from quiltroll.errors import ScenarioError, one_line

MAX_TOML_BYTES = 64 * 1024
"""Largest scenario TOML accepted (the paper preset with its comments is about 8 kB)."""

MAX_CSV_BYTES = 1024 * 1024
"""Largest roof profile CSV accepted (1 MB: some 40 000 points ``y_m,z_m``)."""

MAX_UPLOAD_REQUEST_BYTES = MAX_CSV_BYTES + 64 * 1024
"""Largest upload request the server reads at all (the largest file plus the multipart framing):
the browser's own limit is the uploader's, this one holds for any client."""

RUN_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")
"""A run folder's name: letters, digits, ``.``, ``_``, ``-``; no separator, not ``..``."""


def run_folder(runs_dir: str | Path, name: str) -> Path:
    """The folder of run ``name`` directly under ``runs_dir`` (it need not exist yet); a name that
    is not a plain folder name, or that leaves ``runs_dir`` through a link, raises ScenarioError."""
    if not isinstance(name, str) or not RUN_NAME.match(name) or name in (".", ".."):
        raise ScenarioError("run", f"must be a run folder's name (letters, digits, '.', '_', '-'); got "
                                   f"{one_line(repr(name))[:80]}")
    root = Path(runs_dir).resolve()
    path = (root / name).resolve()
    if path.parent != root:
        raise ScenarioError("run", f"must be a folder directly under the runs folder; got {name!r}")
    return path


def file_in(folder: Path, name: str) -> Path | None:
    """The file ``name`` directly in run folder ``folder`` (from :func:`run_folder`), resolved, if
    it is a plain file whose resolved path stays inside the resolved folder; else None (a link to
    ``/etc/passwd`` named like a picture is not served)."""
    if not isinstance(name, str) or not RUN_NAME.match(name):
        return None
    return inside(folder, name)


def inside(folder: Path, rel: str | Path) -> Path | None:
    """The file at ``rel`` (relative, no ``..``) under run folder ``folder``, resolved, if it is a
    plain file whose resolved path stays inside the resolved folder; else None. The one rule of
    every file the web app reads from a run folder: ``/media`` and the Results page (the zip of
    ``/download`` skips every link)."""
    rel = Path(rel)
    if rel.is_absolute() or ".." in rel.parts or not rel.parts:
        return None
    root = Path(folder).resolve()
    path = (root / rel).resolve()
    if not path.is_relative_to(root) or not path.is_file():
        return None
    return path


def must_be_inside(folder: Path, rel: str | Path) -> Path:
    """:func:`inside`, or a ScenarioError naming the file that links out of the run folder (or is
    missing)."""
    path = inside(folder, rel)
    if path is None:
        raise ScenarioError("run", f"{Path(folder).name}/{rel} is not a file inside the run folder (a link out of "
                                   "it is never read)")
    return path


def host_warning(host: str, runs_dir: str | Path) -> str | None:
    """The one-line warning ``quiltroll serve --host HOST`` prints when HOST is not this machine
    only (None for ``localhost`` or a loopback address): the app has no login."""
    if host == "localhost":
        return None
    try:
        if ipaddress.ip_address(host).is_loopback:
            return None
    except ValueError:
        pass  # a name: it may be any interface's
    return (f"quiltroll serve: warning: --host {host} is not this machine only: anyone who can reach it on the "
            f"network can run jobs and read every run in {runs_dir} (there is no login); use --host 127.0.0.1 "
            f"to keep it to this machine")


def check_listen(host: str, port: int) -> None:
    """Raise a one-line ScenarioError (``serve --port`` or ``serve --host``) unless a server can
    listen on ``host:port`` now: a port in use ended ``quiltroll serve`` with a socket traceback,
    after it had said it was ready. The port is bound (with ``SO_REUSEADDR``, as uvicorn binds it,
    so a closing connection does not count) and released at once."""
    try:
        family, kind, proto, _, addr = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM,
                                                          flags=socket.AI_PASSIVE)[0]
    except (socket.gaierror, UnicodeError) as exc:
        raise ScenarioError("serve --host", f"must be an address or name of this machine; cannot use "
                                            f"{one_line(host)[:80]!r} ({exc})") from None
    with socket.socket(family, kind, proto) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise ScenarioError("serve --port", f"{port} is already in use on {host}; choose another "
                                                    f"(--port)") from None
            if exc.errno == errno.EACCES:
                raise ScenarioError("serve --port", f"{port} may not be used here (ports below 1024 need "
                                                    f"root); choose one in [1024, 65535]") from None
            raise ScenarioError("serve --host", f"cannot listen on {host}:{port} ({exc.strerror})") from None


def upload_request_refusal(method: str, path: str, content_length: str | None) -> str | None:
    """Why an HTTP request that uploads a file is refused before it is read (None: let it in):
    one without a length, or longer than :data:`MAX_UPLOAD_REQUEST_BYTES`."""
    if method != "POST" or "/upload/" not in path:
        return None
    if content_length is None or not content_length.isdigit():
        return "upload: needs a Content-Length"
    if int(content_length) > MAX_UPLOAD_REQUEST_BYTES:
        return (f"upload: must be at most {MAX_UPLOAD_REQUEST_BYTES // 1024} kB; "
                f"got {int(content_length) // 1024} kB")
    return None


def refusal_words(what: str, reasons: list[str], suffix: str, limit: int) -> str:
    """One line for a file the browser refused for ``what``: by its kind (Quasar's ``accept``:
    not a ``suffix`` file) or by its size (``max-file-size``: over ``limit`` bytes), as the
    browser said; both where it said neither."""
    kind, size = f"must be a {suffix} file", f"must be at most {limit // 1024} kB"
    said = [kind] if "accept" in reasons else []
    said += [size] if "max-file-size" in reasons else []
    return f"{what}: {' and '.join(said or [kind, size])}"


def check_length(n: int, limit: int, what: str) -> None:
    """An upload of ``n`` bytes must be at most ``limit`` bytes and not empty."""
    if n == 0:
        raise ScenarioError(what, "is empty")
    if n > limit:
        raise ScenarioError(what, f"must be at most {limit // 1024} kB; got {n // 1024} kB")


def check_size(data: bytes, limit: int, what: str) -> bytes:
    """``data`` if it is at most ``limit`` bytes and not empty."""
    if not isinstance(data, (bytes, bytearray)):
        raise ScenarioError(what, "must be an uploaded file")
    check_length(len(data), limit, what)
    return bytes(data)




UTF8_BOM = b"\xef\xbb\xbf"
def read_toml_upload(data: bytes, what: str = "scenario upload") -> tuple[dict, dict]:
    """The tables of an uploaded scenario TOML (size-limited, text as :func:`quiltroll.scenario_io.decode` takes it,
    well-formed, nested at most :data:`quiltroll.scenario_io.MAX_TOML_DEPTH` deep) and, apart, its ``[conditions.NAME]``
    tables for a sizing (each checked as ``quiltroll size`` checks it). A
    ``greenhouse.profile_csv`` is dropped: it would name a file on the server (the roof CSV is
    uploaded on its own)."""
    user, conds, _ = scenario_io.parse(check_size(data, MAX_TOML_BYTES, what), what)
    gh = user.get("greenhouse")
    if isinstance(gh, dict):
        gh.pop("profile_csv", None)
    return user, conds


def read_csv_upload(data: bytes, folder: str | Path, name: str) -> Path:
    """Check an uploaded roof profile (size, text as :func:`quiltroll.scenario_io.decode` takes it, columns
    ``y_m,z_m``, a roof rising and convex: the checks of ``quiltroll run``) and write it, as UTF-8,
    as ``folder/name``; its path. The messages name
    the upload, not where the server keeps it."""
    from quiltroll import geometry

    what = "greenhouse.profile_csv"
    text = scenario_io.decode(check_size(data, MAX_CSV_BYTES, what), what)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / f".{name}.upload"
    tmp.write_text(text, encoding="utf-8", newline="")  # as UTF-8 whatever it came as: the CLI reads it
    try:
        geometry.points_profile(geometry.read_points_csv(tmp), 0.0)
    except ScenarioError as exc:
        tmp.unlink()
        raise ScenarioError(what, exc.allowed.replace(str(tmp), "the uploaded CSV")) from None
    path = folder / name
    tmp.replace(path)
    return path


def parse_duration(text: str) -> float | None:
    """The run panel's simulated duration [s]: blank for the scenario's (until wound), else a
    number the scenario's own ``numerics.duration_s`` allows (its range, checked by
    :func:`quiltroll.scenario.check_field`, as a TOML's value and ``quiltroll run --duration`` are);
    the error names ``--duration`` as the CLI's does, with the same words."""
    from quiltroll import scenario

    t = (text or "").strip()
    if not t:
        return None
    try:
        v = float(t)
    except ValueError:
        raise ScenarioError("--duration", f"must be a number; got {t!r}") from None
    try:
        return float(scenario.check_field("numerics", "duration_s", v))
    except ScenarioError as exc:
        raise ScenarioError("--duration", exc.allowed) from None


def parse_rows(text: str) -> tuple[int, ...]:
    """The convergence study's rows per column, comma-separated: each an integer that
    ``quilt.rows`` allows (its range, by :func:`quiltroll.scenario.check_field`); the error names
    ``--rows``."""
    from quiltroll import scenario

    parts = [p.strip() for p in (text or "").split(",")]
    try:
        vals = tuple(int(p) for p in parts)
    except ValueError:
        raise ScenarioError("--rows", f"must be comma-separated integers; got {text!r}") from None
    for v in vals:
        try:
            scenario.check_field("quilt", "rows", v)
        except ScenarioError as exc:
            raise ScenarioError("--rows", f"each {exc.allowed}") from None
    return vals


def message(exc: BaseException) -> str:
    """A one-line message for any error met serving a request: the field and allowed values of a
    ScenarioError, else the exception's type and text (never a traceback)."""
    if isinstance(exc, ScenarioError):
        return str(exc)
    return one_line(f"{type(exc).__name__}: {exc}")[:300]
