"""Training corpora and clip libraries (informative): which clips, and do they
share a skeleton.

A corpus is given as clips and folders; a folder stands for every ``.bvh``
file below it, in sorted path order, so the same arguments always give the
same clips in the same order (training reduces in that order).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import MbmcError, ParameterError, SkeletonMismatchError

BUILTIN_PREFIX = "builtin:"


def collect_clips(sources: list[str]) -> list[str]:
    """The clips named by ``sources``: files and ``builtin:NAME`` as given,
    folders expanded to the ``.bvh`` files below them (recursively, sorted by
    path). A clip named twice counts once, where it first appears."""
    clips: list[str] = []
    seen: set[str] = set()
    for source in sources:
        if source.startswith(BUILTIN_PREFIX):
            found = [source]
        else:
            path = Path(source)
            if path.is_dir():
                found = sorted(str(p) for p in path.rglob("*")
                               if p.suffix.lower() == ".bvh" and p.is_file())
                if not found:
                    raise ParameterError("the folder holds no .bvh file", path=source)
            elif path.is_file():
                found = [source]
            else:
                raise MbmcError("no such file or folder", path=source)
        for clip in found:
            key = clip if clip.startswith(BUILTIN_PREFIX) else str(Path(clip).resolve())
            if key not in seen:
                seen.add(key)
                clips.append(clip)
    return clips


def skeleton_difference(first: tuple, other: tuple) -> str | None:
    """How skeleton ``other`` differs from ``first`` (both ``Skeleton.signature()``:
    per joint its name, parent index and channels), or None when they agree."""
    names = [j[0] for j in first]
    for i, (a, b) in enumerate(zip(first, other)):
        if a[0] != b[0]:
            return f"joint {i} is {b[0]!r} where the first clip has {a[0]!r}"
        if a[1] != b[1]:
            def parent(p):
                return "none (root)" if p < 0 else repr(names[p])
            return f"joint {b[0]!r} has parent {parent(b[1])} where the first clip has {parent(a[1])}"
        if a[2] != b[2]:
            return (f"joint {b[0]!r} has channels {' '.join(b[2]) or 'none'} where the first clip "
                    f"has {' '.join(a[2]) or 'none'}")
    if len(first) != len(other):
        return f"{len(other)} joints where the first clip has {len(first)}"
    return None


def check_same_skeleton(named_signatures: list[tuple[str, tuple]]) -> None:
    """``[(clip, Skeleton.signature()), ...]``: a SkeletonMismatchError naming
    the first clip whose skeleton is not the first clip's, and how."""
    if not named_signatures:
        return
    first_name, first = named_signatures[0]
    for name, signature in named_signatures[1:]:
        diff = skeleton_difference(first, signature)
        if diff:
            raise SkeletonMismatchError(f"not the skeleton of {first_name}: {diff}", path=name)


def load_clip(source: str):
    """A BVH file, or ``builtin:NAME`` for a built-in motion (walk, wave, dance, counting)."""
    if source.startswith(BUILTIN_PREFIX):
        from ..motion.builtin import BUILTIN_MOTIONS, builtin_motion
        name = source[len(BUILTIN_PREFIX):]
        if name not in BUILTIN_MOTIONS:
            raise ParameterError(f"unknown built-in motion {name!r}; choose one of {sorted(BUILTIN_MOTIONS)}")
        return builtin_motion(name)
    from ..io.bvh import read_bvh
    return read_bvh(source)


def load_prepared(source: str, frame_rate: float | None):
    """One clip read and prepared for coding (mbmc.encoder.prepare)."""
    from .prepare import prepare
    return prepare(load_clip(source), frame_rate=frame_rate)
