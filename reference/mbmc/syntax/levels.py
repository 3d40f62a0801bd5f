"""Profiles and levels (Annex A). Normative.

A level bounds everything a decoder must allocate or loop over; every size
or count read from a stream is checked against the level before use. A
profile says which group coding modes a decoder must support.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

# Group coding modes (7.3.3 group_mode).
MODE_POSTURE = 0
MODE_GESTURE = 1
MODE_HYBRID = 2
MODE_TRANSFORM = 3
MODE_NAMES = {MODE_POSTURE: "posture", MODE_GESTURE: "gesture", MODE_HYBRID: "hybrid",
              MODE_TRANSFORM: "transform"}

# A.1 Profiles: the set of group modes a stream of the profile may use.
PROFILES = {
    0: ("Posture", frozenset({MODE_POSTURE})),
    1: ("Model", frozenset({MODE_POSTURE, MODE_GESTURE})),
    2: ("Full", frozenset({MODE_POSTURE, MODE_GESTURE, MODE_HYBRID, MODE_TRANSFORM})),
}

# Largest hybrid transform size in every level: the DCT basis tables (Annex B)
# are defined for N = 1 .. MAX_TRANSFORM_SIZE (a hybrid segment of lag r uses N = r + 1).
MAX_TRANSFORM_SIZE = 65


@dataclass(frozen=True)
class Level:
    """A.2 Level limits. Names are those used in the spec's tables."""

    level: int
    MaxDofs: int
    MaxGroups: int
    MaxPostureEntries: int
    MaxGestureEntries: int
    MaxGestureLength: int
    MaxLagBits: int
    MaxFrames: int
    MaxUnitSize: int
    MaxSegmentsPerUnit: int
    MaxCoeffs: int
    MaxBlendLength: int
    MaxTableSamples: int
    MaxJoints: int
    MaxGroupSkew: int   # how far (frames) one group's coded frames may run ahead of another's
    MaxIndexPoints: int   # random access points an index unit lists

    def limits(self) -> dict[str, int]:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "level"}


LEVELS = {
    1: Level(1, MaxDofs=64, MaxGroups=8, MaxPostureEntries=256, MaxGestureEntries=64,
             MaxGestureLength=32, MaxLagBits=6, MaxFrames=1 << 16, MaxUnitSize=1 << 16,
             MaxSegmentsPerUnit=4096, MaxCoeffs=4, MaxBlendLength=16, MaxTableSamples=1 << 18,
             MaxJoints=64, MaxGroupSkew=1 << 11, MaxIndexPoints=1 << 12),
    2: Level(2, MaxDofs=192, MaxGroups=16, MaxPostureEntries=1024, MaxGestureEntries=256,
             MaxGestureLength=64, MaxLagBits=8, MaxFrames=1 << 20, MaxUnitSize=1 << 20,
             MaxSegmentsPerUnit=1 << 16, MaxCoeffs=8, MaxBlendLength=32, MaxTableSamples=1 << 21,
             MaxJoints=128, MaxGroupSkew=1 << 13, MaxIndexPoints=1 << 14),
    3: Level(3, MaxDofs=512, MaxGroups=32, MaxPostureEntries=4096, MaxGestureEntries=1024,
             MaxGestureLength=64, MaxLagBits=10, MaxFrames=1 << 24, MaxUnitSize=1 << 24,
             MaxSegmentsPerUnit=1 << 16, MaxCoeffs=8, MaxBlendLength=64, MaxTableSamples=1 << 23,
             MaxJoints=256, MaxGroupSkew=1 << 15, MaxIndexPoints=1 << 16),
}

# 7.2 Sample range: every decoded sample is representable by a signed
# integer with SAMPLE_BITS bits.
SAMPLE_BITS = 24
SAMPLE_MIN = -(1 << (SAMPLE_BITS - 1))
SAMPLE_MAX = (1 << (SAMPLE_BITS - 1)) - 1
