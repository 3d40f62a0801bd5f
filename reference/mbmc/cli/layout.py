"""``mbmc layout``: the layout file of a skeleton family, for streams that name it by hash."""

from __future__ import annotations

from .common import load_motion, print_result


def register(subparsers) -> None:
    p = subparsers.add_parser("layout", help="write the layout file of a skeleton family",
                              description="Write a layout file (skeleton, DOF steps, per-DOF quantiser "
                                          "offsets and defaults) from training clips of one skeleton, so "
                                          "streams coded with 'mbmc encode --layout FILE' name it by hash "
                                          "instead of carrying it. The quantiser offsets come from how far "
                                          "each DOF moves the joints over the clips' poses; pass clips "
                                          "other than the ones you will code. Clips of several actors "
                                          "(other bone lengths or end sites) give one layout each, up to "
                                          "4, in the one file; a stream names the one nearest its skeleton. "
                                          "The file also holds a dictionary of stretches of the clips' motion "
                                          "that every layout names (7.3.6): transform blocks predict from it.")
    p.add_argument("inputs", nargs="+", metavar="CLIP_OR_DIR", help="BVH files, folders of them, or builtin:NAME")
    p.add_argument("-o", "--output", metavar="LAYOUT.mbmc", help="layout file to write")
    p.add_argument("--install", action="store_true",
                   help="also put it in the layout library (MBMC_LIBRARY, else ~/.local/share/mbmc/library), "
                        "where 'mbmc encode' and 'mbmc decode' find it without being told")
    p.add_argument("--frame-rate", type=float, default=30.0, help="coding frame rate in Hz (default 30)")
    p.add_argument("--dictionary-entries", type=int, default=None, metavar="N",
                   help="entries of 64 frames in the dictionary (default: as many as level 2 allows, "
                        "248 for 132 DOFs; 0: no dictionary)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..encoder.corpus import collect_clips
    from ..encoder.dictionary import dictionary_entries, dictionary_payload, has_entry, max_entries
    from ..encoder.layout_file import family_layouts, layout_file_bytes, layout_payload_ref
    from ..encoder.layout_library import install
    from ..io.atomic import write_bytes_atomic
    from ..encoder.prepare import prepare
    from ..errors import ParameterError
    paths = collect_clips(args.inputs)
    prepared = [prepare(load_motion(p), frame_rate=args.frame_rate or None) for p in paths]
    names = {tuple(p.motion.dof_names) for p in prepared}
    if len(names) != 1:
        raise ParameterError("the clips do not share one skeleton (their DOF lists differ)")
    if not args.output and not args.install:
        raise ParameterError("give -o LAYOUT.mbmc, --install, or both")
    if args.dictionary_entries is not None and args.dictionary_entries < 0:
        raise ParameterError(f"--dictionary-entries must be 0 or more, got {args.dictionary_entries}")
    dictionary = None
    # by default a family whose clips are all shorter than an entry gets no dictionary
    if args.dictionary_entries != 0 and (has_entry(prepared) or args.dictionary_entries is not None):
        entries = dictionary_entries(prepared, args.dictionary_entries)
        if args.dictionary_entries is not None and args.dictionary_entries > max_entries(entries.shape[2]):
            raise ParameterError(f"--dictionary-entries {args.dictionary_entries} exceeds the "
                                 f"{max_entries(entries.shape[2])} that level 2 allows for {entries.shape[2]} DOFs")
        dictionary = dictionary_payload(entries)
    layouts = family_layouts(prepared, dictionary=dictionary)
    data = layout_file_bytes(*layouts, dictionary=dictionary)
    out = {"clips": len(paths), "dofs": len(layouts[0].dof_names), "layouts": len(layouts), "bytes": len(data),
           "dictionary_entries": entries.shape[0] if dictionary is not None else 0}
    if args.output:
        write_bytes_atomic(args.output, data)
        out["output"] = args.output
    if args.install:
        out["installed"] = str(install(data, layout_payload_ref(layouts[0]).digest))
    print_result(out, args.json)
    return 0
