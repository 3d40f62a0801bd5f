"""Table files (informative packaging of normative units): a stream holding
only a sequence header (the layout the tables belong to) and table units.

Streams reference such tables by the SHA-256 of each table unit's payload
(8.1.4), or the encoder embeds them.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..decoder.decoder import StreamDecoder, TableLibrary, load_table_library
from ..errors import MbmcError, naming_file
from ..syntax.structures import STREAM_SIGNATURE, UNIT_GESTURE_TABLE, UNIT_POSTURE_TABLE, UNIT_SEQUENCE_HEADER
from ..syntax.units import build_unit
from .encode import build_layout, choose_level
from .stream_writer import gesture_table_payload, posture_table_payload, sequence_header_payload
from .tableset import LayoutSignature, TableSet


def table_file_bytes(tables: TableSet, prepared, params, modes) -> bytes:
    p = replace(params, live=True)  # no frame count in a table file's header
    layout = build_layout(prepared, p, modes, 1)
    layout.level = choose_level(prepared, layout, tables, p)
    units = [(UNIT_SEQUENCE_HEADER, sequence_header_payload(layout))]
    for g, group in enumerate(layout.groups):
        if group.name in tables.posture:
            units.append((UNIT_POSTURE_TABLE, posture_table_payload(g, tables.posture[group.name], layout.level)))
        if group.name in tables.gesture:
            units.append((UNIT_GESTURE_TABLE, gesture_table_payload(g, tables.gesture[group.name], layout.level)))
    return STREAM_SIGNATURE + b"".join(build_unit(t, pl) for t, pl in units)


def read_table_file(path: str | Path) -> tuple[TableSet, TableLibrary]:
    """The tables of a table file, for the encoder (TableSet) and the decoder (library).

    The file is read by the normative decoder itself (a stream that stops
    after its table units), so a table file is checked exactly as a stream is."""
    with naming_file(path):
        return _read_table_file(path)


def _read_table_file(path: str | Path) -> tuple[TableSet, TableLibrary]:
    data = Path(path).read_bytes()
    decoder = StreamDecoder(path=str(path))
    decoder.feed(data)
    decoder.units.finish()  # a table file ends at a unit boundary (it has no end_of_stream)
    seq = decoder.seq
    if seq is None:
        raise MbmcError("not a table file: it holds no sequence header", path=str(path))
    names = [g.name for g in seq.groups]
    signature = LayoutSignature(tuple(seq.dof_names), tuple(seq.dof_kinds), tuple(seq.dof_steps),
                                tuple(names), tuple(g.dofs for g in seq.groups))
    tables = TableSet(signature)
    for g, table in decoder.posture_tables.items():
        tables.posture[names[g]] = np.array([list(e) for e in table.entries], dtype=np.int64)
    for g, table in decoder.gesture_tables.items():
        tables.gesture[names[g]] = np.array([[list(r) for r in e] for e in table.entries], dtype=np.int64)
    if not tables.posture and not tables.gesture:
        raise MbmcError("the file holds no table units", path=str(path))
    return tables, load_table_library([path])


def merge_table_files(paths) -> tuple[TableSet | None, TableLibrary]:
    merged, library = None, TableLibrary()
    for path in paths or []:
        tables, lib = read_table_file(path)
        library.tables.update(lib.tables)
        if merged is None:
            merged = tables
        else:
            merged.signature.check(tables.signature, f"the tables of {path}")
            merged.posture.update(tables.posture)
            merged.gesture.update(tables.gesture)
    return merged, library
