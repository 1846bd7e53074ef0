"""Files written whole or not at all: to a temporary name in the same folder, then renamed.

A run that is killed while writing leaves the previous file (or none), never half of one. A run
folder is complete when it has ``summary.json``, which is written last (:func:`begin` removes a
previous one first).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """A temporary path to write ``path``'s content to; flushed to the disk (fsync) and renamed
    onto ``path`` if the block ends without an exception, removed otherwise. The suffix is kept
    (libraries choose formats by it)."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        yield tmp
        with open(tmp, "rb") as f:  # on the disk before the rename: a crash leaves old or new, whole
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path: str | Path, text: str) -> Path:
    with replacing(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def begin(folder: str | Path) -> Path:
    """Create ``folder`` for a run's outputs and remove a previous ``summary.json`` from it, so
    the folder reads as incomplete until the new summary is written."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").unlink(missing_ok=True)
    return out
