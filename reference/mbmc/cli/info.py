"""``mbmc info FILE``: what a BVH clip holds (joints, DOFs, frames, groups).

The summary is what someone needs before encoding a clip: how many DOFs
of each kind there are, how long it is, and how the default group map
splits its DOFs (the unit the posture and gesture coders work on).
"""

from __future__ import annotations

import argparse
import json


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "info", help="summarise a BVH file: joints, DOFs, frames, frame rate, DOF groups",
        description="Print a summary of a BVH file: joints, DOFs (rotation and translation), "
                    "frames, frame rate, duration and the default DOF groups.")
    parser.add_argument("file", metavar="FILE", help="BVH file to describe, or an .mbmc stream (its header, "
                                                     "groups and random access points)")
    parser.add_argument("--tables", action="append", metavar="TABLES.mbmc",
                        help="streams: table or layout file(s) the stream names by hash")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object instead of text")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..io.bvh import read_bvh

    if args.file.endswith(".mbmc"):
        summary = stream_summary(args.file, args.tables)
        print(json.dumps(summary, indent=2) if args.json else
              "\n".join(f"{k:<22} {v}" for k, v in summary.items()))
        return 0
    summary = summarize(read_bvh(args.file), args.file)
    print(json.dumps(summary, indent=2) if args.json else format_summary(summary))
    return 0


def summarize(motion, file: str) -> dict:
    """The facts ``info`` reports, as the JSON object it prints."""
    # Imported here: the group map is a separate, heavier layer that only
    # this part of the command needs.
    from ..motion.groups import default_group_map, side_hint_from_name

    skeleton = motion.skeleton
    rotation = int(skeleton.dof_is_rotation.sum())
    names = skeleton.dof_names
    group_map = default_group_map(skeleton, side_hint=side_hint_from_name(motion.name))
    return {
        "file": file,
        "joints": skeleton.num_joints,
        "dofs": skeleton.num_dofs,
        "rotation_dofs": rotation,
        "translation_dofs": skeleton.num_dofs - rotation,
        "frames": motion.num_frames,
        "frame_rate": motion.frame_rate,
        "duration_s": motion.duration,
        "groups": {g: [names[d] for d in dofs]
                   for g, dofs in zip(group_map.names, group_map.dofs)},
    }


def format_summary(summary: dict) -> str:
    lines = [
        f"file:        {summary['file']}",
        f"joints:      {summary['joints']}",
        f"DOFs:        {summary['dofs']} ({summary['rotation_dofs']} rotation, "
        f"{summary['translation_dofs']} translation)",
        f"frames:      {summary['frames']}",
        f"frame rate:  {summary['frame_rate']:.6g} fps",
        f"duration:    {summary['duration_s']:.3f} s",
        f"groups:      {len(summary['groups'])}",
    ]
    width = max((len(g) for g in summary["groups"]), default=0)
    for group, dofs in summary["groups"].items():
        lines.append(f"  {group:<{width}}  {len(dofs):3d} DOFs  {_joints_of(dofs)}".rstrip())
    return "\n".join(lines)


def _joints_of(dof_names: list[str]) -> str:
    """Joint names of a group's DOFs, in order, each once (DOF names are
    ``joint.channel`` and channel names contain no dot)."""
    joints = dict.fromkeys(name.rsplit(".", 1)[0] for name in dof_names)
    return ", ".join(joints)


def stream_summary(path: str, tables) -> dict:
    """A stream's header facts and its random access points (frame, byte offset)."""
    from pathlib import Path
    from ..errors import naming_file
    from ..seek import access_points, has_index, header_info
    from ..syntax.levels import MODE_NAMES
    from ..syntax.structures import UNIT_LAYOUT
    from ..syntax.units import split_units
    from .common import load_tables
    data = Path(path).read_bytes()
    with naming_file(path):
        seq = header_info(data, load_tables(tables), path)
        points = access_points(data)
        layouts = sum(1 for u in split_units(data) if u.unit_type == UNIT_LAYOUT)   # a layout file: one per actor
    rate = seq.frame_rate_num / seq.frame_rate_den
    return {"file": path, "bytes": len(data), "profile": seq.profile, "level": seq.level.level,
            "frame_rate": rate, "frames": seq.num_frames, "dofs": seq.num_dofs,
            "layout": "named by hash" if seq.header.get("layout_ref_present") else "in the header",
            "dictionary": _dictionary_of(seq),
            "groups": [f"{g.name} ({MODE_NAMES[g.mode]}, {len(g.dofs)} DOFs)" for g in seq.groups],
            "random_access_points": [{"frame": p.frame, "seconds": round(p.frame / rate, 3), "byte": p.offset}
                                     for p in points],
            "index": "an index unit lists them" if has_index(data) else "none (found by reading the units)",
            **({"layout_units": layouts} if layouts else {})}


def _dictionary_of(seq) -> str:
    """The layout's dictionary (7.3.6) as the transform groups see it, or none."""
    table = next((g.dictionary for g in seq.groups if g.dictionary is not None), None)
    if table is None:
        return "none"
    return f"{len(table.entries)} entries of {table.length} frames (named by the layout)"
