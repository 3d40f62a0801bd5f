"""The encoder's choice of how precisely to code the skeleton (mbmc.encoder.skeleton_precision).

Evidence from elsewhere than the module: forward kinematics for the
displacement model, the decoder for what a stream really poses on, and
hand-counted subtrees.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mbmc.decoder.decoder import decode_stream, load_table_library
from mbmc.encoder.encode import encode
from mbmc.encoder.layout_file import family_layout, layout_file_bytes, read_layout
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.encoder.skeleton_precision import points_below
from mbmc.io.decoded import skeleton_of
from mbmc.motion.builtin import builtin_motion
from mbmc.motion.fk import forward_kinematics
from mbmc.motion.skeleton import Joint, Skeleton


def _tiny() -> Skeleton:
    #   root -- a -- b (end site)
    #        \- c (end site)
    rot = ["Zrotation", "Xrotation", "Yrotation"]
    return Skeleton([Joint("root", -1, (0.0, 0.0, 0.0), ["Xposition", "Yposition", "Zposition", *rot]),
                     Joint("a", 0, (0.0, 10.0, 0.0), list(rot)),
                     Joint("b", 1, (0.0, 8.0, 0.0), list(rot), end_site=(0.0, 3.0, 0.0)),
                     Joint("c", 0, (5.0, 0.0, 0.0), list(rot), end_site=(2.0, 0.0, 0.0))])


def test_points_below_counts_joints_and_end_sites_by_hand():
    # root: 4 joints + 2 end sites; a: a, b, b's end site; b: b and its end site; c: c and its end site
    assert points_below(_tiny()) == [6, 3, 2, 2]


def test_moving_an_offset_moves_every_point_below_by_the_same_vector():
    # the displacement model of the layout path: D = frames x points below x |delta|^2
    skeleton = _tiny()
    rng = np.random.default_rng(3)
    poses = rng.uniform(-90, 90, size=(20, skeleton.num_dofs))
    exact = forward_kinematics(skeleton, poses, include_end_sites=True)
    delta = np.array([0.3, -0.2, 0.5])
    for n in (1, 2, 3):
        joints = list(skeleton.joints)
        joints[n] = replace(joints[n], offset=tuple(np.add(joints[n].offset, delta)))
        moved = forward_kinematics(Skeleton(joints), poses, include_end_sites=True) - exact
        total = float(np.sum(moved ** 2))
        assert total == pytest.approx(len(poses) * points_below(skeleton)[n] * float(delta @ delta))


def _layout_path(tmp_path):
    path = tmp_path / "layout.mbmc"
    path.write_bytes(layout_file_bytes(family_layout([prepare(builtin_motion("dance"))])))
    return path


def _other_actor(scale: float, root_offset=(0.0, 0.0, 0.0)):
    walk = builtin_motion("walk")
    joints = [replace(j, offset=tuple(round(scale * v, 3) for v in j.offset),
                      end_site=None if j.end_site is None else tuple(round(scale * v, 3) for v in j.end_site))
              for j in walk.skeleton.joints]
    joints[0] = replace(joints[0], offset=root_offset)
    walk.skeleton = Skeleton(joints)
    return walk


def test_exact_offsets_when_switched_off(tmp_path):
    path = _layout_path(tmp_path)
    walk = _other_actor(1.07)
    for qp in (30, 110):
        named = encode(walk, EncoderParams(mode="transform", qp=qp, layout=read_layout([path]), skeleton_rd=0))
        decoded = skeleton_of(decode_stream(named.stream, library=load_table_library([path])).seq)
        for mine, theirs in zip(walk.skeleton.joints, decoded.joints):
            assert np.allclose(mine.offset, theirs.offset, atol=5e-4)


def test_a_root_offset_that_position_channels_replace_is_never_paid_for(tmp_path):
    # the root's Xposition.. channels replace its OFFSET in forward kinematics, so a delta
    # there moves no joint: even at the finest qp the encoder codes the layout's value
    path = _layout_path(tmp_path)
    walk = _other_actor(1.0, root_offset=(1.234, 87.5, -3.25))
    library = load_table_library([path])
    for qp in (0, 60):
        exact = encode(walk, EncoderParams(mode="transform", qp=qp, layout=read_layout([path]), skeleton_rd=0))
        chosen = encode(walk, EncoderParams(mode="transform", qp=qp, layout=read_layout([path])))
        assert len(chosen.stream) < len(exact.stream)
        assert np.array_equal(chosen.reconstruction, exact.reconstruction)
        a = decode_stream(exact.stream, library=library)
        b = decode_stream(chosen.stream, library=library)
        assert skeleton_of(b.seq).joints[0].offset == pytest.approx((0.0, 0.0, 0.0))
        values = chosen.prepared.dequantised()
        assert np.allclose(forward_kinematics(skeleton_of(a.seq), values, include_end_sites=True),
                           forward_kinematics(skeleton_of(b.seq), values, include_end_sites=True), atol=1e-9)


def test_fewer_deltas_are_kept_as_the_rate_falls(tmp_path):
    # the bones of an actor 3% longer than the layout's: the finest qp keeps their deltas,
    # coarser qps keep fewer (never more), and the coarsest keeps none
    path = _layout_path(tmp_path)
    walk = _other_actor(1.03)
    library = load_table_library([path])
    layout = skeleton_of(decode_stream(encode(builtin_motion("walk"), EncoderParams(
        mode="transform", qp=30, layout=read_layout([path]))).stream, library=library).seq)
    kept = []
    for qp in (0, 40, 80, 127):
        named = encode(walk, EncoderParams(mode="transform", qp=qp, layout=read_layout([path])))
        decoded = skeleton_of(decode_stream(named.stream, library=library).seq)
        kept.append({(n, a) for n, (mine, ref) in enumerate(zip(decoded.joints, layout.joints))
                     for a in range(3) if abs(mine.offset[a] - ref.offset[a]) > 1e-6})
    assert kept[0] and not kept[-1]
    assert all(later <= earlier for earlier, later in zip(kept, kept[1:]))


def test_an_inline_skeleton_is_rounded_only_where_the_rate_is_low():
    # offsets with sub-millimetre digits (10^-3 units): at the finest qp they stay exact; at a
    # coarse qp the header codes them at a coarser offset_exponent and the stream is shorter
    walk = builtin_motion("walk")
    rng = np.random.default_rng(5)
    joints = [walk.skeleton.joints[0]] + [replace(j, offset=tuple(round(v + rng.uniform(-0.05, 0.05), 3)
                                                                for v in j.offset))
                                          for j in walk.skeleton.joints[1:]]
    walk.skeleton = Skeleton(joints)
    fine = decode_stream(encode(walk, EncoderParams(mode="transform", qp=0)).stream).seq
    assert fine.header["offset_exponent"] == -3
    exact = encode(walk, EncoderParams(mode="transform", qp=110, skeleton_rd=0))
    coarse = encode(walk, EncoderParams(mode="transform", qp=110))
    seq = decode_stream(coarse.stream).seq
    assert seq.header["offset_exponent"] > -3
    assert len(coarse.stream) < len(exact.stream)
    unit = 10.0 ** seq.header["offset_exponent"]
    for mine, theirs in zip(joints, skeleton_of(seq).joints):
        assert np.allclose(theirs.offset, np.round(np.divide(mine.offset, unit)) * unit, atol=1e-9)


def test_only_the_axes_a_position_channel_replaces_are_free():
    # a joint with an Xposition channel only: FK takes x from the channel, y and z from the
    # OFFSET, so even with a tiny lambda an x delta is dropped and a y delta of 2 units kept
    from types import SimpleNamespace
    from mbmc.encoder.skeleton_precision import delta_choice
    from mbmc.encoder.stream_writer import StreamLayout, joint_values
    skeleton = _tiny()
    skeleton.joints[3] = replace(skeleton.joints[3], channels=["Xposition", *skeleton.joints[3].channels])
    moved = list(skeleton.joints)
    moved[3] = replace(moved[3], offset=(7.0, 2.0, 0.0))     # the layout's is (5, 0, 0)
    clip = Skeleton(moved)
    layout = StreamLayout(profile=2, level=1, frame_rate_num=30, frame_rate_den=1, num_frames=100,
                          length_unit="cm", dof_names=clip.dof_names, dof_kinds=[0] * clip.num_dofs,
                          dof_steps=[(1, -2)] * clip.num_dofs, groups=[], skeleton=clip,
                          layout_joints=tuple(joint_values(j, -3) for j in skeleton.joints))
    chosen = delta_choice(layout, SimpleNamespace(num_frames=100), lam=1e-6)
    assert chosen.skeleton.joints[3].offset == pytest.approx((5.0, 2.0, 0.0))
