"""Progress on stderr for long runs (rich), silent when stderr is not a
terminal or ``--no-progress`` is given, so piped output stays clean."""

from __future__ import annotations

import sys
import time


class Progress:
    """``update(task, done, total)`` from the checks and engines."""

    def __init__(self, enabled: bool | None = None, min_seconds: float = 0.5):
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.start = time.monotonic()
        self.min_seconds = min_seconds
        self._bar = None
        self._tasks: dict[str, int] = {}

    def __call__(self, task: str, done: int, total: int) -> None:
        if not self.enabled or time.monotonic() - self.start < self.min_seconds:
            return
        if self._bar is None:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress as Bar, TextColumn, \
                TimeElapsedColumn
            self._bar = Bar(TextColumn("{task.description:<24}"), BarColumn(), MofNCompleteColumn(),
                            TimeElapsedColumn(), transient=True, console=_console())
            self._bar.start()
        if task not in self._tasks:
            self._tasks[task] = self._bar.add_task(task, total=total)
        self._bar.update(self._tasks[task], completed=done, total=total)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None


def _console():
    from rich.console import Console
    return Console(file=sys.stderr)
