"""Outputs interrupted by signals leave no temporary file (issue 15, item 13).

SIGTERM: ``mbmc`` turns it into SystemExit, so the atomic writer's cleanup
runs; checked on a real process that is stopped while its output is half
written. SIGINT right after the temporary file is created (the window
between ``mkstemp`` and the ``try`` that used to leave a 0-byte file) is
reproduced by raising KeyboardInterrupt at that point.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

import mbmc.io.atomic as atomic

# Runs `mbmc encode`, whose stream write stops half way: prints "ready",
# then waits for a signal (it never gets past the sleep otherwise). SIGINT is
# given Python's own handler first: a test run started in the background by a
# non-interactive shell inherits SIGINT ignored, and the child would sleep on.
STALLED_ENCODE = r"""
import signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)
import mbmc.cli.encode as encode
from mbmc.io.atomic import atomic_path

def stalled_write(path, data):
    with atomic_path(path) as tmp:
        tmp.write_bytes(data[: len(data) // 2])
        print("ready", flush=True)
        time.sleep(600)

encode.write_bytes_atomic = stalled_write
from mbmc.cli.main import main
sys.exit(main(["encode", sys.argv[2], "-o", sys.argv[1]]))
"""


def temporaries(directory: Path, name: str) -> list[str]:
    return [p.name for p in directory.iterdir() if p.name.startswith(f".{name}.")]


@pytest.mark.parametrize("signum, status, last_line", [(signal.SIGTERM, 128 + signal.SIGTERM, "mbmc: terminated"),
                                                       (signal.SIGINT, 130, "mbmc: interrupted")])
def test_a_signal_during_the_write_leaves_the_old_file_and_no_temporary(tmp_path, signum, status, last_line):
    from mbmc.io.bvh import write_bvh
    from mbmc.motion.builtin import builtin_motion
    clip = tmp_path / "clip.bvh"
    write_bvh(builtin_motion("walk", seconds=0.5), clip)
    out = tmp_path / "out.mbmc"
    out.write_bytes(b"old")
    proc = subprocess.Popen([sys.executable, "-c", STALLED_ENCODE, str(out), str(clip)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline() == "ready\n"    # blocks until the write is under way
        assert len(temporaries(tmp_path, out.name)) == 1
        proc.send_signal(signum)
        _, err = proc.communicate()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == status, err
    assert "Traceback" not in err and err.splitlines()[-1] == last_line, err
    assert out.read_bytes() == b"old"
    assert temporaries(tmp_path, out.name) == []


def test_an_interrupt_just_after_the_temporary_is_created_removes_it(tmp_path, monkeypatch):
    real_close = os.close

    def interrupted_close(fd):
        real_close(fd)
        raise KeyboardInterrupt   # as if SIGINT arrived between creating the file and using it
    monkeypatch.setattr(atomic.os, "close", interrupted_close)
    with pytest.raises(KeyboardInterrupt):
        with atomic.atomic_path(tmp_path / "out.raw"):
            pass
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []


def test_temporaries_get_the_usual_mode(tmp_path):
    old = os.umask(0o027)
    try:
        atomic.write_bytes_atomic(tmp_path / "o.bin", b"x")
    finally:
        os.umask(old)
    assert (tmp_path / "o.bin").stat().st_mode & 0o777 == 0o640
