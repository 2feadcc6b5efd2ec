"""Progress bars for long work (integration, optimisation, enumeration, exports): a thin layer over tqdm.

``Progress(total, label, enabled=None)`` is a context manager with ``update(n, status=...)``; the status
text (e.g. the best objective) is shown after the bar. The bar writes to stderr; with ``enabled=None`` it
is drawn only when that stream is a terminal (so tests, pipes and CI logs stay clean), ``True`` forces it
(a command's ``--progress``), ``False`` turns it off (``--no-progress``). The counters ``done``, ``total``
and ``status`` are kept whether or not a bar is drawn.

>>> with Progress(3, "demo", enabled=False) as bar:
...     for _ in range(3):
...         bar.update(1, status="ok")
>>> bar.done, bar.status
(3, 'ok')
"""

import sys


class Progress:
    """Progress over ``total`` units of work, with an optional status text; drawn by :class:`tqdm.tqdm`."""

    def __init__(self, total, label="", enabled=None, stream=None, min_interval=0.2):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.enabled = bool(enabled)
        self.done = 0
        self.status = ""
        self._bar = None
        if self.enabled:
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, desc=label or None, file=self.stream, mininterval=min_interval,
                             dynamic_ncols=True, leave=True)

    def update(self, n=1, status=None):
        """Advance by ``n`` units (clipped at ``total``); ``status`` replaces the text after the bar."""
        n = max(min(int(n), self.total - self.done), 0)
        self.done += n
        if status is not None:
            self.status = str(status)
        if self._bar is not None:
            if status is not None:
                self._bar.set_postfix_str(self.status, refresh=False)
            self._bar.update(n)

    def write(self, text):
        """Print one line on the bar's stream, above the bar when one is drawn (``tqdm.write``)."""
        if self._bar is not None:
            self._bar.write(str(text), file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def close(self):
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
