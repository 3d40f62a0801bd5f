"""Coverage of the normative decoder by the conformance package.

    python tools/conformance_coverage.py [--suite bitstreams] [--out conformance/coverage.md]

Decodes every case of the package with the reference decoder (with tracing
on, as ``mbmc trace`` does) under coverage.py in branch mode, measuring the
normative modules only, and writes conformance/coverage.md: line and branch
coverage per module, the uncovered lines and branches, and every syntax
element with the smallest and largest value the package reaches beside its
legal range (gathered from the traces).

Code in normative modules that decoding never runs is excluded from the
measurement (listed in the report as EXCLUDED): the spec-table renderer. The
writers (BitWriter, build_syntax, build_unit) are in mbmc.writer, outside it.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "reference"))
PKG = REPO / "reference" / "mbmc"
NORMATIVE = (sorted((PKG / "decoder").glob("*.py")) + [PKG / "entropy" / n for n in
             ("range_decoder.py", "context.py", "binarization.py")] + sorted((PKG / "syntax").glob("*.py")))
# Code inside normative modules that decoding never runs, excluded with the reason shown in the report.
EXCLUDED = {
    r"def render_rows": "dsl.render_rows: spec table rendering (tools/build_spec.py)",
    r"def _render_body": "dsl._render_body: spec table rendering",
    r"class Row\b": "dsl.Row: spec table rendering",
    r"def spec\(self\)": "descriptor .spec(): spec table rendering",
    r"def range_text": "Field.range_text: spec table rendering and messages",
}


def measure(suite: Path) -> dict:
    import coverage
    cov = coverage.Coverage(branch=True, include=[str(p) for p in NORMATIVE], data_file=None)
    for pattern in EXCLUDED:
        cov.exclude(pattern)
    cov.start()
    traces = _decode_all(suite)
    cov.stop()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cov.json"
        cov.json_report(outfile=str(out), show_contexts=False)
        data = json.loads(out.read_text())
    return {"coverage": data, "traces": traces}


def _decode_all(suite: Path) -> int:
    # As `mbmc decode` and `mbmc trace` run it (whole stream, tables from files, trace
    # lines formatted), and once more fed in 64-byte chunks as a live decoder sees it.
    from mbmc.decoder.decoder import StreamDecoder, decode_stream, load_table_library
    from mbmc.errors import BitstreamError
    count = 0
    for meta_path in sorted(suite.glob("*/case.json")):
        meta = json.loads(meta_path.read_text())
        folder = meta_path.parent
        data = (folder / "stream.mbmc").read_bytes()
        try:   # a case's table file may itself be the fault (inv_table_file_crc)
            library = load_table_library([folder / t for t in meta["tables"]])
        except BitstreamError:
            count += 1
            continue
        trace: list = []
        try:
            decode_stream(data, library=library, trace=trace).samples()
        except BitstreamError:
            pass
        for entry in trace:
            entry.line()
        decoder = StreamDecoder(library=library)
        try:
            for i in range(0, len(data), 64):
                decoder.feed(data[i:i + 64])
            decoder.finish()
        except BitstreamError:
            pass
        count += 1
    return count


_INDEX = re.compile(r"\[\d+\]")


def element_ranges(suite: Path) -> dict[str, tuple[int, int, int]]:
    """name (indices removed) -> (min, max, occurrences) over the traces of decodable cases."""
    out: dict[str, list[int]] = {}
    for trace in sorted(suite.glob("*/trace.txt")):
        meta = json.loads((trace.parent / "case.json").read_text())
        if meta["expected"]["result"] != "decode":
            continue
        for line in trace.read_text().splitlines():
            parts = line.split(None, 3)
            if len(parts) < 4 or " = " not in parts[3]:
                continue
            name, value = parts[3].split(" = ", 1)
            if not re.fullmatch(r"-?\d+", value):
                continue
            key = _INDEX.sub("[]", name)
            v = int(value)
            r = out.setdefault(key, [v, v, 0])
            r[0], r[1], r[2] = min(r[0], v), max(r[1], v), r[2] + 1
    return {k: tuple(v) for k, v in out.items()}


def legal_ranges() -> dict[str, str]:
    from mbmc.syntax.dsl import Field, If, Loop
    from mbmc.syntax.structures import ALL_SYNTAX
    out = {}

    def walk(body):
        for e in body:
            if isinstance(e, Field):
                out[e.name] = e.range_text() or e.descriptor.spec()
            elif isinstance(e, (If, Loop)):
                walk(e.body)
    for s in ALL_SYNTAX:
        walk(s.body)
    out.update({"lag": "1..2^lag_bits", "posture_index": "0..num_entries - 1 (posture table)",
                "gesture_index": "0..num_entries - 1 (gesture table)", "fallback_flag": "0..1",
                "initial_posture_index": "0..num_entries - 1", "initial_value": "SampleMin..SampleMax",
                "coeff": "svlc, |coeff x step| <= 2^30", "skipped_unit_size": "0..MaxUnitSize"})
    return out


def report(result: dict, suite: Path) -> str:
    files = result["coverage"]["files"]
    lines = ["# Conformance coverage of the normative decoder", "",
             "Generated by `python tools/conformance_coverage.py`: every case of `bitstreams/` decoded by the "
             "reference decoder with tracing on, under coverage.py (branch mode).", "",
             "| module | lines | covered | branches | covered | line % | branch % |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    tot = [0, 0, 0, 0]
    gaps = []
    for path in sorted(files):
        s = files[path]["summary"]
        rel = str(Path(path).resolve().relative_to(REPO))
        nl, cl, nb, cb = s["num_statements"], s["covered_lines"], s["num_branches"], s["covered_branches"]
        tot = [tot[0] + nl, tot[1] + cl, tot[2] + nb, tot[3] + cb]
        lines.append(f"| `{rel}` | {nl} | {cl} | {nb} | {cb} | {_pct(cl, nl)} | {_pct(cb, nb)} |")
        missing = files[path]["missing_lines"]
        branches = files[path].get("missing_branches", [])
        if missing or branches:
            gaps.append(f"- `{rel}`: lines {_ranges(missing) or '-'}; branches "
                        f"{', '.join(f'{a}->{b}' for a, b in branches) or '-'}")
    lines.append(f"| **total** | {tot[0]} | {tot[1]} | {tot[2]} | {tot[3]} | {_pct(tot[1], tot[0])} | "
                 f"{_pct(tot[3], tot[2])} |")
    lines += ["", "## Not covered", ""] + (gaps or ["Nothing."])
    lines += ["", "## Excluded from the measurement (encoder-only code in normative modules)", ""]
    lines += [f"- {reason}" for reason in EXCLUDED.values()]
    lines += ["", "## Syntax elements: values reached by the decodable cases", "",
              "| element | min | max | occurrences | legal range |", "| --- | --- | --- | --- | --- |"]
    legal = legal_ranges()
    for name, (lo, hi, n) in sorted(element_ranges(suite).items()):
        leaf = name.rsplit(".", 1)[-1].split("[")[0]
        lines.append(f"| `{name}` | {lo} | {hi} | {n} | {legal.get(leaf, '')} |")
    lines.append("")
    return "\n".join(lines)


def _pct(a: int, b: int) -> str:
    return f"{100.0 * a / b:.1f}" if b else "-"


def _ranges(numbers: list[int]) -> str:
    out, start, prev = [], None, None
    for n in numbers + [None]:
        if start is None:
            start = prev = n
        elif n is not None and n == prev + 1:
            prev = n
        else:
            out.append(f"{start}" if start == prev else f"{start}-{prev}")
            start = prev = n
    return ", ".join(x for x in out if x != "None")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default=str(REPO / "bitstreams"))
    ap.add_argument("--out", default=str(REPO / "conformance" / "coverage.md"))
    args = ap.parse_args(argv)
    suite = Path(args.suite)
    result = measure(suite)
    text = report(result, suite)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    totals = result["coverage"]["totals"]
    print(f"{result['traces']} cases; lines {totals['covered_lines']}/{totals['num_statements']}, "
          f"branches {totals['covered_branches']}/{totals['num_branches']}; report: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
