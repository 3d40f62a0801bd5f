"""Progress lines on stderr for long work (silent when stderr is not a TTY
unless forced, so logs stay readable)."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, label: str, total: int | None = None, *, enabled: bool | None = None):
        self.label = label
        self.total = total
        self.start = time.monotonic()
        self.last = 0.0
        self.enabled = sys.stderr.isatty() if enabled is None else enabled

    def update(self, done: int, note: str = "") -> None:
        now = time.monotonic()
        if not self.enabled or now - self.last < 0.5:
            return
        self.last = now
        frac = f"{done}/{self.total}" if self.total else str(done)
        print(f"\r{self.label}: {frac} {note}".rstrip(), end="", file=sys.stderr, flush=True)

    def done(self, note: str = "") -> None:
        if self.enabled:
            elapsed = time.monotonic() - self.start
            print(f"\r{self.label}: done in {elapsed:.1f} s {note}".rstrip(), file=sys.stderr)
