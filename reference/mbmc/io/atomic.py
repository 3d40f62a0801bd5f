"""Atomic output: a partial file never replaces a good one."""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from pathlib import Path
from typing import Iterator


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it over ``path`` only
    when the block finishes without an exception (the temporary file is
    removed otherwise, including on KeyboardInterrupt and on the SystemExit
    the CLI raises for SIGTERM). The temporary keeps the suffix, so
    libraries that look at it (OpenEXR) see the right one."""
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    # The name is recorded before the file is created, and created inside
    # the try, so an interrupt at any point leaves nothing behind (with
    # mkstemp, one between its return and the try left a 0-byte file).
    tmp_path = None
    try:
        for candidate in _temporary_names(directory, target):
            tmp_path = candidate
            if _create_new(candidate, target):
                break
            tmp_path = None   # someone else's file: never ours to remove
        else:
            raise FileExistsError(errno.EEXIST, "no free temporary name beside it", str(target))
        yield tmp_path
        os.replace(tmp_path, target)
    except BaseException:
        if tmp_path is not None:
            with contextlib.suppress(FileNotFoundError):
                tmp_path.unlink()
        raise


def _temporary_names(directory: Path, target: Path) -> Iterator[Path]:
    names = tempfile._get_candidate_names()  # the random names mkstemp uses
    for _ in range(tempfile.TMP_MAX):
        yield directory / f".{target.name}.{next(names)}{target.suffix}"


def _create_new(candidate: Path, target: Path) -> bool:
    """Create ``candidate`` empty (mode 0666 less the umask, the usual mode of
    an output); False if it exists already."""
    try:
        fd = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except FileExistsError:
        return False
    except OSError as exc:  # name the output, not the temporary
        raise OSError(exc.errno, exc.strerror, str(target)) from None
    os.close(fd)
    return True


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> None:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8", newline="")
