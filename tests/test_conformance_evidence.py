"""What the conformance package shows about the decoder and the spec's tables.

* Every case decodes to the same result when the stream arrives one byte at a
  time (E.1: the fault reported does not depend on how the input is split).
* The error class column of every syntax table (rendered from
  mbmc.syntax.structures) is what the decoder reports: every case whose
  error is a legal-range violation agrees with the column, and every element
  with a legal range that a stream can break has such a case.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from mbmc.conformance.checker import ERROR_CLASSES
from mbmc.conformance.package import library_of
from mbmc.decoder.decoder import StreamDecoder
from mbmc.errors import BitstreamError
from mbmc.io.raw import raw_md5
from mbmc.syntax import dsl
from mbmc.syntax.structures import ALL_SYNTAX

REPO = Path(__file__).resolve().parents[1]
SUITE = REPO / "bitstreams"

pytestmark = pytest.mark.skipif(not SUITE.is_dir(), reason="bitstreams/ not generated")


def _metas():
    return [json.loads(p.read_text()) for p in sorted(SUITE.glob("*/case.json"))]


def test_every_case_fed_one_byte_at_a_time():
    for meta in _metas():
        folder = SUITE / meta["id"]
        stream = (folder / "stream.mbmc").read_bytes()
        tables = (folder / meta["tables"][0]).read_bytes() if meta["tables"] else None
        expected = meta["expected"]
        frames = []
        try:
            decoder = StreamDecoder(library=library_of(tables))
            for i in range(len(stream)):
                frames += decoder.feed(stream[i:i + 1])
            frames += decoder.finish()
        except BitstreamError as exc:
            assert expected["result"] == "error", f"{meta['id']}: {exc}"
            assert (exc.error_class, str(exc)) == (expected["error_class"], expected["reference_message"]), \
                meta["id"]
            continue
        assert expected["result"] == "decode", f"{meta['id']}: accepted in 1-byte chunks"
        samples = np.array(frames, dtype=np.int32).reshape(len(frames), expected["dofs"])
        assert raw_md5(samples) == (folder / "expected.md5").read_text().strip(), meta["id"]


def _fields(body):
    for element in body:
        if isinstance(element, dsl.Field):
            yield element
        elif isinstance(element, (dsl.If, dsl.Loop)):
            yield from _fields(element.body)


RANGED = {f.name: f for s in ALL_SYNTAX for f in _fields(s.body) if f.legal is not None}
OUTSIDE = re.compile(r"element (\w+): \[(\w+)\] (\w+) = -?\d+ is outside")


def test_syntax_tables_show_an_error_class_for_every_legal_range():
    for syntax in ALL_SYNTAX:
        for row in dsl.render_rows(syntax):
            if row.legal:
                assert row.error_class in ERROR_CLASSES, (syntax.name, row.text)
            else:
                assert row.error_class == "", (syntax.name, row.text)


def test_error_class_column_is_what_the_decoder_reports():
    seen: dict[str, set] = {}
    for meta in _metas():
        expected = meta["expected"]
        if expected["result"] != "error":
            continue
        m = OUTSIDE.search(expected["reference_message"])
        if m is None:
            continue
        element, cls, name = m.groups()
        assert element == name and element in RANGED, meta["id"]
        assert cls == RANGED[element].error_class, (meta["id"], element, cls)
        seen.setdefault(element, set()).add(meta["id"])
    assert sorted(set(RANGED) - set(seen)) == [], "elements with a legal range that no case breaks"


def test_loop_bounds_are_level_errors():
    bounded = [m for m in _metas() if m["expected"]["result"] == "error"
               and "iterations exceed" in m["expected"]["reference_message"]]
    assert all(m["expected"]["error_class"] == "level" for m in bounded)
