"""Motion: a skeleton, a frame rate and a frames x DOFs array of values."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .skeleton import Skeleton


@dataclass
class Motion:
    """Values are in file units: rotations in degrees, positions in
    ``length_unit`` (whatever the BVH uses; ``"cm"``, ``"inch"``, ``"unit"``).
    ``values`` has shape (frames, skeleton.num_dofs), dtype float64."""

    skeleton: Skeleton
    frame_rate: float
    values: np.ndarray
    length_unit: str = "unit"
    name: str = ""

    def __post_init__(self) -> None:
        self.values = np.asarray(self.values, dtype=np.float64)
        if self.values.ndim != 2 or self.values.shape[1] != self.skeleton.num_dofs:
            raise ParameterError(f"values shape {self.values.shape} does not match "
                             f"{self.skeleton.num_dofs} DOFs")

    @property
    def num_frames(self) -> int:
        return self.values.shape[0]

    @property
    def duration(self) -> float:
        return self.num_frames / self.frame_rate

    @property
    def dof_names(self) -> list[str]:
        return self.skeleton.dof_names

    @property
    def dof_units(self) -> list[str]:
        return ["deg" if r else self.length_unit for r in self.skeleton.dof_is_rotation]
