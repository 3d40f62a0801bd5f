"""``mbmc trace``: every syntax element of a stream, in stream order.

One line per element: unit index, unit type, absolute bit offset, name and
value. For arithmetic-coded elements the offset is that of the last byte
the arithmetic decoder has read (9.3), which is what another decoder sees
at the same point. The tool a third-party decoder author debugs against.
"""

from __future__ import annotations

import json
from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser("trace", help="print every syntax element with its bit offset",
                              description=__doc__.splitlines()[0])
    p.add_argument("input", metavar="IN.mbmc")
    p.add_argument("--tables", action="append", metavar="TABLES.mbmc",
                   help="table file(s) the stream references by hash")
    p.add_argument("--json", action="store_true", help="one JSON object per line")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..decoder.decoder import decode_stream
    from ..errors import BitstreamError, naming_file
    from .common import load_tables
    library = load_tables(args.tables)
    trace: list = []
    error = None
    try:
        with naming_file(args.input):
            decode_stream(Path(args.input).read_bytes(), library=library, trace=trace, path=args.input)
    except BitstreamError as exc:  # print what was parsed, then report the error
        error = exc
    for entry in trace:
        if args.json:
            value = entry.value.hex() if isinstance(entry.value, bytes) else entry.value
            print(json.dumps({"unit_index": entry.unit_index, "unit": entry.unit,
                              "bit_offset": entry.bit_offset, "name": entry.name, "value": value}))
        else:
            print(entry.line())
    if error is not None:
        raise error
    return 0
