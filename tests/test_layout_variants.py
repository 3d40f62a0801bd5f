"""A family's layouts, one per actor (C.12.1): ``mbmc layout`` writes a layout for each
skeleton variant of its clips, and the encoder names the one nearest the clip's skeleton."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from mbmc.cli import main as cli_main
from mbmc.decoder.decoder import StreamDecoder, decode_stream, load_table_library
from mbmc.syntax.units import split_units
from mbmc.encoder.encode import encode
from mbmc.encoder.layout_file import MIN_VARIANT_CLIPS, LayoutRef, family_layouts, layout_payload_ref, read_layouts
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.errors import ParameterError
from mbmc.io.bvh import write_bvh
from mbmc.motion.builtin import builtin_motion


def _actor(motion, *, end_sites=None, hips=None, knee=None):
    """The motion on another actor's skeleton: other end sites, Hips offset or knee bone."""
    joints = []
    for j in motion.skeleton.joints:
        if j.end_site is not None and end_sites is not None:
            j = replace(j, end_site=tuple(end_sites * v for v in j.end_site))
        if j.name == "Hips" and hips is not None:
            j = replace(j, offset=hips)
        if j.name.endswith("Knee") and knee is not None:
            j = replace(j, offset=(0.0, knee, 0.5))
        joints.append(j)
    return replace(motion, skeleton=replace(motion.skeleton, joints=joints))


@pytest.fixture(scope="module")
def clips():
    walk, dance = builtin_motion("walk", seconds=1.0), builtin_motion("dance", seconds=1.0)
    return {"a": [walk, dance, walk], "b": [_actor(walk, end_sites=2.0), _actor(dance, end_sites=2.0)],
            "c": [_actor(walk, knee=-45.0)]}


def test_one_layout_per_actor_with_enough_clips_most_clips_first(clips):
    prepared = [prepare(m) for m in clips["b"] + clips["a"] + clips["c"]]
    layouts = family_layouts(prepared)
    # a: 3 clips, b: 2 (MIN_VARIANT_CLIPS), c: 1 - no layout of its own
    assert MIN_VARIANT_CLIPS == 2 and len(layouts) == 2
    assert layouts[0].skeleton == clips["a"][0].skeleton
    assert layouts[1].skeleton == clips["b"][0].skeleton
    # weights and defaults are the family's, the same in every layout
    assert layouts[0].dof_qp_offsets == layouts[1].dof_qp_offsets
    assert layouts[0].dof_defaults == layouts[1].dof_defaults


def test_an_offset_a_position_channel_replaces_is_no_other_actor(clips):
    # Hips has position channels: forward kinematics never reads its offset (7.3.5)
    moved = [_actor(m, hips=(1.0, 2.0, 3.0)) for m in clips["a"]]
    layouts = family_layouts([prepare(m) for m in clips["a"] + moved])
    assert len(layouts) == 1


def test_other_skeletons_count_for_the_variants_only(clips):
    walk_b = _actor(clips["a"][0], end_sites=2.0)
    a = clips["a"][0]
    layouts = family_layouts([prepare(a)], [walk_b.skeleton, walk_b.skeleton])
    assert [lay.skeleton for lay in layouts] == [walk_b.skeleton]   # a: one clip
    layouts = family_layouts([prepare(a)], [walk_b.skeleton] * 3 + [a.skeleton])
    assert [lay.skeleton for lay in layouts] == [walk_b.skeleton, a.skeleton]


def test_the_encoder_names_the_layout_of_its_actor(clips):
    layouts = family_layouts([prepare(m) for m in clips["a"] + clips["b"]])
    ref_a, ref_b = (layout_payload_ref(lay) for lay in layouts)
    clip_b = _actor(builtin_motion("walk", seconds=2.0), end_sites=2.0)
    both = encode(clip_b, EncoderParams(mode="transform", qp=40, layout=(ref_a, ref_b)))
    assert both.layout.layout_hash == ref_b.name
    assert encode(clip_b, EncoderParams(mode="transform", qp=40, layout=(ref_b, ref_a))).stream == both.stream
    other = encode(clip_b, EncoderParams(mode="transform", qp=40, layout=ref_a))
    assert other.layout.layout_hash == ref_a.name
    # ref_a codes the doubled end sites as deltas, ref_b none: its header is shorter
    assert len(both.stream) < len(other.stream)
    assert not decode_stream(both.stream, library=both.library).seq.header.get("offset_deltas_present", 0)
    assert decode_stream(other.stream, library=other.library).seq.header.get("offset_deltas_present", 0) == 1


def test_a_layout_of_another_skeleton_is_passed_over_and_none_fitting_is_an_error(clips):
    ref = layout_payload_ref(family_layouts([prepare(m) for m in clips["a"]])[0])
    walk = builtin_motion("walk", seconds=1.0)
    # a layout whose DOF names are not the clip's
    other = LayoutRef(ref.payload, ref.dof_names[:-1] + ("x",), ref.steps, ref.qp_offsets, ref.defaults)
    assert encode(walk, EncoderParams(mode="transform", qp=40, layout=(other, ref))).layout.layout_hash == ref.name
    with pytest.raises(ParameterError, match="does not describe this clip"):
        encode(walk, EncoderParams(mode="transform", qp=40, layout=(other,)))


def test_mbmc_layout_writes_every_actor_into_one_valid_file(tmp_path, clips, capsys):
    paths = []
    for actor in ("a", "b"):
        for i, motion in enumerate(clips[actor]):
            paths.append(str(tmp_path / f"{actor}{i}.bvh"))
            write_bvh(motion, paths[-1])
    family = tmp_path / "family.mbmc"
    assert cli_main.main(["layout", *paths, "-o", str(family), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["layouts"] == 2
    refs = read_layouts([family])
    assert len(refs) == 2
    assert cli_main.main(["info", str(family), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["layout_units"] == 2
    # a valid stream prefix, as a table file is: the header, then a layout unit per actor
    assert [u.unit_type for u in split_units(family.read_bytes())] == [0x01, 0x05, 0x05]
    decoder = StreamDecoder()
    decoder.feed(family.read_bytes())
    assert decoder.seq is not None

    clip_b, out = tmp_path / "b_long.bvh", tmp_path / "b.mbmc"
    write_bvh(_actor(builtin_motion("walk", seconds=2.0), end_sites=2.0), clip_b)
    assert cli_main.main(["encode", str(clip_b), "-o", str(out), "--layout", str(family), "--qp", "40"]) == 0
    assert decode_stream(out.read_bytes(), library=load_table_library([family])).seq.header["layout_hash"] == refs[1].name
    assert cli_main.main(["decode", str(out), "--tables", str(family), "-o", str(tmp_path / "b.bvh")]) == 0


def test_the_library_names_the_nearest_of_its_layouts(tmp_path, clips, capsys):
    # MBMC_LIBRARY is set to tmp_path/layout-library by the suite's conftest
    installed = []
    for actor in ("a", "b"):
        paths = []
        for i, motion in enumerate(clips[actor][:2]):
            paths.append(str(tmp_path / f"{actor}{i}.bvh"))
            write_bvh(motion, paths[-1])
        assert cli_main.main(["layout", *paths, "--install", "--json"]) == 0
        installed.append(json.loads(capsys.readouterr().out)["installed"])
    clip_b, out = tmp_path / "b_long.bvh", tmp_path / "b.mbmc"
    write_bvh(_actor(builtin_motion("walk", seconds=2.0), end_sites=2.0), clip_b)
    assert cli_main.main(["encode", str(clip_b), "-o", str(out), "--json"]) == 0
    result = capsys.readouterr()
    assert json.loads(result.out)["layout_file"] == installed[1]
    assert installed[1] in result.err
