"""BVH (Biovision Hierarchy) reading and writing.

BVH is loosely specified, so the reader accepts what real exporters write:
any channel order, 0..6 channels per joint, End Sites, several ROOTs, tabs
or spaces, CRLF/LF/CR line endings mixed in one file, ``Frames:`` and
``Frame Time:`` followed by a tab, and numbers such as ``-0.0000``,
``1.2e-14`` or ``.0083333``. Everything else is an error that names the
line (1-based, counting CRLF, LF and lone CR as one line break each).

A file is read line by line, never whole; the MOTION block, most of the
file, goes into one preallocated array a block of lines at a time
(``mbmc.io.bvh_frames``), so parsing takes about the array's memory, 8 bytes
a value. The ``Frames:`` header is never trusted for allocation. Inputs are
bounded before the work: regular files of at most MAX_BVH_BYTES, joints
nested at most MAX_JOINT_DEPTH deep, and a Frame Time from MIN_FRAME_TIME
to MAX_FRAME_TIME. (Whether OFFSETs and values fit a stream is the
encoder's check, ``mbmc.encoder.prepare``.)

BVH carries no length unit; motions read here get ``length_unit="unit"``
and callers who know better override it.
"""

from __future__ import annotations

import math
import os
import re
import stat
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import BvhError, ParameterError
from ..motion.motion import Motion
from ..motion.skeleton import ALL_CHANNELS, Joint, Skeleton
from ..syntax.levels import LEVELS
from .atomic import write_text_atomic
from .bvh_frames import FrameTable, parse_number, read_frame_lines

__all__ = ["read_bvh", "parse_bvh_text", "format_bvh", "write_bvh"]

_FRAMES = re.compile(r"Frames\s*:\s*(\S*)\s*(.*)")
_FRAME_TIME = re.compile(r"Frame\s+Time\s*:\s*(\S*)\s*(.*)")
_CHANNEL_BY_LOWER = {c.lower(): c for c in ALL_CHANNELS}
_MAX_CHANNELS = 6

# Input limits, checked before the work they bound.
MAX_BVH_BYTES = 1 << 30            # 1 GiB: parsing takes about 1-2x this in memory
MAX_HIERARCHY_CHARS = 64 << 20     # a 10,000-joint hierarchy is about 2 MB
# Joints nested deeper than any level's MaxJoints cannot be coded; the
# limit also keeps every recursive walk of the skeleton far from Python's.
MAX_JOINT_DEPTH = max(level.MaxJoints for level in LEVELS.values())
MIN_FRAME_TIME, MAX_FRAME_TIME = 1e-6, 3600.0   # 1 MHz .. one frame an hour


# --------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------

def read_bvh(source: str | os.PathLike, *, path_for_errors: str | None = None) -> Motion:
    """Read a BVH file (a path) or BVH text (a ``str`` holding a line break
    or starting with ``HIERARCHY``). Errors name ``path_for_errors``, which
    defaults to the path as given. A file is read line by line; it must be
    a regular file of at most MAX_BVH_BYTES."""
    if isinstance(source, str) and ("\n" in source or "\r" in source
                                    or source.lstrip().startswith("HIERARCHY")):
        return parse_bvh_text(source, path=path_for_errors)
    where = path_for_errors or str(source)
    size = _checked_size(source, where)
    # Joint names are occasionally Latin-1, which decodes any byte string:
    # a file that is not UTF-8 is read again as Latin-1.
    for encoding in ("utf-8", "latin-1"):
        try:
            # newline=None: CRLF, LF and lone CR each end a line, as in parse_bvh_text.
            with open(source, encoding=encoding, newline=None) as f:
                _check_regular(os.fstat(f.fileno()), where)
                motion = _parse_lines((line.removesuffix("\n") for line in f), size, where)
            break
        except UnicodeDecodeError:
            continue
    motion.name = Path(source).stem
    return motion


def parse_bvh_text(text: str, path: str | None = None) -> Motion:
    """Parse BVH text. ``path`` is used in error messages and as the name."""
    if len(text) > MAX_BVH_BYTES:
        raise BvhError(f"{len(text)} characters is more than the {MAX_BVH_BYTES} a BVH input may have",
                       path=path)
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    return _parse_lines(iter(lines), len(text), path)


def _checked_size(source, where: str) -> int:
    """The file's size; BvhError for what is not a regular file or too big,
    found before anything is read (a device such as /dev/zero never ends,
    and opening a FIFO would wait for a writer)."""
    try:
        info = os.stat(source)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, where) from None
    _check_regular(info, where)
    return info.st_size


def _check_regular(info: os.stat_result, where: str) -> None:
    if not stat.S_ISREG(info.st_mode):
        raise BvhError("not a regular file (a folder, device or pipe); BVH input must be a file",
                       path=where)
    if info.st_size > MAX_BVH_BYTES:
        raise BvhError(f"{info.st_size} bytes is more than the {MAX_BVH_BYTES} bytes "
                       f"(1 GiB) a BVH input may have", path=where)


def _parse_lines(lines: Iterator[str], size: int, path: str | None) -> Motion:
    """Parse BVH from its lines (without line ends); ``size`` bounds the
    number of frame lines the input can hold."""
    numbered = enumerate(lines, 1)
    header, motion_line, motion_alone = _hierarchy_lines(numbered, path)
    skeleton = _HierarchyParser(header, path, motion_line).parse()
    if skeleton.num_dofs == 0:
        raise BvhError("the hierarchy declares no channels, so there is no motion to read",
                       path=path, line=_last_content_line(header))
    if not motion_alone:
        raise BvhError("unexpected text after MOTION", path=path, line=motion_line)
    frame_time, table = _read_motion_header(numbered, motion_line, skeleton.num_dofs, size, path)
    values = read_frame_lines(numbered, table)
    name = Path(path).stem if path else ""
    return Motion(skeleton=skeleton, frame_rate=1.0 / frame_time, values=values,
                  length_unit="unit", name=name)


def _hierarchy_lines(numbered: Iterator[tuple[int, str]],
                     path: str | None) -> tuple[list[str], int | None, bool]:
    """The lines before ``MOTION``, MOTION's 1-based line number (None if
    there is none) and whether that line holds nothing else."""
    header: list[str] = []
    chars = 0
    for number, line in numbered:
        if number == 1:
            line = line.removeprefix("\ufeff")
        if line.split()[:1] == ["MOTION"]:
            return header, number, line.split() == ["MOTION"]
        header.append(line)
        chars += len(line) + 1
        if chars > MAX_HIERARCHY_CHARS:
            raise BvhError(f"no MOTION line in the first {MAX_HIERARCHY_CHARS} characters "
                           f"(a hierarchy is far smaller)", path=path, line=number)
    return header, None, False


def _decode(data: bytes) -> str:
    # Joint names are occasionally Latin-1; latin-1 decodes any byte string.
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _last_content_line(lines: list[str]) -> int:
    """1-based number of the last non-blank line (1 for an empty file)."""
    for i in range(len(lines) - 1, -1, -1):
        if lines[i].strip():
            return i + 1
    return 1


def _is_count(token: str) -> bool:
    # str.isdigit() also accepts digits such as '\u00b2' that int() refuses.
    return token.isascii() and token.isdigit()


@dataclass
class _Token:
    text: str
    line: int  # 1-based


class _HierarchyParser:
    """Recursive-descent parser of the HIERARCHY section.

    Statements are token based (so ``{`` may end a ``JOINT`` line) but their
    arguments must sit on the statement's own line, which is what lets a
    short ``CHANNELS`` or ``OFFSET`` line be reported as such."""

    def __init__(self, lines: list[str], path: str | None, motion_line: int | None):
        self.path = path
        self.motion_line = motion_line
        self.eof_line = _last_content_line(lines) if lines else 1
        self.tokens = [_Token(t, n) for n, line in enumerate(lines, 1) for t in line.split()]
        self.pos = 0
        self.joints: list[Joint] = []
        self.names: dict[str, int] = {}

    # -- token helpers ----------------------------------------------------
    def error(self, message: str, line: int) -> BvhError:
        return BvhError(message, path=self.path, line=line)

    def peek(self) -> _Token | None:
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def next(self, expected: str) -> _Token:
        token = self.peek()
        if token is None:
            raise self.end_error(expected)
        self.pos += 1
        return token

    def end_error(self, expected: str) -> BvhError:
        if self.motion_line is not None:
            return self.error(f"unbalanced braces: expected {expected} before MOTION",
                              self.motion_line)
        return self.error(f"unexpected end of file: expected {expected}", self.eof_line)

    def expect(self, text: str) -> _Token:
        token = self.next(repr(text))
        if token.text != text:
            raise self.error(f"expected {text!r}, found {token.text!r}", token.line)
        return token

    def rest_of_line(self, line: int) -> list[_Token]:
        """Consume the tokens left on ``line`` (a statement's arguments)."""
        start = self.pos
        while self.pos < len(self.tokens) and self.tokens[self.pos].line == line:
            self.pos += 1
        return self.tokens[start:self.pos]

    # -- grammar ----------------------------------------------------------
    def parse(self) -> Skeleton:
        first = self.next("HIERARCHY")
        if first.text != "HIERARCHY":
            raise self.error(f"expected HIERARCHY, found {first.text!r}", first.line)
        self.joint_block(self.expect_keyword("ROOT"), parent=-1, depth=1)
        while (token := self.peek()) is not None:
            if token.text == "ROOT":
                self.pos += 1
                self.joint_block(token, parent=-1, depth=1)
            elif token.text == "}":
                raise self.error("unbalanced braces: '}' without a matching '{'", token.line)
            else:
                raise self.error(f"expected ROOT or MOTION, found {token.text!r}", token.line)
        if self.motion_line is None:
            raise self.error("expected MOTION after the hierarchy, found the end of the file",
                             self.eof_line)
        return Skeleton(self.joints)

    def expect_keyword(self, keyword: str) -> _Token:
        token = self.next(keyword)
        if token.text != keyword:
            raise self.error(f"expected {keyword}, found {token.text!r}", token.line)
        return token

    def joint_block(self, keyword: _Token, parent: int, depth: int) -> None:
        """``ROOT|JOINT name { OFFSET ... CHANNELS ... children }``; ``depth``
        counts the joints from the root (1) down to this one."""
        if depth > MAX_JOINT_DEPTH:
            raise self.error(f"joints nested more than {MAX_JOINT_DEPTH} deep (the most joints any "
                             f"level allows)", keyword.line)
        name = self.joint_name(keyword)
        index = len(self.joints)
        self.joints.append(Joint(name=name, parent=parent, offset=(0.0, 0.0, 0.0)))
        self.names[name] = index
        opened = self.expect("{")
        seen_offset = seen_channels = False
        while True:
            token = self.next(f"'}}' closing joint {name!r} (opened at line {opened.line})")
            if token.text == "}":
                break
            if token.text == "OFFSET":
                seen_offset = self.once(seen_offset, token, name)
                self.joints[index].offset = self.offset(token)
            elif token.text == "CHANNELS":
                seen_channels = self.once(seen_channels, token, name)
                self.joints[index].channels = self.channels(token)
            elif token.text == "JOINT":
                self.joint_block(token, parent=index, depth=depth + 1)
            elif token.text == "End":
                self.end_site(token, index)
            else:
                raise self.error(f"expected OFFSET, CHANNELS, JOINT, End Site or '}}' in "
                                 f"joint {name!r}, found {token.text!r}", token.line)
        if not seen_offset:
            raise self.error(f"joint {name!r} has no OFFSET", token.line)
        if not seen_channels:
            raise self.error(f"joint {name!r} has no CHANNELS", token.line)

    def joint_name(self, keyword: _Token) -> str:
        words = self.rest_of_line(keyword.line)
        if words and words[-1].text == "{":  # "JOINT name {" on one line
            self.pos -= 1
            words = words[:-1]
        if not words:
            raise self.error(f"expected a joint name after {keyword.text}", keyword.line)
        name = " ".join(w.text for w in words)
        if name in self.names:
            raise self.error(f"joint name {name!r} is used twice (first at joint "
                             f"{self.names[name]})", keyword.line)
        return name

    def once(self, seen: bool, token: _Token, name: str) -> bool:
        if seen:
            raise self.error(f"joint {name!r} has a second {token.text}", token.line)
        return True

    def offset(self, keyword: _Token) -> tuple[float, float, float]:
        args = self.rest_of_line(keyword.line)
        if len(args) != 3:
            raise self.error(f"OFFSET needs 3 numbers, found {len(args)}", keyword.line)
        x, y, z = (parse_number(a.text, "OFFSET", self.path, a.line) for a in args)
        return (x, y, z)

    def channels(self, keyword: _Token) -> list[str]:
        args = self.rest_of_line(keyword.line)
        if not args or not _is_count(args[0].text):
            found = repr(args[0].text) if args else "nothing"
            raise self.error(f"CHANNELS: expected a channel count, found {found}", keyword.line)
        count, names = int(args[0].text), [a.text for a in args[1:]]
        if count > _MAX_CHANNELS:
            raise self.error(f"CHANNELS: count {count} is more than {_MAX_CHANNELS}",
                             keyword.line)
        if len(names) != count:
            raise self.error(f"CHANNELS: the count says {count} but {len(names)} channel "
                             f"names follow", keyword.line)
        channels = []
        for raw in names:
            channel = _CHANNEL_BY_LOWER.get(raw.lower())
            if channel is None:
                raise self.error(f"CHANNELS: unknown channel name {raw!r} (expected one of "
                                 f"{', '.join(ALL_CHANNELS)})", keyword.line)
            if channel in channels:
                raise self.error(f"CHANNELS: {channel} is listed twice", keyword.line)
            channels.append(channel)
        return channels

    def end_site(self, keyword: _Token, index: int) -> None:
        """``End Site { OFFSET x y z }``, kept on the joint for round trips."""
        site = self.rest_of_line(keyword.line)
        if [t.text for t in site] != ["Site"]:
            raise self.error("expected 'End Site'", keyword.line)
        if self.joints[index].end_site is not None:
            raise self.error(f"joint {self.joints[index].name!r} has a second End Site",
                             keyword.line)
        opened = self.expect("{")
        offset = self.expect_keyword("OFFSET")
        self.joints[index].end_site = self.offset(offset)
        closing = self.next(f"'}}' closing the End Site opened at line {opened.line}")
        if closing.text != "}":
            raise self.error(f"expected '}}' closing the End Site, found {closing.text!r}",
                             closing.line)


def _read_motion_header(numbered: Iterator[tuple[int, str]], motion_line: int, num_dofs: int,
                        size: int, path: str | None) -> tuple[float, FrameTable]:
    """Parse ``Frames:`` and ``Frame Time:`` (the first two non-blank lines
    after MOTION); return the frame time and the table for the frame lines."""
    frames_text, frames_line = _header_field(numbered, _FRAMES, "Frames:", motion_line, path)
    if not _is_count(frames_text):
        raise BvhError(f"Frames: expected a whole number, found {frames_text!r}",
                       path=path, line=frames_line)
    time_text, time_line = _header_field(numbered, _FRAME_TIME, "Frame Time:", frames_line, path)
    frame_time = parse_number(time_text, "Frame Time", path, time_line)
    if not MIN_FRAME_TIME <= frame_time <= MAX_FRAME_TIME:
        raise BvhError(f"Frame Time must be a positive number of seconds from {MIN_FRAME_TIME:g} "
                       f"to {MAX_FRAME_TIME:g}, found {time_text}", path=path, line=time_line)
    return frame_time, FrameTable(num_dofs, int(frames_text), frames_line, size, path)


def _header_field(numbered: Iterator[tuple[int, str]], pattern: re.Pattern, label: str,
                  last_line: int, path: str | None) -> tuple[str, int]:
    """The value of the next non-blank line, which must be ``label value``;
    ``last_line`` is where the end of the file is reported."""
    for number, line in numbered:
        if line.strip():
            break
    else:
        raise BvhError(f"unexpected end of file: expected '{label}'", path=path, line=last_line)
    match = pattern.fullmatch(line.strip())
    if match is None:
        raise BvhError(f"expected '{label} <value>', found {line.strip()[:40]!r}",
                       path=path, line=number)
    if match.group(2):
        raise BvhError(f"unexpected text after {label} {match.group(1)}", path=path, line=number)
    if not match.group(1):
        raise BvhError(f"{label} has no value", path=path, line=number)
    return match.group(1), number


# --------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------

def write_bvh(motion: Motion, path: str | os.PathLike, *, precision: int = 6) -> None:
    """Write ``motion`` as BVH; the file appears only once it is complete."""
    write_text_atomic(path, format_bvh(motion, precision=precision))


def format_bvh(motion: Motion, precision: int = 6) -> str:
    """BVH text with tab indentation and Unix newlines. Offsets are written
    exactly (shortest round-trip form); frame values with ``precision``
    decimals, trailing zeros trimmed."""
    if not isinstance(precision, int) or not 0 <= precision <= 15:
        raise ParameterError(f"BVH precision must be an integer 0..15, got {precision!r}")
    skeleton = motion.skeleton
    _check_writable(skeleton)
    if not (motion.frame_rate > 0 and math.isfinite(motion.frame_rate)
            and math.isfinite(1.0 / motion.frame_rate)):
        raise ParameterError(f"frame rate must be positive and finite, got {motion.frame_rate}")
    out = ["HIERARCHY"]
    children = [skeleton.children(i) for i in range(skeleton.num_joints)]
    for root in (i for i, j in enumerate(skeleton.joints) if j.parent == -1):
        _format_joint(skeleton, children, root, 0, out)
    out += ["MOTION", f"Frames: {motion.num_frames}",
            f"Frame Time: {_frame_time_text(motion.frame_rate)}"]
    out += _format_frames(motion, precision)
    return "\n".join(out) + "\n"


def _check_writable(skeleton: Skeleton) -> None:
    """BVH lists joints depth first and separates names by whitespace; a
    skeleton that cannot be written that way is refused, not reordered."""
    if skeleton.num_joints == 0 or skeleton.num_dofs == 0:
        raise ParameterError("a BVH file needs at least one joint and one channel")
    seen = set()
    for j in skeleton.joints:
        if not j.name or any(c.isspace() for c in j.name) or j.name in ("{", "}"):
            raise ParameterError(f"joint name {j.name!r} cannot be written to BVH "
                                 f"(empty, a brace, or contains whitespace)")
        if j.name in seen:
            raise ParameterError(f"joint name {j.name!r} is used twice")
        seen.add(j.name)
        if len(set(j.channels)) != len(j.channels) or not set(j.channels) <= set(ALL_CHANNELS):
            raise ParameterError(f"joint {j.name!r}: channels {j.channels} are not distinct "
                                 f"BVH channel names")
        points = [j.offset] + ([j.end_site] if j.end_site is not None else [])
        if not all(math.isfinite(v) for p in points for v in p):
            raise ParameterError(f"joint {j.name!r}: offsets must be finite")
    if _depth_first_order(skeleton) != list(range(skeleton.num_joints)):
        raise ParameterError("joints are not in depth-first order, so the BVH channel order "
                             "would differ from the motion's DOF order")


def _depth_first_order(skeleton: Skeleton) -> list[int]:
    order, stack = [], [i for i, j in enumerate(skeleton.joints) if j.parent == -1][::-1]
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(reversed(skeleton.children(i)))
    return order


def _format_joint(skeleton: Skeleton, children: list[list[int]], index: int, depth: int,
                  out: list[str]) -> None:
    joint = skeleton.joints[index]
    pad = "\t" * depth
    out.append(f"{pad}{'ROOT' if joint.parent == -1 else 'JOINT'} {joint.name}")
    out.append(f"{pad}{{")
    out.append(f"{pad}\tOFFSET {_exact_triplet(joint.offset)}")
    out.append(f"{pad}\tCHANNELS {len(joint.channels)}{''.join(' ' + c for c in joint.channels)}")
    for child in children[index]:
        _format_joint(skeleton, children, child, depth + 1, out)
    if joint.end_site is not None:
        out += [f"{pad}\tEnd Site", f"{pad}\t{{",
                f"{pad}\t\tOFFSET {_exact_triplet(joint.end_site)}", f"{pad}\t}}"]
    out.append(f"{pad}}}")


def _exact_triplet(values: tuple[float, float, float]) -> str:
    return " ".join(_exact_number(v) for v in values)


def _exact_number(value: float) -> str:
    """Shortest text that reads back as the same float ("-0" stays -0.0)."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def _frame_time_text(frame_rate: float) -> str:
    """Fewest significant digits whose reciprocal gives back ``frame_rate``
    exactly, so 1/0.0083333 reads back bit for bit as it was read."""
    frame_time = 1.0 / frame_rate
    for digits in range(6, 18):
        text = f"{frame_time:.{digits}g}"
        if 1.0 / float(text) == frame_rate:
            return text
    return repr(frame_time)


def _format_frames(motion: Motion, precision: int) -> list[str]:
    values = motion.values
    if not np.isfinite(values).all():
        frame, dof = np.argwhere(~np.isfinite(values))[0]
        raise ParameterError(f"value at frame {frame}, DOF {motion.dof_names[dof]} is "
                             f"not finite")
    spec = f".{precision}f"

    def number(v: float) -> str:
        text = format(v, spec)
        if precision:
            text = text.rstrip("0").rstrip(".")
        return "0" if text == "-0" else text

    return [" ".join(map(number, row)) for row in values.tolist()]
