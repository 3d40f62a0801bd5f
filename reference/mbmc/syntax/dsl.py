"""Declarative bit-level syntax (clause 6 syntax tables).

A syntax structure is a list of elements - ``Field``, ``If``, ``Loop`` - read
by the interpreter here and written from the same definitions by
:mod:`mbmc.writer.syntax` (informative), so parsing and building are
symmetric, and the spec's syntax tables are rendered from them too
(:func:`render_rows`). Conditions, loop counts and legal ranges are short
expressions over earlier fields and level limits, written exactly as they
appear in the spec table.

Parsed values form a dict; a ``Loop`` stores a list of dicts under its name.
Expressions see the current loop iteration first, then the enclosing ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Union

from ..errors import BitstreamError
from .arith import CeilLog2
from .bits import BitReader
from .name_words import LITERAL_PIECE, NAME_WORDS

Expr = Union[int, str]

MAX_STRING_BYTES = 64

_EXPR_FUNCS = {"Min": min, "Max": max, "CeilLog2": CeilLog2}   # functions the table expressions call (4.6)


class Scope:
    """Name lookup for expressions: innermost dict first, then level limits."""

    def __init__(self, frames: list[dict], limits: dict[str, int]):
        self.frames = frames
        self.limits = limits

    def __getitem__(self, name: str):
        for frame in reversed(self.frames):
            if name in frame:
                return frame[name]
        if name in self.limits:
            return self.limits[name]
        if name in _EXPR_FUNCS:
            return _EXPR_FUNCS[name]
        raise KeyError(name)

    def eval(self, expr: Expr):
        if isinstance(expr, int):
            return expr
        code = _COMPILED.get(expr)
        if code is None:
            code = _COMPILED[expr] = compile(expr, expr, "eval")
        return eval(code, {"__builtins__": {}}, _ScopeMapping(self))  # noqa: S307 - our own constant text


_COMPILED: dict[str, object] = {}


class _ScopeMapping(dict):
    def __init__(self, scope: Scope):
        super().__init__()
        self.scope = scope

    def __getitem__(self, name):
        return self.scope[name]


# Descriptors ---------------------------------------------------------------

@dataclass(frozen=True)
class U:
    bits: Expr

    def spec(self) -> str:
        return f"u({self.bits})"


@dataclass(frozen=True)
class _Named:
    name: str

    def spec(self) -> str:
        return self.name


UE = _Named("ue(v)")
SE = _Named("se(v)")
STRING = _Named("string")
NAME = _Named("name")


@dataclass(frozen=True)
class BYTES:
    count: int

    def spec(self) -> str:
        return f"b({self.count})"


@dataclass(frozen=True)
class Field:
    name: str
    descriptor: object
    legal: tuple[Expr, Expr] | None = None
    error_class: str = "range"   # class of the error raised when out of range
    sets_level: bool = False     # the field selects the level limits used by later fields

    def range_text(self) -> str:
        if self.legal is None:
            return ""
        lo, hi = self.legal
        return f"{lo}..{hi}"


@dataclass(frozen=True)
class If:
    condition: str
    body: tuple


@dataclass(frozen=True)
class Loop:
    name: str       # the list the iterations are stored under
    count: Expr
    index: str      # loop variable name shown in the spec table
    body: tuple
    max_count: Expr | None = None  # checked before the loop runs


@dataclass(frozen=True)
class Syntax:
    name: str
    clause: str
    body: tuple
    byte_aligned_end: bool = True  # ends with trailing bits (4.10.5)


TraceFn = Callable[[int, str, object], None]


@dataclass
class _Ctx:
    limits: dict[str, int]
    level_lookup: Callable[[int], dict[str, int]] | None
    trace: TraceFn | None
    path: list[str] = field(default_factory=list)


# Parsing -------------------------------------------------------------------

def parse(syntax: Syntax, reader: BitReader, *, limits: dict[str, int] | None = None,
          level_lookup: Callable[[int], dict[str, int]] | None = None,
          trace: TraceFn | None = None) -> dict:
    # 8.1 Parsing a payload: elements read in table order, ranges checked as read, then trailing_bits
    ctx = _Ctx(dict(limits or {}), level_lookup, trace)
    values: dict = {}
    _parse_body(syntax.body, reader, [values], ctx)
    if syntax.byte_aligned_end:
        reader.byte_align()
    values["_limits"] = ctx.limits
    return values


def _parse_body(body, reader: BitReader, frames: list[dict], ctx: _Ctx) -> None:
    # 8.1 Parsing a payload: fields, conditions and loops (a loop's count is checked first)
    scope = Scope(frames, ctx.limits)
    for element in body:
        if isinstance(element, Field):
            _parse_field(element, reader, frames, scope, ctx)
        elif isinstance(element, If):
            if scope.eval(element.condition):
                _parse_body(element.body, reader, frames, ctx)
        elif isinstance(element, Loop):
            count = scope.eval(element.count)
            if element.max_count is not None and count > scope.eval(element.max_count):
                raise reader.error(f"{element.name}: {count} iterations exceed {element.max_count}",
                                   element.name, "level")
            items: list[dict] = []
            frames[-1][element.name] = items
            for i in range(count):
                item = {element.index: i}
                items.append(item)
                ctx.path.append(f"{element.name}[{i}]")
                _parse_body(element.body, reader, frames + [item], ctx)
                ctx.path.pop()
            _flatten(element, frames[-1], items)
        else:  # pragma: no cover - definitions are ours
            raise TypeError(element)


def _flatten(loop: Loop, frame: dict, items: list[dict]) -> None:
    # The fields directly inside a loop are also visible as arrays named
    # after the field (``column_bits[j]``), as the spec's expressions write them.
    for element in _direct_fields(loop.body):
        frame[element.name] = [item.get(element.name) for item in items]


def _direct_fields(body):
    """The fields of a body, looking into its conditions but not its loops."""
    for element in body:
        if isinstance(element, Field):
            yield element
        elif isinstance(element, If):
            yield from _direct_fields(element.body)


def _read_descriptor(desc, reader: BitReader, scope: Scope, name: str):
    # 4.10 Descriptors
    if isinstance(desc, U):
        return reader.u(scope.eval(desc.bits), name)
    if desc is UE:
        return reader.ue(name)
    if desc is SE:
        return reader.se(name)
    if desc is STRING:
        return _utf8(_read_string_bytes(reader, name), reader, name, "string")
    if desc is NAME:
        return _read_name(reader, name)
    if isinstance(desc, BYTES):
        return bytes(reader.u(8, name) for _ in range(desc.count))
    raise TypeError(desc)  # pragma: no cover


def _read_string_bytes(reader: BitReader, name: str) -> bytes:
    # 4.10.4 string: a ue(v) byte count, checked before any byte is read, then the bytes
    length = reader.ue(name)
    if length > MAX_STRING_BYTES:
        raise reader.error(f"string length {length} exceeds {MAX_STRING_BYTES}", name, "range")
    return bytes(reader.u(8, name) for _ in range(length))


def _read_name(reader: BitReader, name: str) -> str:
    # 4.10.4 name: a ue(v) piece count, then per piece u(7), a word of Table B.5 or
    # (LITERAL_PIECE) a string; the count and the spelled length are checked as they grow
    count = reader.ue(name)
    if count > MAX_STRING_BYTES:
        raise reader.error(f"name has {count} pieces, more than {MAX_STRING_BYTES}", name, "range")
    raw = b""
    for _ in range(count):
        piece = reader.u(7, name)
        raw += _read_string_bytes(reader, name) if piece == LITERAL_PIECE else NAME_WORDS[piece].encode("utf-8")
        if len(raw) > MAX_STRING_BYTES:
            raise reader.error(f"name is longer than {MAX_STRING_BYTES} bytes", name, "range")
    return _utf8(raw, reader, name, "name")


def _utf8(raw: bytes, reader: BitReader, name: str, what: str) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise reader.error(f"{what} is not valid UTF-8", name) from None


def _parse_field(f: Field, reader: BitReader, frames: list[dict], scope: Scope, ctx: _Ctx) -> None:
    # 8.1 Parsing a payload: an element outside its legal range is an error of the element's class
    start = reader.pos
    value = _read_descriptor(f.descriptor, reader, scope, f.name)
    if f.legal is not None:
        lo, hi = scope.eval(f.legal[0]), scope.eval(f.legal[1])
        if not lo <= value <= hi:
            raise BitstreamError(f"{f.name} = {value} is outside {f.range_text()} ({lo}..{hi})",
                                 error_class=f.error_class, byte_offset=reader.base_offset + start // 8,
                                 bit_offset=start, unit=reader.unit, element=f.name)
    frames[-1][f.name] = value
    if f.sets_level and ctx.level_lookup is not None:
        ctx.limits.update(ctx.level_lookup(value))
    if ctx.trace is not None:
        ctx.trace(start, ".".join(ctx.path + [f.name]), value)


# Spec rendering ------------------------------------------------------------

@dataclass(frozen=True)
class Row:
    depth: int
    text: str
    descriptor: str = ""
    legal: str = ""
    error_class: str = ""   # the class of the error a value outside ``legal`` gives


def render_rows(syntax: Syntax) -> list[Row]:
    """The rows of the spec's syntax table for ``syntax``, in the manner of
    AV1: the syntax element or control statement, its descriptor, its legal
    range and the error class of a value outside it (every element with a
    legal range shows its class, the default ``range`` included). A loop
    with a bound on its count shows the bound, class ``level``, on its row."""
    rows = [Row(0, f"{syntax.name}( ) {{")]
    _render_body(syntax.body, 1, rows)
    if syntax.byte_aligned_end:
        rows.append(Row(1, "trailing_bits( )"))
    rows.append(Row(0, "}"))
    return rows


def _render_body(body, depth: int, rows: list[Row]) -> None:
    for element in body:
        if isinstance(element, Field):
            rows.append(Row(depth, element.name, element.descriptor.spec(), element.range_text(),
                            element.error_class if element.legal is not None else ""))
        elif isinstance(element, If):
            rows.append(Row(depth, f"if ( {element.condition} ) {{"))
            _render_body(element.body, depth + 1, rows)
            rows.append(Row(depth, "}"))
        elif isinstance(element, Loop):
            i = element.index
            bound = "" if element.max_count is None else f"{element.count} <= {element.max_count}"
            # the loop's name, as traces name its iterations (E.4)
            rows.append(Row(depth, f"for ( {i} = 0; {i} < {element.count}; {i}++ ) {{ // {element.name}[{i}]",
                            "", bound,
                            "level" if bound else ""))
            _render_body(element.body, depth + 1, rows)
            rows.append(Row(depth, "}"))
