"""Decoders that misbehave towards ``mbmc conform`` (issue 15): the checker
must survive each of them and report a result per case.

Usage: ``python decoder.py BEHAVIOUR IN.mbmc OUT [EXTRA]``. Behaviours that
decode do it with the reference decoder, so the case can still pass.
"""

import os
import subprocess
import sys
import time


def decode(stream: str, output: str) -> int:
    from mbmc.cli.main import main
    return main(["decode", stream, "-o", output, "--quiet"])


def binary_noise(stream, output, *_):
    """Decodes correctly, with bytes that are not UTF-8 on stdout and stderr."""
    sys.stdout.buffer.write(b"\xff\xfe\x80 not utf-8 \xc3\x28\n")
    sys.stderr.buffer.write(b"\x80\x81\xff\n")
    return decode(stream, output)


def binary_noise_failing(stream, output, *_):
    sys.stderr.buffer.write(b"error \xff\xfe [crc] \x80\n")
    return 1


def corrupt_exr(stream, output, *_):
    with open(output, "wb") as f:
        f.write(b"v/1\x01" + bytes(range(256)) * 8)   # the EXR magic number, then garbage
    return 0


def truncated_exr(stream, output, *_):
    code = decode(stream, output)
    with open(output, "r+b") as f:
        f.truncate(os.path.getsize(output) // 2)
    return code


def loud(stream, output, megabytes, *_):
    """Writes MEGABYTES of text to stderr, then fails with a last line."""
    line = b"x" * 1023 + b"\n"
    for _ in range(int(megabytes) * 1024):
        sys.stderr.buffer.write(line)
    sys.stderr.buffer.write(b"the last line\n")
    return 1


def huge_raw(stream, output, extra_bytes, *_):
    """Decodes, then extends the raw output (sparse) by EXTRA_BYTES zeros."""
    code = decode(stream, output)
    with open(output, "r+b") as f:
        f.truncate(os.path.getsize(output) + int(extra_bytes))
    return code


def _spawn_sleeper(pidfile: str) -> None:
    """A child holding our stdout and stderr open, its pid in PIDFILE."""
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(1000)"])
    with open(pidfile + ".tmp", "w") as f:
        f.write(str(child.pid))
    os.replace(pidfile + ".tmp", pidfile)


def hang_with_child(stream, output, pidfile, *_):
    _spawn_sleeper(pidfile)
    time.sleep(1000)
    return 0


def exit_leaving_child(stream, output, pidfile, *_):
    """Decodes correctly and exits, leaving a child behind."""
    _spawn_sleeper(pidfile)
    return decode(stream, output)


if __name__ == "__main__":
    behaviour, *rest = sys.argv[1:]
    sys.exit(globals()[behaviour](*rest))
