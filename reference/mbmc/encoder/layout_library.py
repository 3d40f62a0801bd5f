"""The user's layout library (informative): layout files found without being named.

``mbmc layout CLIPS --install`` puts a family's layout file in the library
folder; ``mbmc encode`` then names a layout by hash for any clip with that
skeleton (its joints, parents, channels, end sites and DOF steps; offsets
may differ, 6.3.5; of several, the one whose offsets the clip codes
cheapest) unless ``--layout none``, and ``mbmc decode``, ``eval``,
``info`` and ``trace`` find it when a stream names it. The folder is
``$MBMC_LIBRARY``, else ``$XDG_DATA_HOME/mbmc/library``, else
``~/.local/share/mbmc/library``. A file there that is not a valid layout
file is skipped with a warning: it must not stop streams that do not need it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import MbmcError


def library_dir() -> Path:
    if os.environ.get("MBMC_LIBRARY"):
        return Path(os.environ["MBMC_LIBRARY"])
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "mbmc" / "library"


def library_files() -> list[Path]:
    folder = library_dir()
    return sorted(folder.glob("*.mbmc")) if folder.is_dir() else []


def _warn(path: Path, exc: Exception) -> None:
    print(f"mbmc: warning: skipping {path} in the layout library: {exc}", file=sys.stderr)


def find_layouts(prepared) -> list:
    """(LayoutRef, file) of every layout of the library (by file name; a file may hold one per
    actor of a family) that describes ``prepared``; the encoder names the nearest (C.12.1)."""
    from .layout_file import read_layouts
    found = []
    for path in library_files():
        try:
            refs = read_layouts([path])
        except MbmcError as exc:
            _warn(path, exc)
            continue
        for ref in refs:
            try:
                ref.check_matches(prepared)
            except MbmcError:
                continue
            found.append((ref, path))
    return found


def install(layout_bytes: bytes, digest: bytes) -> Path:
    """Write a layout file into the library, named by the first 16 hex digits of its hash:
    the layout_hash by which streams name it (8.1.3)."""
    from ..io.atomic import write_bytes_atomic
    path = library_dir() / f"layout_{digest.hex()[:16]}.mbmc"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(path, layout_bytes)
    return path


def library_tables(library) -> None:
    """Add every layout of the library folder to ``library`` (a TableLibrary)."""
    from ..decoder.decoder import load_table_library
    for path in library_files():
        try:
            found = load_table_library([path]).tables
        except (MbmcError, OSError) as exc:
            _warn(path, exc)
            continue
        for digest, entry in found.items():
            library.tables.setdefault(digest, entry)
