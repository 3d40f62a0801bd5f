"""Helpers shared by the subcommands: inputs, outputs, encoder options."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import MbmcError, ParameterError, naming_file

BUILTIN_PREFIX = "builtin:"


def load_motion(source: str):
    """A BVH file, or ``builtin:NAME`` for a built-in motion (walk, wave, dance, counting)."""
    from ..encoder.corpus import load_clip
    return load_clip(source)


def add_encoder_options(parser: argparse.ArgumentParser, *, training: bool = False) -> None:
    from ..encoder.params import EncoderParams
    d = EncoderParams()
    mode = "posture" if training else d.mode   # tables serve the model-based modes only
    parser.add_argument("--mode", choices=["posture", "gesture", "hybrid", "transform"], default=mode,
                        help=f"coding mode of every group (default {mode}; with posture or gesture the "
                             f"'root' group, the root joint's position and orientation, is hybrid unless "
                             f"--group-modes names it)")
    parser.add_argument("--frame-rate", type=float, default=d.frame_rate,
                        help=f"coding frame rate in Hz (default {d.frame_rate:g}); 0 keeps the input rate")
    parser.add_argument("--distance", type=float, default=d.distance,
                        help=f"posture segmentation distance d of eq. (8-1), degrees (default {d.distance:g})")
    parser.add_argument("--table-distance", type=float, default=d.table_distance,
                        help=f"posture table entry spacing of eq. (8-11), length units, before fitting "
                             f"to --max-entries (default {d.table_distance:g})")
    parser.add_argument("--max-entries", type=int, default=d.max_posture_entries,
                        help=f"largest posture table per group (default {d.max_posture_entries})")
    parser.add_argument("--gesture-entries", type=int, default=d.max_gesture_entries,
                        help=f"largest gesture table per group (default {d.max_gesture_entries})")
    parser.add_argument("--lag-bits", type=int, default=d.lag_bits,
                        help=f"longest segment is 2^N frames (default {d.lag_bits})")
    if not training:
        parser.add_argument("--threshold", type=float, default=d.threshold,
                            help=f"gesture threshold e: mean weighted squared error (deg^2) above which "
                                 f"a segment falls back to posture interpolation (default {d.threshold:g})")
        parser.add_argument("--coefficients", type=int, default=d.coefficients,
                            help=f"hybrid: DCT coefficients kept per DOF (default {d.coefficients})")
        parser.add_argument("--quality", type=float, default=d.quality,
                            help=f"hybrid: quality 0..100 (default {d.quality:g})")
        parser.add_argument("--blend", type=int, default=d.blend_length,
                            help=f"gesture/hybrid blend length in frames (default {d.blend_length})")
        parser.add_argument("--group-modes", default="",
                            help="per-group modes, e.g. torso=hybrid,default=gesture")
        parser.add_argument("--level", type=int, choices=[1, 2, 3],
                            help="level to declare (default: the lowest that fits)")
        parser.add_argument("--live", action="store_true",
                            help="open-ended stream: no frame count, one unit per group every --unit-frames")
        parser.add_argument("--unit-frames", type=int, default=d.unit_frames,
                            help=f"live streams: frames per segment_data unit (default {d.unit_frames})")
        parser.add_argument("--reference-tables", action="store_true",
                            help="reference the --tables by hash instead of embedding them")
        parser.add_argument("--no-skeleton", action="store_true",
                            help="leave the skeleton out of the sequence header")
        parser.add_argument("--qp", type=int, default=d.qp,
                            help=f"transform: base quantiser, 0..127, 8 steps per octave (default {d.qp})")
        parser.add_argument("--block", type=int, default=d.block, choices=[4, 8, 16, 32],
                            help=f"transform: block length in frames (default {d.block})")
        parser.add_argument("--rdoq", type=float, default=d.rdoq, metavar="MU",
                            help=f"transform: rate-distortion optimised levels with lambda = MU step^2, "
                                 f"0 for the plain dead-zone quantiser (default {d.rdoq:g})")
        parser.add_argument("--split", type=float, default=d.split, metavar="MU",
                            help=f"transform: split blocks in halves (to 8 frames) where D + MU R is lower, "
                                 f"0 for fixed --block blocks (default {d.split:g})")
        parser.add_argument("--skeleton-rd", type=float, default=d.skeleton_rd, metavar="MU",
                            help=f"transform: code the skeleton's offsets as precisely as D + MU R chooses "
                                 f"(a named layout's value where a delta does not pay), 0 for the exact "
                                 f"offsets (default {d.skeleton_rd:g})")
        parser.add_argument("--no-ltp", action="store_true",
                            help="transform: predict no block from the group's own past motion (by default "
                                 "a block may copy the motion of T frames back, T chosen by D + mu R, 8.8.4)")
        parser.add_argument("--no-dictionary", action="store_true",
                            help="transform: do not search the named layout's dictionary (8.8.5) for "
                                 "blocks to copy; faster, and larger where corpus motion would predict")
        parser.add_argument("--rap-interval", type=float, default=d.rap_interval, metavar="SECONDS",
                            help=f"seconds between random access points (every mode), 0 for frame 0 only "
                                 f"(default {d.rap_interval:g})")
        parser.add_argument("--no-index", action="store_true",
                            help="write no index unit (by default a file stream lists its random access "
                                 "points after frame 0 in one, so a reader seeks without scanning)")
        parser.add_argument("--target-rate", type=float, metavar="BITS_PER_S",
                            help="transform: choose the qp whose whole stream fits this many bit/s")
        parser.add_argument("--target-error", type=float, metavar="CM",
                            help="transform: choose the coarsest qp whose joint RMS error is at most this "
                                 "(cm; length units are taken as cm unless --length-unit-cm says otherwise)")
        parser.add_argument("--length-unit-cm", type=float, default=1.0,
                            help="centimetres per length unit of the clip, for --target-error (default 1)")
        parser.add_argument("--layout", metavar="LAYOUT.mbmc", default="auto",
                            help="name this layout file's layout by hash instead of carrying skeleton and "
                                 "DOF steps in the header (from 'mbmc layout'; decoders need the file too); "
                                 "'auto' (default): a layout of the clip's skeleton from the layout library "
                                 "('mbmc layout --install'), if there is one; 'none': carry it in the header")


def encoder_params(args: argparse.Namespace):
    from ..encoder.params import EncoderParams, parse_group_modes
    p = EncoderParams(mode=args.mode, frame_rate=args.frame_rate or None, distance=args.distance,
                      table_distance=args.table_distance, max_posture_entries=args.max_entries,
                      max_gesture_entries=args.gesture_entries, lag_bits=args.lag_bits)
    for name, attr in (("threshold", "threshold"), ("coefficients", "coefficients"), ("quality", "quality"),
                       ("blend", "blend_length"), ("level", "level"), ("live", "live"),
                       ("unit_frames", "unit_frames"), ("reference_tables", "reference_tables"),
                       ("qp", "qp"), ("block", "block"), ("rap_interval", "rap_interval"),
                       ("rdoq", "rdoq"), ("split", "split"), ("skeleton_rd", "skeleton_rd")):
        if hasattr(args, name):
            setattr(p, attr, getattr(args, name))
    if getattr(args, "group_modes", ""):
        p.group_modes = parse_group_modes(args.group_modes)
    if getattr(args, "no_skeleton", False):
        p.include_skeleton = False
    if getattr(args, "no_index", False):
        p.index = False
    if getattr(args, "no_ltp", False):
        p.ltp = False
    if getattr(args, "no_dictionary", False):
        p.dictionary = False
    if getattr(args, "layout", None) not in (None, "auto", "none"):
        from ..encoder.layout_file import read_layouts
        p.layout = read_layouts([args.layout])
        if not p.layout:
            raise MbmcError(f"{args.layout}: no layout unit in the file (write one with 'mbmc layout')")
    p.check()
    return p


def print_result(data: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(data, indent=2))
    else:
        width = max(len(k) for k in data)
        for key, value in data.items():
            print(f"{key:<{width}}  {value}")


def check_output_suffix(path: str, allowed: tuple[str, ...]) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in allowed:
        raise ParameterError(f"{path}: output must end in one of {', '.join(allowed)}")
    return suffix


def require_file(path: str) -> None:
    if not Path(path).is_file():
        raise MbmcError("no such file", path=path)



def load_tables(paths):
    """The table library of ``--tables`` files, each error naming its file, and the
    layouts of the user's layout library (mbmc.encoder.layout_library)."""
    from ..decoder.decoder import TableLibrary, load_table_library
    from ..encoder.layout_library import library_tables
    library = TableLibrary()
    for path in paths or []:
        with naming_file(path):
            library.tables.update(load_table_library([path]).tables)
    library_tables(library)
    return library
