"""Encoder parameters (informative) with their documented defaults."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import ParameterError
from ..syntax.levels import LEVELS, MODE_GESTURE, MODE_HYBRID, MODE_POSTURE, MODE_TRANSFORM
from .gesture_coder import DEFAULT_TABLE_THRESHOLD, DEFAULT_THRESHOLD
from .gesture_segmentation import GestureSegmentationParams
from .hybrid_coder import DEFAULT_BLEND, DEFAULT_COEFFS, DEFAULT_QUALITY
from .posture_coder import DEFAULT_DISTANCE, DEFAULT_TABLE_DISTANCE
from .rdoq import DEFAULT_MU

MODES = {"posture": MODE_POSTURE, "gesture": MODE_GESTURE, "hybrid": MODE_HYBRID,
         "transform": MODE_TRANSFORM}
DEFAULT_QP = 40
DEFAULT_BLOCK = 32
DEFAULT_RAP_INTERVAL = 10.0  # files; against none, 10 s costs +5.0 % BD-rate and 2 s +51.2 % (Annex G.8)


@dataclass
class EncoderParams:
    #: Mode of every group not named in group_modes.
    mode: str = "transform"
    #: Per-group modes by group name; the key "default" replaces ``mode``.
    group_modes: dict[str, str] = field(default_factory=dict)
    #: Coding frame rate (the seed codes at 30 Hz); None keeps the input rate.
    frame_rate: float | None = 30.0
    #: Posture segmentation distance d of (8-1), in DOF units (degrees).
    distance: float = DEFAULT_DISTANCE
    #: Posture table spacing d of (8-11), in length units, before fitting to max_posture_entries.
    table_distance: float = DEFAULT_TABLE_DISTANCE
    max_posture_entries: int = 256
    #: Gesture threshold e: mean weighted squared error (deg^2) above which a segment falls back.
    threshold: float = DEFAULT_THRESHOLD
    gesture_table_threshold: float = DEFAULT_TABLE_THRESHOLD
    max_gesture_entries: int = 64
    gesture_length: int = 30
    segmentation: GestureSegmentationParams = field(default_factory=GestureSegmentationParams)
    #: Hybrid groups cut their gesture segments at most this long (frames at 30 Hz): three DCT
    #: coefficients follow half a second of motion, not a whole one.
    hybrid_max_length: int = 16
    #: Largest lag is 2^lag_bits frames.
    lag_bits: int = 6
    #: Hybrid: coefficients kept per DOF, quality 0..100, blend length in frames.
    coefficients: int = DEFAULT_COEFFS
    quality: float = DEFAULT_QUALITY
    blend_length: int = DEFAULT_BLEND
    #: Level to declare; None picks the lowest level the stream fits.
    level: int | None = None
    #: Open-ended (live) stream: no frame count, units of at most unit_frames frames.
    live: bool = False
    unit_frames: int = 30
    #: File streams: frames per segment_data unit, so groups stay within MaxGroupSkew.
    file_unit_frames: int = 1024
    #: Reference given tables by hash instead of embedding them.
    reference_tables: bool = False
    include_skeleton: bool = True
    #: Transform mode: base qp (8 per octave of step), block length, dead zone.
    qp: int = DEFAULT_QP
    block: int = DEFAULT_BLOCK
    deadzone: float = 0.12
    rdoq: float = DEFAULT_MU    # > 0: RDOQ with this lambda / step^2 (encoder.rdoq); 0: the dead zone
    split: float = DEFAULT_MU   # > 0: blocks split in halves (down to 8 frames) where D + split * R is lower
    skeleton_rd: float = DEFAULT_MU   # > 0: offsets as precise as D + skeleton_rd * R chooses (skeleton_precision); 0: exact
    #: Transform: blocks may be predicted from the group's own past motion (long-term prediction, 8.8.4).
    ltp: bool = True
    #: Transform: blocks may be predicted from the named layout's dictionary (8.8.5); off, the encoder
    #: does not search it (every dict_flag 0), which is several times faster with a large dictionary.
    dictionary: bool = True
    #: Seconds between random access points (transform groups); 0: only at frame 0.
    rap_interval: float = DEFAULT_RAP_INTERVAL
    #: File streams: an index unit listing the random access points after frame 0 (6.9).
    index: bool = True
    #: A layout (6.3.1) to name by hash instead of carrying: its qp offsets and defaults are used.
    #: A tuple of them: the encoder names the one the clip's skeleton costs least (encode.named_layout).
    layout: object | None = None

    def check(self) -> None:
        def bad(msg: str) -> ParameterError:
            return ParameterError(msg)
        for name in [self.mode, *self.group_modes.values()]:
            if name not in MODES:
                raise bad(f"unknown mode {name!r}; choose posture, gesture, hybrid or transform")
        checks = [
            (self.distance > 0, f"--distance must be > 0, got {self.distance}"),
            (self.table_distance > 0, f"--table-distance must be > 0, got {self.table_distance}"),
            (1 <= self.max_posture_entries <= 4096, "max posture entries must be 1..4096"),
            (self.threshold >= 0, f"--threshold must be >= 0, got {self.threshold}"),
            (1 <= self.max_gesture_entries <= 1024, "max gesture entries must be 1..1024"),
            (2 <= self.gesture_length <= 64, "gesture length must be 2..64"),
            (1 <= self.lag_bits <= 10, f"lag bits must be 1..10, got {self.lag_bits}"),
            (1 <= self.coefficients <= 8, f"--coefficients must be 1..8, got {self.coefficients}"),
            (0 <= self.quality <= 100, f"--quality must be 0..100, got {self.quality}"),
            (0 <= self.blend_length <= 64, f"--blend must be 0..64, got {self.blend_length}"),
            (self.level is None or self.level in LEVELS, f"--level must be one of {sorted(LEVELS)}"),
            (self.unit_frames >= 1, "--unit-frames must be >= 1"),
            (2 <= self.hybrid_max_length <= 64, "hybrid segment length must be 2..64"),
            (self.frame_rate is None or self.frame_rate > 0, "--frame-rate must be > 0"),
            (0 <= self.qp <= 127, f"--qp must be 0..127, got {self.qp}"),
            (self.block in (4, 8, 16, 32), f"--block must be 4, 8, 16 or 32, got {self.block}"),
            (0 <= self.deadzone < 0.5, f"dead zone must be in [0, 0.5), got {self.deadzone}"),
            (self.rdoq >= 0 and self.split >= 0, f"--rdoq and --split must be >= 0, got {self.rdoq}, {self.split}"),
            (self.rap_interval >= 0, f"--rap-interval must be >= 0 seconds, got {self.rap_interval}"),
            (self.skeleton_rd >= 0, f"--skeleton-rd must be >= 0, got {self.skeleton_rd}"),
        ]
        for ok, msg in checks:
            if not ok:
                raise bad(msg)

    def mode_of(self, group_name: str) -> int:
        from .prepare import ROOT_GROUP
        if group_name in self.group_modes:
            return MODES[self.group_modes[group_name]]
        default = MODES[self.group_modes.get("default", self.mode)]
        # A table of joint positions cannot hold where the figure walks to (prepare.py).
        if group_name == ROOT_GROUP and default not in (MODE_HYBRID, MODE_TRANSFORM):
            return MODE_HYBRID
        return default


def parse_group_modes(text: str) -> dict[str, str]:
    """``torso=hybrid,default=gesture`` -> {"torso": "hybrid", "default": "gesture"}."""
    out = {}
    for item in filter(None, (p.strip() for p in text.split(","))):
        name, sep, mode = item.partition("=")
        if not sep or not name or mode not in MODES:
            raise ParameterError(f"--group-modes: {item!r} is not GROUP=posture|gesture|hybrid|transform")
        out[name.strip()] = mode.strip()
    return out
