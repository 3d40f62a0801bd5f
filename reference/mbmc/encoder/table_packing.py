"""Table unit payloads written in bulk (informative; the bits of 6.4 and 6.5).

:mod:`mbmc.encoder.stream_writer` builds every unit through the syntax
definitions field by field, which is the readable mirror of the decoder but
costs a dictionary and a bit list entry per table value: a few seconds for a
gesture table of 64 x 30 x 20 values. Here the fields before the entries are
still built from the syntax definitions (``POSTURE_TABLE_HEADER``,
``GESTURE_TABLE_HEADER``, so ranges and level limits are checked as before),
and only the entries loop, a fixed-width unsigned value per DOF column
(``entry_value``, u(column_bits[j])), is packed with numpy. The result is the
same bytes as ``stream_writer.posture_table_payload`` /
``gesture_table_payload``; tests/test_model_training.py checks it.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..writer.syntax import build_syntax
from ..syntax.structures import GESTURE_TABLE_HEADER, POSTURE_TABLE_HEADER, level_limits
from .stream_writer import _columns


def posture_table_payload(group_index: int, entries: np.ndarray, level: int) -> bytes:
    """entries: (M, K) integers; the payload of a posture_table unit (6.4)."""
    cols, coded = _columns(entries)
    header = {"table_group": group_index, "table_num_dofs": entries.shape[1],
              "num_entries": entries.shape[0], "columns": cols}
    return _payload(POSTURE_TABLE_HEADER, header, cols, coded, level)


def gesture_table_payload(group_index: int, entries: np.ndarray, level: int) -> bytes:
    """entries: (M, L, K) integers; the payload of a gesture_table unit (6.5)."""
    m, length, k = entries.shape
    cols, coded = _columns(entries)
    header = {"table_group": group_index, "table_num_dofs": k, "num_entries": m,
              "entry_length": length, "columns": cols}
    return _payload(GESTURE_TABLE_HEADER, header, cols, coded, level)


def _payload(syntax, header: dict, cols: list[dict], coded: np.ndarray, level: int) -> bytes:
    limits = level_limits(level)
    writer = build_syntax(syntax, header, limits=limits, level_lookup=level_limits)
    rows = coded.shape[0]
    # The entries loop's own bound (max_count in syntax/structures.py).
    if rows * coded.shape[1] > limits["MaxTableSamples"]:
        raise ParameterError(f"a table of {rows * coded.shape[1]} values exceeds MaxTableSamples "
                             f"{limits['MaxTableSamples']} of level {level}")
    widths = np.array([c["column_bits"] for c in cols], dtype=np.int64)
    # Bit b of a row belongs to column col_of[b] and is bit shift_of[b] of its
    # value, most significant first (u(n), 7.1).
    col_of = np.repeat(np.arange(widths.shape[0]), widths)
    starts = np.cumsum(widths) - widths
    shift_of = widths[col_of] - 1 - (np.arange(col_of.shape[0]) - starts[col_of])
    head = np.array(writer.bits, dtype=np.uint8)
    pieces = [head]
    # Rows in blocks so the bit matrix stays a few MiB whatever the table size.
    block = max(1, (1 << 22) // max(1, col_of.shape[0]))
    for start in range(0, rows, block):
        values = coded[start:start + block]
        pieces.append(((values[:, col_of] >> shift_of) & 1).astype(np.uint8).reshape(-1))
    total = sum(p.shape[0] for p in pieces)
    # trailing bits: a one, then zeros to the byte boundary (BitWriter.byte_align)
    tail = np.zeros(8 - total % 8, dtype=np.uint8)
    tail[0] = 1
    pieces.append(tail)
    return np.packbits(np.concatenate(pieces)).tobytes()
