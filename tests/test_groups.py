"""DOF groups: every DOF in exactly one of the eight groups, sensible by name."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mbmc.errors import MbmcError
from mbmc.motion.builtin import builtin_skeleton
from mbmc.motion.groups import (GROUP_NAMES, GroupMap, GroupMapError, default_group_map,
                                load_group_override, name_side)
from mbmc.motion.skeleton import ALL_CHANNELS, Joint, Skeleton

ROT = ["Zrotation", "Xrotation", "Yrotation"]
ROOT = ["Xposition", "Yposition", "Zposition"] + ROT


def _read_hierarchy(path: Path) -> Skeleton:
    """Just enough BVH to get joint names, parents and channels (the HIERARCHY part).

    Kept here so these tests do not depend on the BVH reader; real clips only.
    """
    tokens = path.read_text(encoding="utf-8").split("MOTION")[0].split()
    joints: list[Joint] = []
    stack: list[int | None] = []
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        if tok in ("ROOT", "JOINT"):
            parent = next((s for s in reversed(stack) if s is not None), -1)
            joints.append(Joint(tokens[i + 1], parent, (0.0, 0.0, 0.0)))
            stack.append(len(joints) - 1)
            i += 2
        elif tok == "End":
            stack.append(None)
            i += 2
        elif tok == "CHANNELS":
            count = int(tokens[i + 1])
            joints[stack[-1]].channels = tokens[i + 2:i + 2 + count]
            i += 2 + count
        else:
            if tok == "}":
                stack.pop()
            i += 1
    return Skeleton(joints)


def _skeleton(spec: list[tuple[str, str | None]], channels=ROT) -> Skeleton:
    """Skeleton from (name, parent name) pairs; the first is the 6-channel root."""
    names = [n for n, _ in spec]
    return Skeleton([Joint(n, names.index(p) if p else -1, (0.0, 0.0, 0.0),
                           list(ROOT if p is None else channels)) for n, p in spec])


def _group_of_joint(gm: GroupMap, sk: Skeleton) -> dict[str, str]:
    """Joint name -> group name (every DOF of a joint must be in that one group)."""
    result: dict[str, str] = {}
    group_of = gm.group_of_dof()
    for d, j in enumerate(sk.dof_joint):
        name = sk.joints[int(j)].name
        group = gm.names[group_of[d]]
        assert result.setdefault(name, group) == group, name
    return result


def _assert_partition(gm: GroupMap, num_dofs: int) -> None:
    assert gm.names == list(GROUP_NAMES)
    gm.validate(num_dofs)
    assert sorted(d for dofs in gm.dofs for d in dofs) == list(range(num_dofs))
    assert all(dofs == sorted(dofs) for dofs in gm.dofs)


def _side_hint(path: Path) -> str | None:
    return "left" if "left" in path.name else "right" if "right" in path.name else None


# --- built-in and real skeletons ----------------------------------------------------

def test_builtin_skeleton_assignments():
    sk = builtin_skeleton()
    gm = default_group_map(sk)
    _assert_partition(gm, sk.num_dofs)
    g = _group_of_joint(gm, sk)
    assert g["Hips"] == g["Spine"] == g["Chest"] == "torso"
    assert g["Neck"] == g["Head"] == "head"
    assert g["LeftCollar"] == g["LeftShoulder"] == g["LeftElbow"] == g["LeftWrist"] == "left_arm"
    assert g["RightWrist"] == "right_arm"
    assert g["LeftThumb1"] == g["LeftPinky3"] == "left_hand"
    assert g["RightIndex2"] == "right_hand"
    assert g["LeftHip"] == g["LeftToe"] == "left_leg" and g["RightKnee"] == "right_leg"


EXPECTED = {  # file name prefix -> joint -> group
    "cmu_60": {"hip": "torso", "chest": "torso", "leftEye": "head", "lShldr": "left_arm",
               "lHand": "left_arm", "rThumb1": "right_hand", "lMid2": "left_hand",
               "rButtock": "right_leg", "lFoot": "left_leg"},
    "cmu_131": {"Hips": "torso", "Chest2": "torso", "lowerneck": "head",
                "LHipJoint": "left_leg", "RightToe": "right_leg", "LeftCollar": "left_arm",
                "rhand": "right_arm", "LThumb": "left_hand", "RFingers": "right_hand"},
    "bandai": {"joint_Root": "torso", "Hips": "torso", "Neck": "head",
               "Shoulder_L": "left_arm", "Hand_R": "right_arm", "UpperLeg_R": "right_leg",
               "Toes_L": "left_leg"},
}


def test_real_clips(real_clips):
    checked = 0
    for path in real_clips:
        sk = _read_hierarchy(path)
        hint = _side_hint(path) if path.name.startswith("manipnet") else None
        gm = default_group_map(sk, side_hint=hint)
        _assert_partition(gm, sk.num_dofs)
        g = _group_of_joint(gm, sk)
        expected = next((e for prefix, e in EXPECTED.items() if path.name.startswith(prefix)), {})
        if path.name.startswith(("cmu_indian", "cmu_martial")):
            expected = EXPECTED["cmu_60"]
        if path.name.startswith("manipnet"):
            expected = {"WRIST": f"{hint}_arm", "THUMB_CMC_FE": f"{hint}_hand",
                        "INDEX_PIP_FE": f"{hint}_hand", "PINKY_DIP_FE": f"{hint}_hand"}
        for joint, group in expected.items():
            assert g[joint] == group, (path.name, joint, g[joint])
        checked += bool(expected)
        if sk.num_joints > 17:  # full bodies: every group but maybe the hands is filled
            assert all(gm.dofs[GROUP_NAMES.index(n)] for n in GROUP_NAMES if "hand" not in n)
    assert checked == len(real_clips)


def test_hand_only_skeleton_defaults_to_right():
    spec = [("WRIST", None), ("INDEX_MCP", "WRIST"), ("INDEX_PIP_FE", "INDEX_MCP"),
            ("THUMB_CMC_FE", "WRIST")]
    sk = _skeleton(spec)
    g = _group_of_joint(default_group_map(sk), sk)
    assert g == {"WRIST": "right_arm", "INDEX_MCP": "right_hand", "INDEX_PIP_FE": "right_hand",
                 "THUMB_CMC_FE": "right_hand"}
    g = _group_of_joint(default_group_map(sk, side_hint="left"), sk)
    assert g["WRIST"] == "left_arm" and g["THUMB_CMC_FE"] == "left_hand"
    with pytest.raises(GroupMapError):
        default_group_map(sk, side_hint="up")


MIXAMO = [("mixamorig:Hips", None), ("mixamorig:Spine", "mixamorig:Hips"),
          ("mixamorig:Spine1", "mixamorig:Spine"), ("mixamorig:Neck", "mixamorig:Spine1"),
          ("mixamorig:Head", "mixamorig:Neck"),
          ("mixamorig:LeftShoulder", "mixamorig:Spine1"),
          ("mixamorig:LeftArm", "mixamorig:LeftShoulder"),
          ("mixamorig:LeftForeArm", "mixamorig:LeftArm"),
          ("mixamorig:LeftHand", "mixamorig:LeftForeArm"),
          ("mixamorig:LeftHandIndex1", "mixamorig:LeftHand"),
          ("mixamorig:LeftHandThumb2", "mixamorig:LeftHand"),
          ("mixamorig:RightUpLeg", "mixamorig:Hips"),
          ("mixamorig:RightLeg", "mixamorig:RightUpLeg"),
          ("mixamorig:RightFoot", "mixamorig:RightLeg"),
          ("mixamorig:RightToeBase", "mixamorig:RightFoot")]


def test_threejs_mixamo_names():
    sk = _skeleton(MIXAMO)
    g = _group_of_joint(default_group_map(sk), sk)
    assert g["mixamorig:Hips"] == g["mixamorig:Spine1"] == "torso"
    assert g["mixamorig:Head"] == "head"
    assert g["mixamorig:LeftArm"] == g["mixamorig:LeftHand"] == "left_arm"
    assert g["mixamorig:LeftHandIndex1"] == g["mixamorig:LeftHandThumb2"] == "left_hand"
    assert g["mixamorig:RightUpLeg"] == g["mixamorig:RightToeBase"] == "right_leg"


def test_unplaceable_joints_follow_their_parent_or_what_is_below():
    spec = [("Hips", None), ("Spine", "Hips"), ("Gadget", "Spine"), ("Bone7", "Spine"),
            ("Neck", "Bone7"), ("LeftThing", "Spine"), ("LeftWrist", "LeftThing"),
            ("LeftLeg", "Hips"), ("Widget", "LeftLeg"), ("Head", "Neck"),
            ("Shoulder_R", "Neck"), ("Hand_R", "Shoulder_R"), ("Tip", "Hand_R")]
    sk = _skeleton(spec)
    g = _group_of_joint(default_group_map(sk), sk)
    assert g["Gadget"] == "torso"  # parent's group
    assert g["Bone7"] == "torso"  # between root and neck
    assert g["LeftThing"] == "left_arm"  # a hand lies below it
    assert g["Widget"] == "left_leg"  # below a leg
    assert g["Shoulder_R"] == g["Hand_R"] == "right_arm"  # arm hung from the neck
    assert g["Tip"] == "right_hand"  # below a hand


@pytest.mark.parametrize("name, side", [
    ("LeftHip", "left"), ("rightEye", "right"), ("lShldr", "left"), ("rThumb1", "right"),
    ("LHipJoint", "left"), ("RThumb", "right"), ("lhand", "left"), ("rfemur", "right"),
    ("Hand_L", "left"), ("UpperArm_R", "right"), ("hand.r", "right"), ("L_Arm", "left"),
    ("mixamorig:LeftHandIndex1", "left"), ("lowerback", None), ("lowerneck", None),
    ("Root", None), ("RING_MCP", None), ("joint_Root", None), ("LowerLeg_L", "left"),
    ("Hips", None), ("Head", None)])
def test_name_side(name, side):
    assert name_side(name) == side


# --- GroupMap ---------------------------------------------------------------------

def test_groupmap_validate_and_json_round_trip():
    gm = GroupMap(["a", "b"], [[0, 2], [1]])
    gm.validate(3)
    assert gm.group_of_dof() == [0, 1, 0]
    again = GroupMap.from_json(gm.to_json())
    assert again == gm and again.to_json() == gm.to_json()
    assert GroupMap.from_json(json.loads(gm.to_json())) == gm
    real = default_group_map(builtin_skeleton())
    assert GroupMap.from_json(real.to_json()) == real


@pytest.mark.parametrize("gm, num_dofs, words", [
    (GroupMap(["a", "b"], [[0, 1], [1]]), 2, "both"),
    (GroupMap(["a", "b"], [[0], []]), 2, "no group"),
    (GroupMap(["a"], [[0, 5]]), 2, "not in"),
    (GroupMap(["a"], [[-1, 0, 1]]), 2, "not in"),
    (GroupMap(["a", "a"], [[0], [1]]), 2, "repeats"),
    (GroupMap(["a"], [[0], [1]]), 2, "names"),
])
def test_groupmap_validate_rejects(gm, num_dofs, words):
    with pytest.raises(GroupMapError, match=words):
        gm.validate(num_dofs)


@pytest.mark.parametrize("text", ["", "[]", '{"groups": 3}', '{"groups": [{"name": 1}]}',
                                  '{"groups": [{"name": "a", "dofs": ["0"]}]}',
                                  '{"groups": [{"name": "a", "dofs": [true]}]}'])
def test_groupmap_from_json_rejects(text):
    with pytest.raises(GroupMapError):
        GroupMap.from_json(text)


# --- override files ---------------------------------------------------------------

def _write(tmp_path: Path, data) -> Path:
    path = tmp_path / "groups.json"
    path.write_text(data if isinstance(data, str) else json.dumps(data), encoding="utf-8")
    return path


def test_override_moves_joints_and_dofs(tmp_path):
    sk = builtin_skeleton()
    path = _write(tmp_path, {"description": "fingers with the arm",
                             "groups": {"left_arm": ["LeftIndex1", "LeftIndex2"],
                                        "head": ["Hips.Yrotation"]}})
    override = load_group_override(path)
    gm = default_group_map(sk, override=override)
    _assert_partition(gm, sk.num_dofs)
    g = gm.group_of_dof()
    names = sk.dof_names
    for d, n in enumerate(names):
        if n.startswith(("LeftIndex1.", "LeftIndex2.")):
            assert gm.names[g[d]] == "left_arm"
        if n.startswith("LeftIndex3."):
            assert gm.names[g[d]] == "left_hand"  # descendants stay where they were
    assert gm.names[g[names.index("Hips.Yrotation")]] == "head"
    assert gm.names[g[names.index("Hips.Xrotation")]] == "torso"
    # The whole file object works as well as the loaded mapping.
    assert default_group_map(sk, override=json.loads(path.read_text())) == gm


def test_override_rejects_bad_names(tmp_path):
    sk = builtin_skeleton()
    path = _write(tmp_path, {"groups": {"torso": ["Hips", "Tail", "Hips.Wrotation"]}})
    with pytest.raises(GroupMapError) as info:
        default_group_map(sk, override=load_group_override(path))
    assert "Tail" in str(info.value) and "Hips.Wrotation" in str(info.value)
    assert "'Hips'" not in str(info.value)


@pytest.mark.parametrize("content, words", [
    ("{not json", "not JSON"),
    ('["torso"]', "groups"),
    ('{"groups": {"tail": ["Hips"]}}', "tail"),
    ('{"groups": {"torso": "Hips"}}', "list"),
    ('{"groups": {"torso": ["Hips"], "head": ["Hips"]}}', "both"),
    ('{"groups": {}, "extra": 1}', "extra"),
])
def test_override_file_errors(tmp_path, content, words):
    path = _write(tmp_path, content)
    with pytest.raises(GroupMapError, match=words) as info:
        load_group_override(path)
    assert str(path) in str(info.value)


def test_override_missing_file(tmp_path):
    with pytest.raises(MbmcError, match="cannot read"):
        load_group_override(tmp_path / "absent.json")


# --- property: any tree is partitioned --------------------------------------------

WORDS = ["Hips", "hip", "Spine", "chest", "Neck", "head", "Eye", "Collar", "Shoulder", "Arm",
         "ForeArm", "Elbow", "Hand", "Wrist", "Thumb", "Index", "Mid", "Ring", "Pinky",
         "Finger", "UpLeg", "Thigh", "Knee", "Shin", "Foot", "Toe", "Root", "Bone", "Joint",
         "abdomen", "lowerback", "X"]
AFFIXES = ["", "Left", "Right", "l", "r", "L", "R", "_L", "_r", "mixamorig:"]


@st.composite
def trees(draw):
    count = draw(st.integers(1, 30))
    joints = []
    for i in range(count):
        parent = -1 if i == 0 else draw(st.integers(-1 if i > 3 else 0, i - 1))
        word = draw(st.sampled_from(WORDS))
        affix = draw(st.sampled_from(AFFIXES))
        name = f"{word}{affix}{i}" if affix.startswith("_") else f"{affix}{word}{i}"
        channels = draw(st.lists(st.sampled_from(ALL_CHANNELS), max_size=6, unique=True))
        joints.append(Joint(name, parent, (0.0, 0.0, 0.0), channels))
    return Skeleton(joints)


@settings(max_examples=150, deadline=None)
@given(trees(), st.sampled_from([None, "left", "right"]))
def test_any_tree_is_partitioned(sk, side_hint):
    gm = default_group_map(sk, side_hint=side_hint)
    _assert_partition(gm, sk.num_dofs)
    _group_of_joint(gm, sk)  # every joint's DOFs stay together
