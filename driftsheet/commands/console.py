"""What the commands print besides their words: the progress bar on a terminal, and JSON
(NaN and numpy scalars made plain)."""
from __future__ import annotations

import math
import sys
import time
from typing import Callable

from ..progress import Throttle

#: Runs shorter than this (s) show no progress bar.
PROGRESS_DELAY_S = 1.0


class Progress:
    """A progress bar on stderr when stderr is a terminal (never into a log or a pipe),
    shown once the passes have run for ``delay_s`` (1 s), then redrawn in place at most five
    times a second. ``clock`` is injectable for tests."""

    def __init__(self, enabled: bool, stream=None, delay_s: float | None = None,
                 clock: Callable[[], float] = time.monotonic, unit: str = "passes"):
        self.enabled, self._stream, self.unit = enabled, stream, unit
        self.throttle = Throttle(PROGRESS_DELAY_S if delay_s is None else delay_s, 0.2, clock)
        self.shown = False

    @property
    def stream(self):
        return self._stream or sys.stderr

    @property
    def terminal(self) -> bool:
        """Is the stream a terminal? A file, a pipe or a captured stream is not."""
        try:
            return bool(self.stream.isatty())
        except (AttributeError, ValueError, OSError):   # no isatty, or a closed stream
            return False

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or not self.terminal or not self.throttle.due(done, total):
            return
        frac = done / total
        bar = "#" * int(30 * frac)
        self.stream.write(f"\r{self.unit} [{bar:<30}] {frac:4.0%}  {done:,}/{total:,}")
        self.stream.flush()
        self.shown = True

    def finish(self) -> None:
        if self.shown:
            self.stream.write("\n")


def jsonable(x):
    """``x`` as JSON can hold it: a non-finite float as null, a numpy scalar as a Python one."""
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if hasattr(x, "item"):   # a numpy scalar: as a Python one, a non-finite one as null too
        return jsonable(x.item())
    return x
