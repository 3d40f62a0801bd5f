"""The CTC's configurations: each is a name, a list of knob values (low rate to
high) and an encode function ``(clip, knob) -> Coded``.

Adding one is a few lines::

    @register("transform", knobs=(40, 34, 28, 22, 16, 10))
    def transform(clip, qp):
        result = encode(clip.motion, EncoderParams(mode="transform", qp=qp))
        return mbmc_coded(result)

Rules the measurement relies on (:mod:`.measure` checks the shape):

* the reconstruction is in the clip's DOF units (degrees, file length units)
  at the coded instants, ``clip.frames`` rows;
* the rate counts every byte of the stream (``Coded.stream``: header,
  payload, embedded tables); a coder that has no stream format gives
  ``bits`` instead and says so in ``rate_note``;
* a table or model file the stream references by hash goes into
  ``side_bytes``, reported separately as a one-time cost;
* trained state comes from ``clip.training_clips()``, never the coded clip.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any, Callable

import numpy as np

from ..errors import ParameterError

ANCHOR = "dct16"


@dataclass
class Coded:
    """What a configuration returns for one clip at one knob value."""

    reconstruction: np.ndarray        # (clip.frames, DOFs), DOF units
    stream: bytes | None = None       # the whole stream, when there is one
    bits: int | None = None           # otherwise the bits counted
    side_bytes: int = 0               # one-time table/model file bytes (referenced by hash)
    skeleton: object = None           # the decoded skeleton, when it is not the clip's own

    @property
    def rate_bits(self) -> int:
        if self.stream is not None:
            return 8 * len(self.stream)
        if self.bits is None:
            raise ParameterError("a configuration returned neither a stream nor a bit count")
        return int(self.bits)


@dataclass(frozen=True)
class Config:
    name: str
    knobs: tuple                      # low rate to high
    encode: Callable[[Any, Any], Coded]
    knob_name: str = "knob"
    rate_note: str = "whole stream"   # what the rate counts, for the report
    description: str = ""

    def quick_knobs(self, count: int = 4) -> tuple:
        """``count`` knob values spread over the list, both ends included."""
        if len(self.knobs) <= count:
            return tuple(self.knobs)
        picks = np.rint(np.linspace(0, len(self.knobs) - 1, count)).astype(int)
        return tuple(self.knobs[i] for i in picks)


REGISTRY: dict[str, Config] = {}
ABLATION_PREFIX = "abl_"   # configurations a plain run leaves out


def register(name: str, knobs, *, knob_name: str = "knob", rate_note: str = "whole stream",
             description: str = "") -> Callable:
    """Decorator: add ``fn(clip, knob) -> Coded`` to the registry as ``name``."""
    def wrap(fn):
        REGISTRY[name] = Config(name, tuple(knobs), fn, knob_name, rate_note, description or (fn.__doc__ or "").strip())
        return fn
    return wrap


def unregister(name: str) -> None:
    REGISTRY.pop(name, None)


def select(names=None) -> list[Config]:
    """The named configurations (the anchor always first), or all but the ablations
    (Annex G.8, ``tools/ablation.py``)."""
    names = [n for n in REGISTRY if not n.startswith(ABLATION_PREFIX)] if not names else \
        [ANCHOR, *[n for n in names if n != ANCHOR]]
    unknown = [n for n in names if n not in REGISTRY]
    if unknown:
        raise ParameterError(f"unknown configuration(s) {', '.join(unknown)}; known: {', '.join(REGISTRY)}")
    return [REGISTRY[n] for n in names]


def knob_label(config: Config, knob) -> str:
    if isinstance(knob, dict):
        return " ".join(f"{k}={v:g}" for k, v in knob.items())
    return f"{config.knob_name}={knob:g}" if isinstance(knob, (int, float)) else f"{config.knob_name}={knob}"


def mbmc_coded(result) -> Coded:
    """An MBMC ``EncodeResult`` as a Coded: the whole stream, the decoder's output
    dequantised, posed on the stream's own skeleton, and any table file it
    references by hash as a side cost."""
    from ..metrics import dequantise
    # TableLibrary.tables: hash -> (unit type, payload); a table file adds a few
    # bytes of unit header per table, not counted here.
    side = sum(len(payload) for _, payload in result.library.tables.values())
    return Coded(dequantise(result.reconstruction, result.prepared.steps), stream=result.stream,
                 side_bytes=side, skeleton=result.decoded_skeleton)


# -- the anchor ---------------------------------------------------------------------
# Quantiser steps in degrees (translations: the same number in cm), coarse to fine.
ANCHOR_Q = (64.0, 16.0, 4.0, 1.0, 0.25, 0.0625)


@register(ANCHOR, ANCHOR_Q, knob_name="q", rate_note="payload only (credited no header)")
def dct16(clip, q: float) -> Coded:
    """MPEG-4-BAP-like 16-frame DCT of mbmc.baselines.waveform on the reference
    signal (rotations unwrapped by whole turns, nothing else); payload bits only."""
    from ..baselines.waveform import WaveformParams, encode_waveform
    from ..motion.signal import unwrap_angles
    rotation = clip.reference.skeleton.dof_is_rotation
    values = unwrap_angles(clip.reference.values, rotation)
    coded = encode_waveform(values, rotation, WaveformParams(q, translation_q=q / clip.length_unit_cm))
    return Coded(coded.reconstruction, bits=coded.bits)


# -- MBMC as it is today ----------------------------------------------------------------
# (quality, coefficients): the quality alone barely moves hybrid at K = 3
# (issue 12), so the sweep raises K too.
HYBRID_KNOBS = ({"Q": 0, "K": 1}, {"Q": 20, "K": 2}, {"Q": 20, "K": 3}, {"Q": 50, "K": 4},
                {"Q": 80, "K": 6}, {"Q": 100, "K": 8})


@register("hybrid", HYBRID_KNOBS, knob_name="QK")
def hybrid(clip, knob: dict) -> Coded:
    """Every group in hybrid mode through the public encoder API (as `mbmc encode
    --mode hybrid --quality Q --coefficients K`); hybrid needs no tables."""
    from ..encoder.encode import encode
    from ..encoder.params import EncoderParams
    params = EncoderParams(mode="hybrid", quality=knob["Q"], coefficients=knob["K"])
    return mbmc_coded(encode(clip.motion, params))


# -- transform mode ---------------------------------------------------------------------
# qp, coarse to fine: 10 qp steps are 2^(10/8) = 2.4x in step size.
TRANSFORM_QP = (82, 72, 62, 52, 42, 32, 22, 12)
LAYOUT_TRAINING_CLIPS = 24   # training clips the family layout's weights and defaults are taken from
_LAYOUTS: dict[tuple, object] = {}
_SKELETONS: dict = {}


@register("transform", TRANSFORM_QP, knob_name="qp")
def transform(clip, qp: int) -> Coded:
    """The default encoder with an empty layout library (`mbmc encode IN --qp QP --layout
    none`): transform mode, the layout carried in the header, a random access point every 10 s."""
    from ..encoder.encode import encode
    from ..encoder.params import EncoderParams
    return mbmc_coded(encode(clip.motion, EncoderParams(mode="transform", qp=qp)))


@register("transform_layout", TRANSFORM_QP, knob_name="qp",
          rate_note="whole stream; the family layout file, named by hash, is a one-time side cost")
def transform_layout(clip, qp: int) -> Coded:
    """As `transform`, with the skeleton family's layout file (`mbmc layout` on training
    clips, one layout per actor) given to `mbmc encode --layout`: the stream names the
    layout nearest its skeleton by hash, and the header drops to tens of bytes."""
    from ..encoder.encode import encode
    from ..encoder.params import EncoderParams
    layouts = family_layouts(clip)
    return layouts_coded(encode(clip.motion, EncoderParams(mode="transform", qp=qp, layout=layouts)), layouts)


def layouts_coded(result, layouts) -> Coded:
    """mbmc_coded, with the whole family layout file as the side cost (every layout in it,
    not only the one the stream names: a decoder is given the file), and the dictionary they
    all name, once."""
    dictionary = len(layouts[0].dictionary) if layouts and layouts[0].dictionary is not None else 0
    return replace(mbmc_coded(result), side_bytes=sum(len(ref.payload) for ref in layouts) + dictionary)


def family_layouts(clip, *, weights: bool = True, dictionary: bool = True) -> tuple:
    """The layouts of the clip's family from its training clips (never the clip itself), as
    `mbmc layout` writes them: weights and defaults from at most LAYOUT_TRAINING_CLIPS of
    them, one layout per skeleton variant of all of them (encoder.layout_file.family_layouts),
    each naming the dictionary of stretches of all of them (encoder.dictionary, 7.3.6);
    cached. Without ``weights`` every DOF's qp offset is 0, without ``dictionary`` the layouts
    name none (the ablations of Annex G.8)."""
    from ..encoder.dictionary import dictionary_payload
    from ..encoder.layout_file import family_layouts as layouts_of, layout_payload_ref
    from ..encoder.prepare import prepare
    from ..io.bvh import read_bvh
    paths = clip.training_clips()
    if not paths:
        raise ParameterError(f"{clip.name}: no training clips for a family layout")
    step = max(1, len(paths) // LAYOUT_TRAINING_CLIPS)
    picked = paths[::step][:LAYOUT_TRAINING_CLIPS]
    # keyed by the very clips it is trained on: each test clip's training set leaves that clip
    # out, so a layout cached for another clip of the family may hold this one
    key = (clip.family, tuple(str(p) for p in paths), weights, dictionary)
    if key not in _LAYOUTS:
        others = [_skeleton(p) for p in paths if p not in picked]
        values = _dictionary_entries(clip.family, tuple(paths)) if dictionary else None
        payload = dictionary_payload(values) if values is not None else None
        layouts = layouts_of([prepare(read_bvh(p)) for p in picked], others, dictionary=payload)
        if not weights:
            for layout in layouts:
                layout.dof_qp_offsets = [0] * len(layout.dof_qp_offsets)
        _LAYOUTS[key] = tuple(layout_payload_ref(layout, payload, values) for layout in layouts)
    return _LAYOUTS[key]


_DICTIONARIES: dict = {}


def _dictionary_entries(family: str, paths: tuple):
    """The family dictionary's values from every training clip, cached by the clips; None
    when no clip is as long as an entry."""
    from ..encoder.dictionary import dictionary_entries, has_entry
    if (family, paths) not in _DICTIONARIES:
        clips = [_prepared(p) for p in paths]
        _DICTIONARIES[(family, paths)] = dictionary_entries(clips) if has_entry(clips) else None
    return _DICTIONARIES[(family, paths)]


@lru_cache(maxsize=None)
def _prepared(path):
    """A training clip as the encoder prepares it, read once per process."""
    from ..encoder.prepare import prepare
    from ..io.bvh import read_bvh
    return prepare(read_bvh(path))


def _skeleton(path):
    """A training clip's skeleton (cached: every test clip of a family reads the same clips)."""
    if path not in _SKELETONS:
        from ..io.bvh import read_bvh
        _SKELETONS[path] = read_bvh(path).skeleton
    return _SKELETONS[path]


from . import ablation  # noqa: E402,F401 - registers the ablation configurations (Annex G.8)
from . import models  # noqa: E402,F401 - registers the model-based configurations (issue 13)
