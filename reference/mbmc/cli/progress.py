"""Progress on stderr for long work: a self-rewriting line on a terminal,
an occasional plain line (every few seconds) in a log."""

from __future__ import annotations

import sys
import time

LOG_INTERVAL_S = 5.0
TTY_INTERVAL_S = 0.5


class Progress:
    def __init__(self, label: str, total: int | None = None, *, enabled: bool = True):
        self.label = label
        self.total = total
        self.start = time.monotonic()
        self.last = self.start
        self.enabled = enabled
        self.tty = sys.stderr.isatty()

    def update(self, done: int, note: str = "") -> None:
        now = time.monotonic()
        if not self.enabled or now - self.last < (TTY_INTERVAL_S if self.tty else LOG_INTERVAL_S):
            return
        self.last = now
        frac = f"{done}/{self.total}" if self.total else str(done)
        line = f"{self.label}: {frac} {note}".rstrip()
        if self.tty:
            print(f"\r\033[K{line}", end="", file=sys.stderr, flush=True)
        else:
            print(line, file=sys.stderr, flush=True)

    def done(self, note: str = "") -> None:
        elapsed = time.monotonic() - self.start
        if self.enabled and (self.tty or elapsed >= LOG_INTERVAL_S):
            prefix = "\r\033[K" if self.tty else ""
            print(f"{prefix}{self.label}: done in {elapsed:.1f} s {note}".rstrip(), file=sys.stderr)
