"""Writing the conformance package: one folder per case.

Layout of ``bitstreams/<case_id>/``:

* ``stream.mbmc``    the stream
* ``tables/tables.mbmc``  (only for streams with table_ref units) the table
  file a decoder is given: the signature followed by table units; a table
  is found by the SHA-256 of its unit payload
* ``case.json``      id, kind, profile, level, exercises, recipe, expected
* ``trace.txt``      every syntax element the reference decoder parses
  (``TraceEntry.line()``), up to the error for invalid streams
* ``expected.exr``, ``expected.md5``  (decodable streams) the decoded samples
  and the MD5 of their raw form (``mbmc.io.raw``)

Every expected result is what the reference decoder does with the stream,
never what the generator meant it to do; for invalid cases the writer
checks that the reference decoder reports the class the case declares.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..decoder.decoder import TableLibrary, decode_stream
from ..errors import BitstreamError
from ..io.atomic import write_bytes_atomic, write_text_atomic
from ..io.decoded import write_decoded
from ..io.raw import raw_md5
from ..syntax.units import split_units
from .cases import Case

TABLES_FILE = "tables/tables.mbmc"


@dataclass
class Built:
    stream: bytes
    tables: bytes | None


def build_case(case: Case) -> Built:
    """The stream (and table file) of a case, from its recipe."""
    recipe = case.recipe
    if recipe["generator"] == "stress":
        from .stress import generate
        g = generate({k: v for k, v in recipe.items() if k != "generator"})
        return Built(g.stream, g.tables)
    if recipe["generator"] == "invalid":
        from .invalid import build_invalid
        return Built(*build_invalid(recipe["mutation"]))
    if recipe["generator"] == "encoder":
        return _encoder_case(recipe)
    raise ValueError(f"unknown generator {recipe['generator']!r}")


def _encoder_case(recipe: dict) -> Built:
    from ..encoder.encode import encode
    from ..encoder.params import EncoderParams
    from ..encoder.prepare import prepare
    from ..encoder.training import train_tables
    from ..motion.builtin import builtin_motion
    from ..syntax.structures import STREAM_SIGNATURE
    from ..syntax.units import build_unit
    params = EncoderParams(**recipe["params"])
    motion = builtin_motion(recipe["motion"], seconds=recipe["seconds"])
    tables = None
    if recipe.get("train_on"):
        prepared = prepare(motion, frame_rate=params.frame_rate)
        modes = [params.mode_of(n) for n in prepared.group_names]
        others = [prepare(builtin_motion(m, seconds=6.0), frame_rate=params.frame_rate)
                  for m in recipe["train_on"]]
        tables = train_tables(others, params, modes)
    if recipe.get("layout_from"):
        from ..encoder.layout_file import family_layout, layout_payload_ref
        params.layout = layout_payload_ref(family_layout(
            [prepare(builtin_motion(m, seconds=6.0), frame_rate=params.frame_rate) for m in recipe["layout_from"]]))
    result = encode(motion, params, tables=tables)
    table_file = None
    if result.library.tables:
        table_file = STREAM_SIGNATURE + b"".join(
            build_unit(t, p) for _, (t, p) in sorted(result.library.tables.items()))
    return Built(result.stream, table_file)


def library_of(table_file: bytes | None) -> TableLibrary:
    library = TableLibrary()
    if table_file:
        for unit in split_units(table_file):
            library.add(unit.unit_type, unit.payload)
    return library


def write_case(root: Path, case: Case, built: Built) -> dict:
    """Write the case folder and return its case.json content."""
    folder = Path(root) / case.id
    (folder / "tables").mkdir(parents=True, exist_ok=True) if built.tables else folder.mkdir(parents=True,
                                                                                              exist_ok=True)
    write_bytes_atomic(folder / "stream.mbmc", built.stream)
    if built.tables:
        write_bytes_atomic(folder / TABLES_FILE, built.tables)
    trace: list = []
    error = None
    decoded = None
    try:
        decoded = decode_stream(built.stream, library=library_of(built.tables), trace=trace)
    except BitstreamError as exc:
        error = exc
    write_text_atomic(folder / "trace.txt", "".join(e.line() + "\n" for e in trace))
    header = _header_fields(trace) or _header_bytes(built.stream)
    meta = {"id": case.id, "kind": case.kind, "profile": header.get("profile"), "level": header.get("level"),
            "exercises": list(case.exercises), "recipe": case.recipe,
            "tables": [TABLES_FILE] if built.tables else []}
    if case.kind == "invalid":
        if error is None:
            raise AssertionError(f"{case.id}: the reference decoder accepts this invalid stream")
        if error.error_class != case.error_class:
            raise AssertionError(f"{case.id}: the reference decoder reports [{error.error_class}] "
                                 f"({error}), the case declares [{case.error_class}]")
        meta["expected"] = {"result": "error", "error_class": error.error_class, "or_skip": False,
                            "reference_message": str(error)}
    else:
        if error is not None:
            raise AssertionError(f"{case.id}: the reference decoder rejects a valid case: {error}")
        samples = decoded.samples()
        write_decoded(str(folder / "expected.exr"), decoded.seq, samples)
        md5 = raw_md5(samples)
        write_text_atomic(folder / "expected.md5", md5 + "\n")
        meta["expected"] = {"result": "decode", "frames": int(samples.shape[0]), "dofs": int(samples.shape[1]),
                            "md5": md5}
    write_text_atomic(folder / "case.json", json.dumps(meta, indent=1, sort_keys=True) + "\n")
    return meta


def _header_fields(trace) -> dict:
    out = {}
    for entry in trace:
        if entry.unit_index != 0:
            break
        if entry.name in ("profile", "level"):
            out[entry.name] = entry.value
    return out


def _header_bytes(stream: bytes) -> dict:
    """profile and level read straight from the first unit's payload (u8, u8, u8 at its start)."""
    if len(stream) < 5 or stream[4] != 0x01:
        return {}
    pos = 5
    while pos < len(stream) and stream[pos] & 0x80:
        pos += 1
    payload = stream[pos + 1:pos + 4]
    return {"profile": payload[1], "level": payload[2]} if len(payload) == 3 else {}


def write_readme(root: Path, metas: list[dict]) -> None:
    """bitstreams/README.md: a table of every case (generated)."""
    lines = ["# MBMC conformance package", "",
             "Generated by `python tools/gen_vectors.py` from the definitions in",
             "`reference/mbmc/conformance/cases.py`; do not edit. How to use it: `conformance/README.md`.", "",
             "| case | kind | profile | level | expected | exercises |", "| --- | --- | --- | --- | --- | --- |"]
    for m in metas:
        e = m["expected"]
        result = (f"{e['frames']} x {e['dofs']}" if e["result"] == "decode" else f"error [{e['error_class']}]")
        lines.append(f"| `{m['id']}` | {m['kind']} | {_cell(m['profile'])} | {_cell(m['level'])} | {result} | "
                     f"{'; '.join(m['exercises'])} |")
    lines.append("")
    write_text_atomic(Path(root) / "README.md", "\n".join(lines))


def _cell(value) -> str:
    return "-" if value is None else str(value)
