"""Writing a syntax structure of clause 6 (informative): the values :func:`mbmc.syntax.dsl.parse`
returns, written back bit for bit through the same Field / If / Loop definitions. Legal ranges
are checked, so the encoder cannot write a non-conforming header."""

from __future__ import annotations

import copy
from typing import Callable

from ..syntax.dsl import (BYTES, MAX_STRING_BYTES, NAME, SE, STRING, UE, Field, If, Loop, Scope, Syntax, U,
                          _Ctx, _flatten)   # the parser's context and loop flattening, shared
from .name_spelling import piece_bytes, spell
from ..syntax.name_words import LITERAL_PIECE
from .bits import BitWriter



def build_syntax(syntax: Syntax, values: dict, writer: BitWriter | None = None, *,
          limits: dict[str, int] | None = None,
          level_lookup: Callable[[int], dict[str, int]] | None = None) -> BitWriter:
    """Write ``values`` (the same shape :func:`parse` returns). Legal ranges
    are checked, so the encoder cannot write a non-conforming header."""
    values = copy.deepcopy(values)  # building adds the loop arrays of _flatten
    writer = writer or BitWriter()
    ctx = _Ctx(dict(limits or {}), level_lookup, None)
    _build_body(syntax.body, writer, [values], ctx)
    if syntax.byte_aligned_end:
        writer.byte_align()
    return writer


def _build_body(body, writer: BitWriter, frames: list[dict], ctx: _Ctx) -> None:
    for element in body:
        scope = Scope(frames, ctx.limits)
        if isinstance(element, Field):
            value = frames[-1][element.name]
            if element.legal is not None:
                lo, hi = scope.eval(element.legal[0]), scope.eval(element.legal[1])
                if not lo <= value <= hi:
                    raise ValueError(f"{element.name} = {value} outside {lo}..{hi}")
            _write_descriptor(element.descriptor, writer, scope, value)
            if element.sets_level and ctx.level_lookup is not None:
                ctx.limits.update(ctx.level_lookup(value))
        elif isinstance(element, If):
            if scope.eval(element.condition):
                _build_body(element.body, writer, frames, ctx)
        elif isinstance(element, Loop):
            count = scope.eval(element.count)
            items = frames[-1][element.name]
            if len(items) != count:
                raise ValueError(f"{element.name}: {len(items)} items, count says {count}")
            for i, item in enumerate(items):
                _build_body(element.body, writer, frames + [{element.index: i, **item}], ctx)
            _flatten(element, frames[-1], items)


def _write_descriptor(desc, writer: BitWriter, scope: Scope, value) -> None:
    if isinstance(desc, U):
        writer.u(scope.eval(desc.bits), value)
    elif desc is UE:
        writer.ue(value)
    elif desc is SE:
        writer.se(value)
    elif desc is STRING:
        _write_string_bytes(writer, value.encode("utf-8"))
    elif desc is NAME:
        write_name(writer, value)
    elif isinstance(desc, BYTES):
        if len(value) != desc.count:
            raise ValueError(f"expected {desc.count} bytes")
        for b in value:
            writer.u(8, b)
    else:  # pragma: no cover
        raise TypeError(desc)


def _write_string_bytes(writer: BitWriter, raw: bytes) -> None:
    if len(raw) > MAX_STRING_BYTES:
        raise ValueError(f"string {raw!r} longer than {MAX_STRING_BYTES} bytes")
    writer.ue(len(raw))
    for b in raw:
        writer.u(8, b)


def write_name(writer: BitWriter, value) -> None:
    """A str is spelled by name_spelling.spell and must fit; a tuple gives the pieces as they
    are (int: a word index, bytes: a literal), unchecked, so a test can write any name."""
    if isinstance(value, str):
        pieces = spell(value)
        if len(b"".join(piece_bytes(p) for p in pieces)) > MAX_STRING_BYTES:
            raise ValueError(f"name {value!r} longer than {MAX_STRING_BYTES} bytes")
    else:
        pieces = tuple(value)
    writer.ue(len(pieces))
    for piece in pieces:
        writer.u(7, LITERAL_PIECE if isinstance(piece, bytes) else piece)
        if isinstance(piece, bytes):
            writer.ue(len(piece))
            for b in piece:
                writer.u(8, b)
