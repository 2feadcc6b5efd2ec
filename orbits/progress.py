"""A dependency-free progress bar for long work (integration, optimisation, enumeration).

Writes to stderr, only when stderr is a terminal or when forced; silent in tests and pipes
unless ``enabled=True``.

>>> with Progress(3, "demo", enabled=False) as bar:
...     for _ in range(3):
...         bar.update(1)
"""

import sys
import time


class Progress:
    """Progress over ``total`` units of work, with an optional status text (e.g. the best objective)."""

    def __init__(self, total, label="", enabled=None, stream=None, min_interval=0.2):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.enabled = bool(enabled)
        self.done = 0
        self.status = ""
        self.min_interval = min_interval
        self._start = time.perf_counter()
        self._last = 0.0

    def update(self, n=1, status=None):
        self.done = min(self.done + n, self.total)
        if status is not None:
            self.status = status
        now = time.perf_counter()
        if self.enabled and (now - self._last >= self.min_interval or self.done == self.total):
            self._last = now
            self._draw(now)

    def _draw(self, now):
        frac = self.done / self.total
        width = 30
        filled = int(round(width * frac))
        elapsed = now - self._start
        eta = elapsed / frac - elapsed if frac > 0 else float("nan")
        bar = "#" * filled + "-" * (width - filled)
        text = f"\r{self.label} [{bar}] {100 * frac:5.1f}% {elapsed:6.1f}s eta {eta:6.1f}s {self.status}"
        self.stream.write(text[:160])
        self.stream.flush()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
        return False
