"""A small progress line on stderr for long operations (replay, repair, analysis).

Written here rather than taken from a library: it is a dozen lines and the project pins few
dependencies; it stays silent when stderr is not a terminal unless asked.
"""
from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, label: str, total: int, enabled: bool = True, period_s: float = 0.5) -> None:
        self.label, self.total, self.period_s = label, max(int(total), 0), period_s
        self.enabled = enabled
        self._t0 = self._last = time.monotonic()

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.period_s:
            return
        self._last = now
        pct = 100.0 * done / self.total if self.total else 0.0
        end = "\r" if sys.stderr.isatty() else "\n"
        print(f"[{self.label}] {done}/{self.total} ({pct:5.1f} %) {now - self._t0:6.1f} s",
              end=end, file=sys.stderr, flush=True)

    def finish(self, done: int) -> None:
        if self.enabled:
            print(f"[{self.label}] {done}/{self.total} done in {time.monotonic() - self._t0:.1f} s",
                  file=sys.stderr, flush=True)
