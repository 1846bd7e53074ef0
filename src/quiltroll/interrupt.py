"""Stop a run at the next step boundary on SIGINT (Ctrl-C) or SIGTERM, keeping what it has.

:class:`StopRequest` is a context manager that, in the main thread, replaces the handlers of both
signals with one that only records the signal; the engine polls :attr:`StopRequest.requested`
at every record and stops with ``stop_reason = "interrupted"``. A second signal while the results
are written is recorded too, so writing is never cut short. The old handlers come back on exit.
"""

from __future__ import annotations

import signal
import threading

EXIT_CODES = {signal.SIGINT: 130, signal.SIGTERM: 143}
"""The shell's exit code for a process ended by each signal (128 + the signal number)."""


class StopRequest:
    """Records SIGINT / SIGTERM instead of dying; ``requested`` is the first signal (or None)."""

    def __init__(self):
        self.requested: signal.Signals | None = None
        self._old: dict[int, object] = {}

    def __call__(self) -> bool:
        """True once a stop was requested (the engine's ``should_stop``)."""
        return self.requested is not None

    def _handle(self, signum, frame) -> None:
        if self.requested is None:
            self.requested = signal.Signals(signum)

    def __enter__(self) -> "StopRequest":
        if threading.current_thread() is threading.main_thread():
            for sig in EXIT_CODES:
                self._old[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old.clear()

    @property
    def exit_code(self) -> int:
        """130 after SIGINT, 143 after SIGTERM, 0 if none came."""
        return EXIT_CODES.get(self.requested, 0) if self.requested is not None else 0
