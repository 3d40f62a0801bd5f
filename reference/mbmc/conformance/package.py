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

and, for the whole package (:func:`write_index`): ``README.md`` (every case),
``lists/profile_P.txt`` and ``lists/level_L.txt`` (the cases a decoder of
that profile, or level, must pass; a decoder of profile P and level L must
pass the cases in both lists) and ``SHA256SUMS`` (every other file, in the
format of ``sha256sum``, so ``sha256sum -c SHA256SUMS`` checks a copy).

Every expected result is what the reference decoder does with the stream,
never what the generator meant it to do; for invalid cases the writer
checks that the reference decoder reports the class the case declares.
"""

from __future__ import annotations

import hashlib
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
    reference: bytes | None = None   # a joined stream's whole stream, whose decode its joins must match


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
    if recipe["generator"] == "joined":
        return _joined_case(recipe)
    raise ValueError(f"unknown generator {recipe['generator']!r}")


def _joined_case(recipe: dict) -> Built:
    """A stream as a receiver that joins it mid-way has it: a stress stream's head, then
    its units from random access point ``point`` (1: the first after frame 0) on."""
    from ..seek import access_points, joined_stream
    from .stress import generate
    whole = generate(recipe["of"])
    point = access_points(whole.stream)[recipe["point"]]
    return Built(joined_stream(whole.stream, point), whole.tables, reference=whole.stream)


def join_expectations(case_id: str, built: Built, library: TableLibrary, whole=None) -> list[dict]:
    """expected.joins (E.5): a run started at the frame after each random access point
    but frame 0, and at one frame inside the first interval after one, with the frames
    from there on of the decode of the whole stream. The writer checks that the
    reference decoder started there (mbmc.seek.Seeker) outputs exactly those. ``whole``: the
    samples of the whole decode, when the caller has them."""
    from ..io.decoded_sink import as_frame_array
    from ..seek import Seeker, access_points
    later = [p.frame for p in access_points(built.stream) if p.frame > 0]
    if not later:
        return []
    if whole is None:
        whole = decode_stream(built.reference or built.stream, library=library).samples()
    seeker = Seeker(built.stream, library)
    starts = {f + 1 for f in later}
    if later:
        starts.add((later[0] + (later[1] if len(later) > 1 else len(whole))) // 2 + 1)
    joins = []
    for start in sorted(s for s in starts if s < len(whole)):
        got = as_frame_array(seeker.frames(start), whole.shape[1])
        if got.shape != whole[start:].shape or (got != whole[start:]).any():
            raise AssertionError(f"{case_id}: decoding from frame {start} differs from the whole decode")
        joins.append({"start": start, "frames": len(got), "dofs": int(whole.shape[1]),
                      "md5": raw_md5(whole[start:])})
    return joins


DICTIONARY_CASE_LENGTH = 40   # frames of a conformance dictionary's entries (8 of two 6 s motions): longer than a block


def _encoder_case(recipe: dict) -> Built:
    from ..encoder.encode import encode
    from ..encoder.params import EncoderParams
    from ..encoder.prepare import prepare
    from ..encoder.training import train_tables
    from ..motion.builtin import builtin_motion
    from ..syntax.structures import STREAM_SIGNATURE
    from ..writer.units import build_unit
    params = EncoderParams(**recipe["params"])
    motion = builtin_motion(recipe["motion"], seconds=recipe["seconds"])
    if recipe.get("turn"):
        motion = _turning(motion, **recipe["turn"])
    if recipe.get("bones"):
        motion = _scaled(motion, recipe["bones"])
    tables = None
    if recipe.get("train_on"):
        prepared = prepare(motion, frame_rate=params.frame_rate)
        modes = [params.mode_of(n) for n in prepared.group_names]
        others = [prepare(builtin_motion(m, seconds=6.0), frame_rate=params.frame_rate)
                  for m in recipe["train_on"]]
        tables = train_tables(others, params, modes)
    if recipe.get("layout_from"):
        from ..encoder.layout_file import family_layouts, layout_payload_ref
        values = payload = None
        if recipe.get("dictionary_from"):
            from ..encoder.dictionary import dictionary_entries, dictionary_payload
            values = dictionary_entries([prepare(builtin_motion(m, seconds=6.0), frame_rate=params.frame_rate)
                                         for m in recipe["dictionary_from"]], length=DICTIONARY_CASE_LENGTH)
            payload = dictionary_payload(values)
        layout = family_layouts([prepare(builtin_motion(m, seconds=6.0), frame_rate=params.frame_rate)
                                 for m in recipe["layout_from"]], dictionary=payload)[0]
        params.layout = layout_payload_ref(layout, payload, values)
    result = encode(motion, params, tables=tables)
    table_file = None
    if result.library.tables:
        table_file = STREAM_SIGNATURE + b"".join(
            build_unit(t, p) for _, (t, p) in sorted(result.library.tables.items()))
    return Built(result.stream, table_file)


def _turning(motion, dof: str, start: float, degrees_per_second: float):
    """The motion with ``dof`` (a rotation) turning steadily, written as BVH writes
    angles, in -180 .. 180: the values jump by a turn where they cross 180 degrees."""
    import numpy as np
    values = motion.values.copy()
    j = motion.dof_names.index(dof)
    t = np.arange(motion.num_frames) / motion.frame_rate
    values[:, j] = np.round((values[:, j] + start + degrees_per_second * t + 180.0) % 360.0 - 180.0, 4) + 0.0
    motion.values = values
    return motion


def _scaled(motion, factor: float):
    """The motion on a skeleton whose offsets and end sites are ``factor`` times longer
    (another actor of the same family); its translation channels are left as they are."""
    from dataclasses import replace as replaced
    joints = [replaced(j, offset=tuple(round(v * factor, 4) for v in j.offset),
                       end_site=None if j.end_site is None else tuple(round(v * factor, 4) for v in j.end_site))
              for j in motion.skeleton.joints]
    motion.skeleton = type(motion.skeleton)(joints)
    return motion


def library_of(table_file: bytes | None) -> TableLibrary:
    """The table library of a table file, as ``mbmc decode --tables`` reads it
    (:func:`mbmc.decoder.decoder.load_table_library`, 8.1.4): its posture and
    gesture table units and layout units, in file order; other units are ignored."""
    from ..decoder.decoder import library_of_bytes
    return library_of_bytes(table_file, TABLES_FILE) if table_file else TableLibrary()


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
    try:   # a corrupt table file is an error too (8.1.4), reported before the stream is decoded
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
        if built.reference is not None:
            meta["expected"]["joins"] = join_expectations(case.id, built, library_of(built.tables))
    else:
        if error is not None:
            raise AssertionError(f"{case.id}: the reference decoder rejects a valid case: {error}")
        samples = decoded.samples()
        write_decoded(str(folder / "expected.exr"), decoded.seq, samples)
        md5 = raw_md5(samples)
        write_text_atomic(folder / "expected.md5", md5 + "\n")
        meta["expected"] = {"result": "decode", "frames": int(samples.shape[0]), "dofs": int(samples.shape[1]),
                            "md5": md5}
        joins = join_expectations(case.id, built, library_of(built.tables), samples)
        if joins:
            meta["expected"]["joins"] = joins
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
             "`reference/mbmc/conformance/cases.py`; do not edit.", "",
             "Each folder is one case: `stream.mbmc`; `case.json` (what it exercises, its profile and level,",
             "and `expected`: `{\"result\": \"decode\", \"frames\": F, \"dofs\": D, \"md5\": M}` or",
             "`{\"result\": \"error\", \"error_class\": C, \"or_skip\": false, \"reference_message\": ...}`);",
             "`expected.md5` (the MD5 of the raw form of the decoded samples: little-endian signed 32-bit,",
             "frame-major, no header) and `expected.exr` (the same samples) for a decodable case; `trace.txt`",
             "(every syntax element the reference decoder reads, spec E.4); `tables/tables.mbmc` for a stream",
             "that names tables by hash. `or_skip` true would allow a decoder to skip the offending unit and go",
             "on instead of stopping; no case sets it, so every error case must be rejected.",
             "`expected.joins`, in a case whose stream has random access points after frame 0, lists runs that",
             "start decoding mid-stream (spec 8.1.5, E.5): `{\"start\": N, \"frames\": F, \"dofs\": D, \"md5\": M}`,",
             "the MD5 of the raw form of frames N onward of the whole stream's decode. A checker runs them when",
             "its decoder command has a word `{start}` (it becomes `--start frame:N`).",
             "`lists/profile_P.txt` and `lists/level_L.txt` name the cases a decoder of profile P and level L",
             "must pass (both lists); `SHA256SUMS` holds the SHA-256 of every other file (`sha256sum -c SHA256SUMS`).",
             "",
             "To check a decoder, with nothing but Python 3 (the runner is `conformance/run_conformance.py` of",
             "the repository; it needs no other file than this folder):",
             "",
             "    python3 conformance/run_conformance.py --check --suite bitstreams \\",
             "        --decoder 'mydecoder {input} -o {output} {tables} {start}' [--profile P --level L]",
             "",
             "| case | kind | profile | level | expected | exercises |", "| --- | --- | --- | --- | --- | --- |"]
    for m in metas:
        e = m["expected"]
        result = (f"{e['frames']} x {e['dofs']}" if e["result"] == "decode" else f"error [{e['error_class']}]")
        lines.append(f"| `{m['id']}` | {m['kind']} | {_cell(m['profile'])} | {_cell(m['level'])} | {result} | "
                     f"{'; '.join(m['exercises'])} |")
    lines.append("")
    write_text_atomic(Path(root) / "README.md", "\n".join(lines))


CHECKSUMS = "SHA256SUMS"


def in_profile_list(meta: dict, profile: int) -> bool:
    """Whether a decoder of ``profile`` must pass the case (Annex A.1: a decoder
    decodes the streams of its profile and the profiles below). A case whose
    stream declares no profile, or one no profile defines (an error case about
    the profile itself), is in every list."""
    from ..syntax.levels import PROFILES
    p = meta.get("profile")
    return p is None or p not in PROFILES or p <= profile


def in_level_list(meta: dict, level: int) -> bool:
    """The same for levels (Annex A.3)."""
    from ..syntax.levels import LEVELS
    lv = meta.get("level")
    return lv is None or lv not in LEVELS or lv <= level


def write_index(root: Path) -> None:
    """README.md, lists/ and SHA256SUMS of the package at ``root``, from its case folders."""
    from ..syntax.levels import LEVELS, PROFILES
    root = Path(root)
    metas = [json.loads(p.read_text()) for p in sorted(root.glob("*/case.json"))]
    order = {c.id: i for i, c in enumerate(_all_cases())}
    metas.sort(key=lambda m: order.get(m["id"], len(order)))
    write_readme(root, metas)
    lists = root / "lists"
    lists.mkdir(exist_ok=True)
    for stale in lists.glob("*.txt"):
        stale.unlink()
    for p in sorted(PROFILES):
        ids = [m["id"] for m in metas if in_profile_list(m, p)]
        write_text_atomic(lists / f"profile_{p}.txt", f"# cases a decoder of profile {p} must pass "
                          f"(and of lists/level_L.txt for its level L)\n" + "".join(i + "\n" for i in ids))
    for lv in sorted(LEVELS):
        ids = [m["id"] for m in metas if in_level_list(m, lv)]
        write_text_atomic(lists / f"level_{lv}.txt", f"# cases a decoder of level {lv} must pass "
                          f"(and of lists/profile_P.txt for its profile P)\n" + "".join(i + "\n" for i in ids))
    write_checksums(root)


def write_checksums(root: Path) -> None:
    """SHA256SUMS: one ``<sha256>  <path>`` line per file of the package, sorted by path."""
    root = Path(root)
    lines = []
    for path in sorted(p for p in root.rglob("*") if p.is_file() and p.name != CHECKSUMS
                       and not p.name.endswith(".tmp")):
        rel = path.relative_to(root).as_posix()
        lines.append(f"{hashlib.sha256(path.read_bytes()).hexdigest()}  {rel}\n")
    write_text_atomic(root / CHECKSUMS, "".join(lines))


def _all_cases():
    from .cases import ALL_CASES
    return ALL_CASES


def _cell(value) -> str:
    return "-" if value is None else str(value)
