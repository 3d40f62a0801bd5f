"""Table files (informative packaging of normative units): a stream holding
only a sequence header (the layout the tables belong to) and table units.

Streams reference such tables by the SHA-256 of each table unit's payload
(8.1.4), or the encoder embeds them.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..decoder.decoder import StreamDecoder, TableLibrary, load_table_library
from ..errors import MbmcError, ParameterError, naming_file
from ..syntax.levels import LEVELS
from ..syntax.structures import STREAM_SIGNATURE, UNIT_GESTURE_TABLE, UNIT_POSTURE_TABLE, UNIT_SEQUENCE_HEADER
from ..writer.units import build_unit
from .encode import build_layout, choose_level
from .stream_writer import sequence_header_payload
from .table_packing import gesture_table_payload, posture_table_payload
from .tableset import LayoutSignature, TableSet


def table_file_bytes(tables: TableSet, prepared, params, modes) -> bytes:
    """A table file: the sequence header of the layout, then one table unit per table.

    Its level is the lowest whose limits the tables respect, counts (A.2) and
    MaxUnitSize alike, so every file written here is a valid stream that
    ``mbmc encode --tables`` accepts; a ParameterError when no level (or not
    the one ``params.level`` asks for) holds them."""
    p = replace(params, live=True)  # no frame count in a table file's header
    layout = build_layout(prepared, p, modes, 1)
    # A table file holds no frames, so the training clip's length does not
    # count towards MaxFrames.
    layout.level = choose_level(SimpleNamespace(num_frames=0), layout, tables, p)
    tables_of = [(g, group.name) for g, group in enumerate(layout.groups)]
    while True:
        units = [(UNIT_SEQUENCE_HEADER, sequence_header_payload(layout))]
        for g, name in tables_of:
            if name in tables.posture:
                units.append((UNIT_POSTURE_TABLE, posture_table_payload(g, tables.posture[name], layout.level)))
            if name in tables.gesture:
                units.append((UNIT_GESTURE_TABLE, gesture_table_payload(g, tables.gesture[name], layout.level)))
        biggest = max(len(pl) for _, pl in units)
        if biggest <= LEVELS[layout.level].MaxUnitSize:
            break
        # A.2 MaxUnitSize: a table unit can outgrow the level its counts fit
        if params.level is not None or layout.level == max(LEVELS):
            raise ParameterError(f"a table unit of {biggest} bytes exceeds MaxUnitSize "
                                 f"({LEVELS[layout.level].MaxUnitSize}) of level {layout.level}; "
                                 f"use fewer table entries")
        layout.level += 1
    return STREAM_SIGNATURE + b"".join(build_unit(t, pl) for t, pl in units)


def table_file_level(data: bytes) -> int:
    """The level a table file's sequence header declares."""
    decoder = StreamDecoder()
    decoder.feed(data)
    return decoder.seq.level.level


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
