"""Tables the encoder codes against (informative), tied to one coding layout.

A TableSet holds, per group name, integer posture entries (M, K) and
gesture entries (M, L, K), plus the layout signature they were trained on:
DOF names, kinds and steps, and the group map. Tables of another layout are
refused with a message that names the first difference.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import SkeletonMismatchError


@dataclass(frozen=True)
class LayoutSignature:
    dof_names: tuple[str, ...]
    dof_kinds: tuple[int, ...]
    dof_steps: tuple[tuple[int, int], ...]
    group_names: tuple[str, ...]
    group_dofs: tuple[tuple[int, ...], ...]

    @classmethod
    def of(cls, prepared) -> "LayoutSignature":
        return cls(tuple(prepared.motion.dof_names), tuple(prepared.kinds), tuple(prepared.steps),
                   tuple(prepared.group_names), tuple(tuple(g) for g in prepared.group_dofs))

    def difference(self, other: "LayoutSignature") -> str | None:
        if len(self.dof_names) != len(other.dof_names):
            return f"{len(self.dof_names)} DOFs against {len(other.dof_names)}"
        for i, (a, b) in enumerate(zip(self.dof_names, other.dof_names)):
            if a != b:
                return f"DOF {i} is {a!r} against {b!r}"
        if self.dof_kinds != other.dof_kinds:
            return "DOF kinds (rotation/translation) differ"
        if self.dof_steps != other.dof_steps:
            i = next(i for i, (a, b) in enumerate(zip(self.dof_steps, other.dof_steps)) if a != b)
            return f"quantisation step of DOF {self.dof_names[i]!r} differs"
        if self.group_names != other.group_names:
            return f"groups {list(self.group_names)} against {list(other.group_names)}"
        for name, a, b in zip(self.group_names, self.group_dofs, other.group_dofs):
            if a != b:
                return f"group {name!r} holds different DOFs"
        return None

    def check(self, other: "LayoutSignature", what: str) -> None:
        diff = self.difference(other)
        if diff:
            raise SkeletonMismatchError(f"{what} belong to another skeleton or group map: {diff}")


@dataclass
class TableSet:
    signature: LayoutSignature
    posture: dict[str, np.ndarray] = field(default_factory=dict)   # name -> (M, K) int64
    gesture: dict[str, np.ndarray] = field(default_factory=dict)   # name -> (M, L, K) int64
