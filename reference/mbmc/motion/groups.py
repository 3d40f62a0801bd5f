"""DOF groups: the seed's "i th group" (section 8.2), eight per figure.

Segmentation, posture tables and gesture tables all work per group, so every
DOF of a skeleton belongs to exactly one group. The eight canonical groups are
always present, in this order (a group may be empty, for example the hand
groups of a skeleton without fingers)::

    torso, head, left_arm, right_arm, left_hand, right_hand, left_leg, right_leg

``default_group_map`` derives the map from joint names *and* topology, so it
works on the skeleton families seen in practice (CMU Daz- and 3dsMax-friendly
cgspeed conversions, Bandai Namco, ManipNet hand-only, Mixamo / three.js,
ASF-style names). The rules, in the order they are applied:

1. Each joint gets a *kind* from its name: ``finger`` (thumb, index, middle,
   ring, pinky, finger...), ``hand`` (hand, wrist, palm), ``arm`` (collar,
   clavicle, shoulder, arm, elbow...), ``leg`` (thigh, upleg, knee, shin, foot,
   toe, buttock, a *sided* hip such as ``LeftHip``...), ``head`` (neck, head,
   eye, jaw) or ``torso`` (root, hips, an unsided ``hip``, pelvis, spine, chest,
   abdomen, back). Name matching ignores case and a ``namespace:`` prefix.
2. Topology overrides names: every descendant of a hand joint is a finger,
   except that a hand-named joint directly continuing the hand chain (CMU's
   ``LeftWrist`` -> ``lhand``) stays hand; every descendant of a leg joint is
   leg; a descendant of an arm joint is arm unless it is hand or finger; a
   descendant of a head joint is head unless it starts an arm chain (arms
   hung from the neck in some ASF conversions).
3. A joint whose name says nothing, hanging from the torso, takes the kind of
   what lies below it: torso if a head joint is below (the joints between root
   and neck), else arm if a hand/arm joint is below, else leg if a leg joint is.
   Otherwise it goes to the group of its parent; an unplaceable root is torso.
4. Kinds map to groups: torso -> ``torso``, head -> ``head``, arm and hand ->
   ``<side>_arm`` (the wrist/hand joint itself is arm), finger ->
   ``<side>_hand``, leg -> ``<side>_leg``.
5. The side of a limb joint comes from its own name (``left``/``right``
   anywhere; ``L``/``l``/``R``/``r`` prefix as in ``LHipJoint``, ``lShldr``,
   ``rhand``, ``L_Arm``; ``_L``/``.r`` suffix as in ``Hand_L``), else from its
   parent limb joint, else from ``side_hint``, else ``right``. This makes a
   hand-only skeleton (ManipNet: root ``WRIST`` and finger joints, no body)
   come out as wrist (all 6 root channels) in ``<side>_arm`` and the fingers in
   ``<side>_hand``; its names carry no side, so pass ``side_hint`` (the file
   name usually tells).
6. An explicit override (``load_group_override``) then moves the joints or
   DOFs it names; nothing else moves (descendants are not dragged along).

Within each group the DOFs are listed in ascending skeleton DOF order.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import MbmcError
from .skeleton import Skeleton

GROUP_NAMES = ("torso", "head", "left_arm", "right_arm",
               "left_hand", "right_hand", "left_leg", "right_leg")

SIDES = ("left", "right")


class GroupMapError(MbmcError):
    """A group map or group override is malformed or does not fit the skeleton."""


@dataclass
class GroupMap:
    """Group names and, per group, the DOF indices (skeleton DOF order)."""

    names: list[str]
    dofs: list[list[int]]

    def validate(self, num_dofs: int) -> None:
        """Raise GroupMapError unless every DOF 0..num_dofs-1 is in exactly one group."""
        if len(self.names) != len(self.dofs):
            raise GroupMapError(f"group map has {len(self.names)} names but "
                                f"{len(self.dofs)} DOF lists")
        if len(set(self.names)) != len(self.names):
            raise GroupMapError(f"group map repeats a group name: {self.names}")
        owner: dict[int, str] = {}
        for name, dofs in zip(self.names, self.dofs):
            for d in dofs:
                if not isinstance(d, int) or isinstance(d, bool) or not 0 <= d < num_dofs:
                    raise GroupMapError(f"group {name!r}: DOF index {d!r} is not in "
                                        f"0..{num_dofs - 1}")
                if d in owner:
                    raise GroupMapError(f"DOF {d} is in both group {owner[d]!r} and {name!r}")
                owner[d] = name
        missing = [d for d in range(num_dofs) if d not in owner]
        if missing:
            raise GroupMapError(f"DOFs {_abbrev(missing)} belong to no group")

    def group_of_dof(self) -> list[int]:
        """Group index of every DOF, in DOF order (the map must be valid)."""
        num_dofs = sum(len(d) for d in self.dofs)
        self.validate(num_dofs)
        result = [0] * num_dofs
        for g, dofs in enumerate(self.dofs):
            for d in dofs:
                result[d] = g
        return result

    def joints(self, skeleton: Skeleton) -> list[list[int]]:
        """Joint indices per group: a joint is listed where any of its DOFs is."""
        dof_joint = skeleton.dof_joint
        return [sorted({int(dof_joint[d]) for d in dofs}) for dofs in self.dofs]

    def to_json(self) -> str:
        """Canonical JSON text (compact, fixed key order) - stable enough to hash."""
        data = {"groups": [{"name": n, "dofs": list(d)} for n, d in zip(self.names, self.dofs)]}
        return json.dumps(data, separators=(",", ":"))

    @classmethod
    def from_json(cls, data: str | Mapping) -> GroupMap:
        """Inverse of ``to_json``; accepts the text or the already parsed object.

        Only the shape is checked here; call ``validate(num_dofs)`` against the
        skeleton the map is meant for.
        """
        if isinstance(data, str):
            try:
                data = json.loads(data)
            except json.JSONDecodeError as exc:
                raise GroupMapError(f"group map is not JSON: {exc}") from None
        groups = data.get("groups") if isinstance(data, Mapping) else None
        if not isinstance(groups, list):
            raise GroupMapError('group map JSON needs a "groups" list')
        names, dofs = [], []
        for i, g in enumerate(groups):
            if not (isinstance(g, Mapping) and isinstance(g.get("name"), str)
                    and isinstance(g.get("dofs"), list)
                    and all(isinstance(d, int) and not isinstance(d, bool) for d in g["dofs"])):
                raise GroupMapError(f'group map JSON: group {i} needs a string "name" '
                                    f'and an integer list "dofs"')
            names.append(g["name"])
            dofs.append(list(g["dofs"]))
        return cls(names, dofs)


# --- joint names ---------------------------------------------------------

# First match wins, so the more specific kinds come first
# ("LeftHandIndex1" is a finger, "LeftForeArm" an arm, "LeftHip" a leg).
_KIND_WORDS = (
    ("finger", ("thumb", "index", "middle", "ring", "pinky", "pinkie", "little",
                "finger", "carpal")),
    ("hand", ("hand", "wrist", "palm")),
    ("arm", ("collar", "clavicle", "shoulder", "shldr", "scapula", "humerus",
             "radius", "ulna", "elbow", "arm")),
    ("leg", ("thigh", "upleg", "leg", "femur", "tibia", "knee", "shin", "calf",
             "ankle", "heel", "foot", "toe", "buttock")),
    ("head", ("neck", "head", "eye", "jaw", "skull", "nose")),
    ("torso", ("root", "hips", "hip", "pelvis", "spine", "chest", "thorax",
               "abdomen", "back", "torso", "waist", "belly", "body")),
)
_MID_FINGER = re.compile(r"^mid\d*$")  # Daz "rMid1" (after the side prefix)
_LIMB_WORDS = tuple(w for kind, words in _KIND_WORDS if kind != "torso"
                    for w in words) + ("hip",)
_PREFIX_SEPARATED = re.compile(r"^([lr])[_.\-\s]", re.IGNORECASE)   # L_Arm, r.hand
_PREFIX_CAMEL_LOWER = re.compile(r"^([lr])(?=[A-Z])")              # lShldr, rThumb1
_PREFIX_CAMEL_UPPER = re.compile(r"^([LR])(?=[A-Z][a-z])")          # LHipJoint, LThumb
_SUFFIX = re.compile(r"[_.\-\s]([lr])(?:[_.\-\s]?\d*)$", re.IGNORECASE)  # Hand_L, hand.r


def _base_name(name: str) -> str:
    """The name without a ``namespace:`` prefix (``mixamorig:Hips``)."""
    return name.rsplit(":", 1)[-1]


def name_side(name: str) -> str | None:
    """``"left"``, ``"right"`` or None, from a joint name alone."""
    base = _base_name(name)
    lower = base.lower()
    hits = [(lower.find(w), w) for w in SIDES if w in lower]
    if hits:
        return min(hits)[1]
    for pattern in (_PREFIX_SEPARATED, _PREFIX_CAMEL_LOWER, _PREFIX_CAMEL_UPPER, _SUFFIX):
        m = pattern.search(base)
        if m:
            return "left" if m.group(1).lower() == "l" else "right"
    # All-lowercase ASF style: "lhand", "rfemur", "ltoes" (but not "lowerback", "root").
    if lower[:1] in ("l", "r") and lower[1:].startswith(_LIMB_WORDS):
        return "left" if lower[0] == "l" else "right"
    return None


def name_kind(name: str) -> str | None:
    """The body-part kind a joint name suggests, or None (see rule 1)."""
    lower = _base_name(name).lower()
    for side in SIDES:
        lower = lower.replace(side, " ")
    for kind, words in _KIND_WORDS:
        for word in words:
            if word in lower:
                if word == "hip":  # "LeftHip" is a leg, the unsided "hip" root is torso
                    return "leg" if name_side(name) else "torso"
                return kind
    stripped = re.sub(r"^[lr](?=[A-Z])", "", _base_name(name)).lower()
    return "finger" if _MID_FINGER.match(stripped) else None


# --- topology -------------------------------------------------------------

def _joint_kinds(skeleton: Skeleton) -> list[str]:
    """Kind of every joint after the topological rules 2 and 3."""
    words = [name_kind(j.name) for j in skeleton.joints]
    below = _kinds_below(skeleton, words)
    kinds: list[str] = []
    for i, joint in enumerate(skeleton.joints):
        parent = kinds[joint.parent] if joint.parent >= 0 else None
        kinds.append(_kind_under(parent, words[i], below[i]))
    return kinds


def _kind_under(parent: str | None, word: str | None, below: set[str]) -> str:
    """Rule 2 (topology beats names) and rule 3 (unnamed joints)."""
    if parent == "hand":
        return "hand" if word == "hand" else "finger"
    if parent == "finger":
        return "finger"
    if parent == "leg":
        return "leg"
    if parent == "arm":
        return word if word in ("hand", "finger") else "arm"
    if parent == "head":
        return word if word in ("arm", "hand", "finger") else "head"
    if word is not None:
        return word
    if "head" in below:  # on the way from the root to the neck, even if arms hang below
        return "torso"
    if below & {"arm", "hand"}:
        return "arm"
    if "leg" in below:
        return "leg"
    return parent or "torso"


def _kinds_below(skeleton: Skeleton, words: list[str | None]) -> list[set[str]]:
    """Name kinds found among each joint's descendants (parents precede children)."""
    below: list[set[str]] = [set() for _ in skeleton.joints]
    for i in range(skeleton.num_joints - 1, -1, -1):
        parent = skeleton.joints[i].parent
        if parent >= 0:
            below[parent] |= below[i]
            if words[i] is not None:
                below[parent].add(words[i])
    return below


def _joint_sides(skeleton: Skeleton, kinds: list[str], side_hint: str | None) -> list[str | None]:
    """Rule 5: side of every limb joint (None for torso and head)."""
    sides: list[str | None] = []
    for joint, kind in zip(skeleton.joints, kinds):
        if kind in ("torso", "head"):
            sides.append(None)
            continue
        parent_side = sides[joint.parent] if joint.parent >= 0 else None
        sides.append(name_side(joint.name) or parent_side or side_hint or "right")
    return sides


def _group_name(kind: str, side: str | None) -> str:
    if kind in ("torso", "head"):
        return kind
    part = {"arm": "arm", "hand": "arm", "finger": "hand", "leg": "leg"}[kind]
    return f"{side}_{part}"


# --- the map --------------------------------------------------------------

def default_group_map(skeleton: Skeleton, *, override: Mapping | None = None,
                      side_hint: str | None = None) -> GroupMap:
    """The eight-group map of ``skeleton`` (rules in the module docstring).

    ``override`` is what ``load_group_override`` returns (group name -> joint
    or ``Joint.Channel`` names), or the whole ``{"groups": {...}}`` object.
    ``side_hint`` (``"left"``/``"right"``) sides limbs whose names do not.
    """
    if side_hint not in (None, *SIDES):
        raise GroupMapError(f"side_hint must be 'left', 'right' or None, not {side_hint!r}")
    kinds = _joint_kinds(skeleton)
    sides = _joint_sides(skeleton, kinds, side_hint)
    joint_group = [GROUP_NAMES.index(_group_name(k, s)) for k, s in zip(kinds, sides)]
    dof_group = [joint_group[int(j)] for j in skeleton.dof_joint]
    if override is not None:
        _apply_override(skeleton, dof_group, _override_groups(override, "override"))
    dofs: list[list[int]] = [[] for _ in GROUP_NAMES]
    for d, g in enumerate(dof_group):
        dofs[g].append(d)
    group_map = GroupMap(list(GROUP_NAMES), dofs)
    group_map.validate(skeleton.num_dofs)
    return group_map


def side_hint_from_name(name: str) -> str | None:
    """A hand-only capture names its side in the file name, not its joints."""
    lowered = name.lower()
    found = [side for side in SIDES if side in lowered]
    return found[0] if len(found) == 1 else None


def load_group_override(path: str | Path) -> dict[str, list[str]]:
    """Read an override file ``{"groups": {"torso": ["Hips", ...], ...}}``.

    Names are joint names (all channels of the joint) or ``Joint.Channel`` DOF
    names; they are checked against a skeleton when the override is applied.
    """
    where = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise GroupMapError(f"cannot read group override: {exc}", path=where) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise GroupMapError(f"not JSON: line {exc.lineno} column {exc.colno}: {exc.msg}",
                            path=where) from None
    if not isinstance(data, dict) or "groups" not in data:
        raise GroupMapError('group override must be a JSON object with a "groups" key',
                            path=where)
    extra = sorted(set(data) - {"groups", "description"})
    if extra:
        raise GroupMapError(f"unknown top-level keys {extra} (allowed: groups, description)",
                            path=where)
    return _override_groups(data, where)


def _override_groups(override: Mapping, where: str) -> dict[str, list[str]]:
    """Check the shape of an override; returns group name -> names."""
    groups = override["groups"] if "groups" in override else override
    if not isinstance(groups, Mapping):
        raise GroupMapError('"groups" must map group names to lists of names', path=where)
    unknown = sorted(str(g) for g in groups if g not in GROUP_NAMES)
    if unknown:
        raise GroupMapError(f"unknown group names {unknown}; groups are {list(GROUP_NAMES)}",
                            path=where)
    result: dict[str, list[str]] = {}
    seen: dict[str, str] = {}
    for group, names in groups.items():
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise GroupMapError(f"group {group!r}: expected a list of joint or DOF names",
                                path=where)
        for n in names:
            if n in seen and seen[n] != group:
                raise GroupMapError(f"{n!r} is listed in both {seen[n]!r} and {group!r}",
                                    path=where)
            seen[n] = group
        result[group] = list(names)
    return result


def _apply_override(skeleton: Skeleton, dof_group: list[int],
                    groups: dict[str, list[str]]) -> None:
    """Move the named joints / DOFs into their groups, in place."""
    joint_dofs: dict[str, list[int]] = {}
    for d, j in enumerate(skeleton.dof_joint):
        joint_dofs.setdefault(skeleton.joints[int(j)].name, []).append(d)
    for j in skeleton.joints:
        joint_dofs.setdefault(j.name, [])
    dof_index = {name: d for d, name in enumerate(skeleton.dof_names)}
    unknown = [n for names in groups.values() for n in names
               if n not in joint_dofs and n not in dof_index]
    if unknown:
        raise GroupMapError(f"group override names {sorted(set(unknown))} are neither joints "
                            f"nor Joint.Channel DOFs of this skeleton")
    for group, names in groups.items():
        g = GROUP_NAMES.index(group)
        for n in names:
            for d in joint_dofs.get(n, [dof_index.get(n)]):
                dof_group[d] = g


def _abbrev(values: Sequence[int], limit: int = 10) -> str:
    shown = ", ".join(str(v) for v in values[:limit])
    return f"[{shown}{', ...' if len(values) > limit else ''}] ({len(values)})"
