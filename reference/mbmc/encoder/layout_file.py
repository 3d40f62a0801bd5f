"""Layout files (informative packaging of a normative layout unit, 6.3.1).

A layout - skeleton, DOF steps, each DOF's qp offset and default - is the
same for every clip of a skeleton family, so a stream can name it by the
SHA-256 of its payload (``layout_ref_present``) and save the bytes of
carrying it: most of a short clip's header. A layout file is a valid
stream without segments: a sequence header with the layout inline, then the
layout unit itself, which decoders load into their library as they load
tables (``mbmc decode --tables LAYOUT.mbmc``).

A clip of another actor of the family (the same joints, other bone lengths)
names the layout too: the stream codes its offsets' differences (6.3.5).
Where the training clips hold several actors, the file holds a layout for
each (family_layouts) and a stream names the one its offsets differ from
least (encode.named_layout).

The qp offsets come from the Jacobian of forward kinematics averaged over
poses of the training clips (:mod:`mbmc.encoder.dof_weights`), never of
the clip a stream will code.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..decoder.decoder import load_table_library, table_hash
from ..errors import MbmcError, ParameterError
from ..syntax import dsl
from ..syntax.bits import BitReader
from ..syntax.levels import LEVELS, MODE_TRANSFORM
from ..syntax.structures import (LAYOUT, LAYOUT_HASH_BYTES, STREAM_SIGNATURE, UNIT_GESTURE_TABLE, UNIT_LAYOUT,
                                 UNIT_SEQUENCE_HEADER, level_limits)
from ..writer.units import build_unit
from .dof_weights import dof_weights, median_defaults, qp_offsets
from .stream_writer import (GroupLayout, StreamLayout, joint_values, layout_payload, offset_exponent_of,
                            sequence_header_payload)


@dataclass(frozen=True)
class LayoutRef:
    """A layout a stream names by hash: its payload and the fields the encoder needs."""
    payload: bytes
    dof_names: tuple[str, ...]
    steps: tuple[tuple[int, int], ...]
    qp_offsets: tuple[int, ...]
    defaults: tuple[int, ...]
    joints: tuple[dict, ...] = ()   # the layout's skeleton, as its syntax fields (6.3.4)
    dictionary: bytes | None = None   # the payload of the gesture_table unit it names (7.3.6), if any
    dictionary_values: np.ndarray | None = field(default=None, compare=False)   # (M, L, D) of it

    @property
    def dictionary_digest(self) -> bytes | None:
        return table_hash(self.dictionary) if self.dictionary is not None else None

    @property
    def digest(self) -> bytes:
        return table_hash(self.payload)

    @property
    def name(self) -> bytes:
        """What a stream's layout_hash holds (8.1.3): the first bytes of the digest."""
        return self.digest[:LAYOUT_HASH_BYTES]

    def check_matches(self, prepared) -> None:
        names = tuple(prepared.motion.dof_names)
        if names != self.dof_names:
            raise ParameterError(f"the layout does not describe this clip: its DOFs are "
                                 f"{len(self.dof_names)} ({self.dof_names[:2]}...), the clip's {len(names)}")
        if tuple(prepared.steps) != self.steps:
            raise ParameterError("the layout's DOF steps differ from the encoder's")
        skeleton = prepared.motion.skeleton
        if self.joints and [structure_of(j) for j in self.joints] != \
                [structure_of(joint_values(j, 0)) for j in skeleton.joints]:
            raise ParameterError("the layout's skeleton differs from the clip's in its joints, parents, "
                                 "channels or end sites (only offsets may differ)")


MAX_VARIANTS = 4   # layouts per family file: each is a one-time side cost
MIN_VARIANT_CLIPS = 2   # a skeleton variant of fewer training clips gets no layout of its own


def family_layout(prepared_list, level: int = max(LEVELS)) -> StreamLayout:
    """The layout of a family from its training clips (weights pooled over all of them), on
    the skeleton most of them have."""
    return family_layouts(prepared_list, level=level)[0]


def family_layouts(prepared_list, skeletons=(), level: int = max(LEVELS),
                   dictionary: bytes | None = None) -> list[StreamLayout]:
    """A family's layouts: one per skeleton variant (actor) of its training clips, most clips
    first, at most MAX_VARIANTS of at least MIN_VARIANT_CLIPS clips (the first always), all
    with the weights and defaults pooled over ``prepared_list``. ``skeletons``: of further
    training clips, counted for the variants only. A clip then names the variant whose
    offsets it codes cheapest (encode.named_layout): a Bandai clip whose end sites differ
    from the layout's pays 26 header bytes for them (bandai_call_normal). ``dictionary``: the
    payload of a dictionary (dictionary.dictionary_payload) every layout names (7.3.6)."""
    first = prepared_list[0]
    exponent = offset_exponent_of(first.motion.skeleton, first.steps)
    variants = skeleton_variants([p.motion.skeleton for p in prepared_list] + list(skeletons), exponent)
    skeleton = variants[0]
    poses = np.concatenate([p.motion.values for p in prepared_list])
    weights = dof_weights(skeleton, poses, first.steps)
    n = len(first.steps)
    base = StreamLayout(
        profile=2, level=level, frame_rate_num=first.frame_rate.numerator,
        frame_rate_den=first.frame_rate.denominator, num_frames=None,
        length_unit=first.motion.length_unit, dof_names=list(first.motion.dof_names),
        dof_kinds=list(first.kinds), dof_steps=list(first.steps),
        groups=[GroupLayout("body", MODE_TRANSFORM, list(range(n)), 4, dof_kinds=list(first.kinds))],
        skeleton=skeleton, dof_qp_offsets=qp_offsets(weights),
        dof_defaults=median_defaults(poses, first.steps),
        dictionary_hash=table_hash(dictionary)[:LAYOUT_HASH_BYTES] if dictionary is not None else None)
    return [replace(base, skeleton=s) for s in variants]


def skeleton_variants(skeletons, exponent: int) -> list:
    """The distinct skeletons among ``skeletons`` (as a stream codes their offsets, in
    10^exponent length units; axes a position channel replaces do not count, 7.3.5), most
    frequent first (ties: first seen), filtered as family_layouts says."""
    counts, example = {}, {}
    for skeleton in skeletons:
        key = _variant_key(skeleton, exponent)
        counts[key] = counts.get(key, 0) + 1
        example.setdefault(key, skeleton)
    order = sorted(counts, key=lambda k: -counts[k])   # stable: ties keep first-seen order
    kept = [k for i, k in enumerate(order) if i == 0 or counts[k] >= MIN_VARIANT_CLIPS][:MAX_VARIANTS]
    return [example[k] for k in kept]


def _variant_key(skeleton, exponent: int) -> tuple:
    key = []
    for joint in skeleton.joints:
        values = joint_values(joint, exponent)
        key.append(structure_of(values))
        key.append(tuple(values[f"offset_{a}"] for a in "xyz" if a not in joint.position_axes))
        key.append(tuple(values.get(f"end_site_{a}") for a in "xyz"))
    return tuple(key)


def layout_file_bytes(*layouts: StreamLayout, dictionary: bytes | None = None) -> bytes:
    """A layout file: a valid stream whose sequence header carries the first layout inline,
    then one layout unit per layout, then the dictionary they name (a gesture_table unit), if any."""
    header = sequence_header_payload(replace(layouts[0], layout_hash=None, dictionary_hash=None))
    units = [(UNIT_SEQUENCE_HEADER, header)] + [(UNIT_LAYOUT, layout_payload(lay)) for lay in layouts]
    if dictionary is not None:
        units.append((UNIT_GESTURE_TABLE, dictionary))
    return STREAM_SIGNATURE + b"".join(build_unit(t, p) for t, p in units)


def read_layout(paths) -> LayoutRef:
    """The one layout unit in the given table/layout files."""
    found = read_layouts(paths)
    if len(found) != 1:
        raise MbmcError(f"expected one layout unit in {', '.join(map(str, paths))}, found {len(found)}")
    return found[0]


def read_layouts(paths) -> tuple[LayoutRef, ...]:
    """Every layout unit in the given table/layout files, in file order."""
    library = load_table_library(paths)
    return tuple(_layout_ref(p, library) for t, p in library.tables.values() if t == UNIT_LAYOUT)


def _layout_ref(payload: bytes, library) -> LayoutRef:
    values = dsl.parse(LAYOUT, BitReader(payload, unit="layout"), limits=level_limits(max(LEVELS)))
    from ..decoder.sequence import _dof_names, dof_defaults, dof_qp_offsets, dof_steps, layout_semantics
    values = layout_semantics(values, None)
    steps = dof_steps(values)
    dictionary = None
    if values["dictionary_present"]:
        found = [p for digest, (t, p) in library.tables.items()
                 if t == UNIT_GESTURE_TABLE and digest.startswith(values["dictionary_hash"])]
        if len(found) != 1:
            raise MbmcError(f"the layout names dictionary {values['dictionary_hash'].hex()}, which the files "
                            f"hold {len(found)} times (once is needed)")
        dictionary = found[0]
    return LayoutRef(payload, tuple(_dof_names(values)), tuple(steps), tuple(dof_qp_offsets(values)),
                     tuple(dof_defaults(values, steps)), tuple(values.get("joints", ())), dictionary,
                     dictionary_array(dictionary, values["num_dofs"]) if dictionary is not None else None)


def dictionary_array(payload: bytes, num_dofs: int) -> np.ndarray:
    """(M, L, D) values of a dictionary payload, parsed as the decoder parses it (7.3.6)."""
    from ..decoder.tables import parse_dictionary
    table = parse_dictionary(payload, LEVELS[max(LEVELS)], num_dofs, SimpleNamespace(payload_offset=0))
    return np.array([[list(row) for row in entry] for entry in table.entries], dtype=np.int64)


def layout_payload_ref(layout: StreamLayout, dictionary: bytes | None = None,
                       dictionary_values: np.ndarray | None = None) -> LayoutRef:
    """The LayoutRef of a layout built here (what read_layout returns for its file), with the
    payload and values of the dictionary it names, if any."""
    payload = layout_payload(layout)
    names = tuple(layout.skeleton.dof_names) if layout.skeleton is not None else tuple(layout.dof_names)
    joints = tuple(joint_values(j, offset_exponent_of(layout.skeleton, layout.dof_steps))
                   for j in layout.skeleton.joints) if layout.skeleton is not None else ()
    return LayoutRef(payload, names, tuple(layout.dof_steps), tuple(layout.dof_qp_offsets),
                     tuple(layout.dof_defaults), joints, dictionary, dictionary_values)


def structure_of(joint: dict) -> tuple:
    """A joint's syntax fields but its offsets: what a stream cannot change of a named layout."""
    # parsed joints carry channel_type (7.3.4, derived even when channels_as_previous); the
    # encoder's joint_values carry channels
    channels = joint["channel_type"] if "channel_type" in joint else [c["channel_type"] for c in joint["channels"]]
    return joint["joint_name"], joint["joint_parent"], tuple(channels), joint["end_site_present"]
