"""Checkpoints: a run's whole state saved atomically, to resume it bit for bit.

A checkpoint is the pickled :class:`quiltroll.engine.Run`: MuJoCo's model (the sleepers change
some of its fields) and data (the full state, solver warm start included), the sleepers, the
synchronisation controller's integral, the drive programme, the energy ledger, the accumulators
and every record so far. It is written to a temporary name and renamed, so a killed run leaves the
previous checkpoint whole. Pickles are tied to the versions that wrote them: a checkpoint records
them and :func:`load` refuses one from other versions.
"""

from __future__ import annotations

import pickle
from pathlib import Path

from quiltroll import atomic
from quiltroll.errors import ScenarioError
from quiltroll.provenance import versions

NAME = "checkpoint.pkl"


class Checkpointer:
    """Saves the run into ``out_dir/checkpoint.pkl`` every ``every_s`` simulated seconds (at the
    first record at or after each multiple) and when it ends by its duration or an interrupt
    (it can go on from there); a run that is wound, released or diverged keeps its last one.
    A run that ends between two record intervals is saved before its last record, so that the
    resumed run records at the same steps as one that never stopped."""

    def __init__(self, out_dir: str | Path, every_s: float):
        self.path = Path(out_dir) / NAME
        self.every_s = every_s
        self.next_s = every_s
        self.saved_at_s: float | None = None
        self._off_grid = False

    def offer(self, run) -> None:
        t = run.st.d.time
        if t >= self.next_s - 1e-9:
            self.save(run)
            self.next_s = (int(t / self.every_s + 1e-9) + 1) * self.every_s

    def final(self, run) -> None:
        if not run.finished and not self._off_grid:
            self.save(run)

    def save(self, run, off_grid: bool = False) -> None:
        """Write the checkpoint now (``off_grid``: the state before the run's last, off-grid
        record, which :meth:`final` then keeps)."""
        self._off_grid = off_grid
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with atomic.replacing(self.path) as tmp, open(tmp, "wb") as f:
            pickle.dump({"versions": versions(), "run": run, "every_s": self.every_s}, f,
                        protocol=pickle.HIGHEST_PROTOCOL)
        self.saved_at_s = float(run.st.d.time)


def load(run_dir: str | Path):
    """The :class:`quiltroll.engine.Run` saved in ``run_dir`` and its checkpoint interval [s]; ScenarioError if there is none or it
    was written by other versions of quiltroll or its dependencies."""
    path = Path(run_dir) / NAME
    if not path.is_file():
        raise ScenarioError("--resume", f"no {NAME} in {run_dir} (run with --checkpoint-every S to write one)")
    try:
        with open(path, "rb") as f:
            saved = pickle.load(f)
    except Exception as exc:  # a truncated or foreign file: say so, on one line
        raise ScenarioError("--resume", f"{path} is not a readable checkpoint ({type(exc).__name__})") from None
    if saved.get("versions") != versions():
        raise ScenarioError("--resume", f"{path} was written with {saved.get('versions')}; running {versions()}")
    return saved["run"], saved["every_s"]
