"""``mbmc decode``: an MBMC stream to decoded samples (EXR, raw) or BVH."""

from __future__ import annotations

from pathlib import Path

from .common import print_result


def register(subparsers) -> None:
    p = subparsers.add_parser("decode", help="decode an .mbmc stream to .exr, .raw or .bvh",
                              description="Decode a stream with the reference decoder. .exr and .raw hold "
                                          "the exact integer samples (the conformance forms; raw is "
                                          "little-endian int32, frame-major); .bvh is for viewing.")
    p.add_argument("input", metavar="IN.mbmc")
    p.add_argument("-o", "--output", required=True, metavar="OUT.exr|OUT.raw|OUT.bvh")
    p.add_argument("--tables", action="append", metavar="TABLES.mbmc",
                   help="table file(s) the stream references by hash (repeatable)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..decoder.decoder import decode_stream, load_table_library
    from ..io.decoded import OUTPUT_SUFFIXES, write_decoded
    from ..io.raw import raw_md5
    from .common import check_output_suffix
    check_output_suffix(args.output, OUTPUT_SUFFIXES)
    library = load_table_library(args.tables)
    data = Path(args.input).read_bytes()
    decoded = decode_stream(data, library=library, path=args.input)
    samples = decoded.samples()
    write_decoded(args.output, decoded.seq, samples)
    if not args.quiet:
        print_result({"output": args.output, "frames": samples.shape[0], "dofs": samples.shape[1],
                      "raw_md5": raw_md5(samples)}, args.json)
    return 0
