"""``mbmc decode``: an MBMC stream to decoded samples (EXR, raw) or BVH."""

from __future__ import annotations

import contextlib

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
    p.add_argument("--start", metavar="T", help="first frame to output: seconds, or frame:N; decoding starts "
                                             "at the random access point before it")
    p.add_argument("--end", metavar="T", help="output stops before this time (seconds, or frame:N)")
    p.add_argument("--groups", metavar="NAME,...", help="decode only these groups (the others are not "
                                                         "reconstructed); the output holds their DOFs in "
                                                         "DOF order; .exr or .raw only")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(func=run)


def run(args) -> int:
    from .common import check_output_suffix, load_tables
    from ..errors import naming_file
    from ..io.decoded import OUTPUT_SUFFIXES
    check_output_suffix(args.output, OUTPUT_SUFFIXES)
    library = load_tables(args.tables)
    with naming_file(args.input):
        if args.start is not None or args.end is not None or args.groups is not None:
            groups = None if args.groups is None else [g for g in args.groups.split(",") if g]
            seq, sink = decode_range_file(args.input, args.output, library, args.start, args.end, groups)
        else:
            seq, sink = decode_file(args.input, args.output, library)
    if not args.quiet:
        print_result({"output": args.output, "frames": sink.frames, "dofs": seq.num_dofs,
                      "raw_md5": sink.samples_md5()}, args.json)
    return 0


def decode_file(stream_path: str, output: str, library):
    """Decode ``stream_path`` into ``output`` a unit at a time: frames go to
    the output sink as the decoder completes them, so memory is bounded by
    what one unit produces, not by the stream's length."""
    from ..decoder.decoder import StreamDecoder
    from ..io.decoded_sink import as_frame_array, open_sink
    from ..io.stream_chunks import unit_pieces
    decoder = StreamDecoder(library=library, path=stream_path)
    with open(stream_path, "rb") as f, contextlib.ExitStack() as outputs:
        sink = None
        for piece in unit_pieces(f):   # no piece completes more than one unit
            frames = decoder.feed(piece)
            if frames:
                if sink is None:   # the sequence header is known once frames come out
                    sink = outputs.enter_context(open_sink(output, decoder.seq))
                sink.add(as_frame_array(frames, decoder.seq.num_dofs))
                del frames   # one unit's output: freed before the next unit is decoded
        decoder.finish()
        if sink is None:   # cannot happen for a valid stream (num_frames >= 2), kept for safety
            sink = outputs.enter_context(open_sink(output, decoder.seq))
    return decoder.seq, sink


def decode_range_file(stream_path: str, output: str, library, start: str | None, end: str | None,
                      groups: list[str] | None = None):
    """Decode only the frames start .. end - 1, from the random access point before start
    (and, with ``groups``, only those groups)."""
    from pathlib import Path
    from ..errors import ParameterError
    from ..io.decoded_sink import as_frame_array, open_sink
    from ..seek import Seeker, frame_of
    seeker = Seeker(Path(stream_path).read_bytes(), library)
    seq = seeker.seq
    if groups is not None:
        from ..partial import group_numbers, subset_info
        if output.lower().endswith(".bvh"):
            raise ParameterError("--groups writes .exr or .raw (a .bvh needs every DOF)")
        seq = subset_info(seq, group_numbers(seq, groups))
    first = frame_of(start, seq) if start is not None else 0
    last = frame_of(end, seq) if end is not None else None
    frames = seeker.frames(first, last, groups=groups)
    with open_sink(output, seq) as sink:
        sink.add(as_frame_array(frames, seq.num_dofs))
    return seq, sink
