"""Running an untrusted decoder: a time limit, bounded captured output, and
nothing left running afterwards.

The decoder runs in a session (and process group) of its own, so on a
timeout, and once it has exited, the whole group is killed: children it
started cannot outlive the case. Its stdout and stderr are read as they
arrive; only the first and last ``keep`` bytes of each are kept, so a
decoder printing gigabytes costs no memory. Bytes are decoded as UTF-8
with replacement characters: whatever a decoder prints, the checker can
show it.
"""

from __future__ import annotations

import os
import selectors
import signal
import subprocess
import time
from dataclasses import dataclass

KEEP_BYTES = 64 * 1024
CHUNK_BYTES = 64 * 1024
# After the decoder exits, how long its pipes may stay open (held by a
# child that left its process group) before the checker stops reading.
DRAIN_SECONDS = 2.0


class BoundedBuffer:
    """The first and last ``keep`` bytes written, and how many were dropped."""

    def __init__(self, keep: int = KEEP_BYTES):
        self.keep = keep
        self.head = bytearray()
        self.tail = bytearray()
        self.total = 0

    def write(self, data: bytes) -> None:
        self.total += len(data)
        room = self.keep - len(self.head)
        if room > 0:
            self.head += data[:room]
            data = data[room:]
        if data:
            self.tail += data
            del self.tail[:-self.keep]

    @property
    def dropped(self) -> int:
        return self.total - len(self.head) - len(self.tail)

    def text(self) -> str:
        middle = f"\n[... {self.dropped} bytes not kept ...]\n".encode() if self.dropped else b""
        return bytes(self.head + middle + self.tail).decode("utf-8", errors="replace")


@dataclass
class Finished:
    returncode: int | None   # None: killed at the time limit
    stdout: str
    stderr: str
    timed_out: bool


def run_bounded(argv: list[str], timeout: float, keep: int = KEEP_BYTES) -> Finished:
    """Run ``argv`` with stdin closed; raises OSError when it cannot start."""
    proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True)
    out, err = BoundedBuffer(keep), BoundedBuffer(keep)
    try:
        timed_out = not _pump(proc, {proc.stdout: out, proc.stderr: err}, time.monotonic() + timeout)
    finally:
        _kill_group(proc.pid)
        proc.wait()
        proc.stdout.close()
        proc.stderr.close()
    return Finished(None if timed_out else proc.returncode, out.text(), err.text(), timed_out)


def _pump(proc: subprocess.Popen, sinks: dict, deadline: float) -> bool:
    """Copy the pipes into their buffers until the process has exited and the
    pipes are closed; False if the deadline came first."""
    selector = selectors.DefaultSelector()
    for pipe in sinks:
        os.set_blocking(pipe.fileno(), False)
        selector.register(pipe, selectors.EVENT_READ)
    try:
        drain_until = None
        while True:
            now = time.monotonic()
            if proc.poll() is not None:
                if not selector.get_map():
                    return True
                if drain_until is None:
                    # Exited: kill what it left behind, then read the last bytes.
                    _kill_group(proc.pid)
                    drain_until = now + DRAIN_SECONDS
                if now > drain_until:
                    return True
            elif now > deadline:
                return False
            if not selector.get_map():
                time.sleep(0.01)   # pipes closed, process still running
                continue
            for key, _ in selector.select(timeout=0.1):
                _read_into(key.fileobj, sinks[key.fileobj], selector)
    finally:
        selector.close()


def _read_into(pipe, sink: BoundedBuffer, selector) -> None:
    try:
        data = os.read(pipe.fileno(), CHUNK_BYTES)
    except BlockingIOError:
        return
    if data:
        sink.write(data)
    else:
        selector.unregister(pipe)


def _kill_group(pgid: int) -> None:
    try:
        os.killpg(pgid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass   # the group is already gone
