"""Progress on stderr for long work: a self-rewriting line on a terminal,
an occasional plain line (every few seconds) in a log."""

from __future__ import annotations

import contextlib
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


class Stages:
    """Named steps of a command whose inner loops report nothing (encode):
    each step's name when it starts and, if it took long, its time. On a
    terminal every step shows; in a log only once the command has run for
    LOG_INTERVAL_S, so quick runs stay silent."""

    def __init__(self, label: str, *, enabled: bool = True):
        self.label = label
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.start = time.monotonic()

    @contextlib.contextmanager
    def step(self, name: str):
        began = time.monotonic()
        if self.enabled and (self.tty or began - self.start >= LOG_INTERVAL_S):
            self._print(f"{self.label}: {name} ...")
        yield
        took = time.monotonic() - began
        if self.enabled and took >= LOG_INTERVAL_S:
            self._print(f"{self.label}: {name} took {took:.1f} s")

    def done(self) -> None:
        elapsed = time.monotonic() - self.start
        if self.enabled and self.tty:
            print("\r\033[K", end="", file=sys.stderr, flush=True)
        elif self.enabled and elapsed >= LOG_INTERVAL_S:
            print(f"{self.label}: done in {elapsed:.1f} s", file=sys.stderr, flush=True)

    def _print(self, line: str) -> None:
        if self.tty:
            print(f"\r\033[K{line}", end="", file=sys.stderr, flush=True)
        else:
            print(line, file=sys.stderr, flush=True)
