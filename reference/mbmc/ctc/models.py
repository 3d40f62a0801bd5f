"""The model-based modes in the CTC (issue 13): posture and gesture coding against a
model trained once per skeleton family and named by hash.

A family's model is every table the mode needs (`mbmc train --mode gesture` on
the family's corpus folder: posture and gesture tables per group), trained on
the family's corpus clips when the family has a corpus, and otherwise on the
coded clip's training clips (Annex G.3; never the coded clip). The stream
names each table by hash (`mbmc encode --tables MODEL --reference-tables`), so
its rate is the header, the table_ref units and the segments; the model's
bytes are the one-time side cost.
"""

from __future__ import annotations

from .clips import corpus_clips
from .configs import mbmc_coded, register

# Posture segmentation distance d of eq. (8-1), degrees, and the gesture threshold e
# (mean weighted squared error, deg^2): coarse to fine.
POSTURE_D = (80.0, 40.0, 20.0, 10.0, 5.0)
GESTURE_E = (100.0, 20.0, 5.0, 1.0)
_MODELS: dict[tuple, object] = {}


def model_training_clips(clip) -> list:
    """The family's corpus clips, or the clip's training clips when the family has no corpus."""
    return corpus_clips(clip.family) or clip.training_clips()


def train_model(prepared: list):
    """The tables of every mode (`mbmc train --mode gesture`, default sizes) from prepared clips."""
    from ..encoder.params import EncoderParams
    from ..encoder.training import train_tables
    params = EncoderParams(mode="gesture")
    return train_tables(prepared, params, [params.mode_of(n) for n in prepared[0].group_names])


def family_model(clip):
    """The tables of every mode for the clip's family (cached per training set)."""
    from ..encoder.prepare import prepare
    from ..errors import ParameterError
    from ..io.bvh import read_bvh
    paths = model_training_clips(clip)
    if not paths:
        raise ParameterError(f"{clip.name}: no training clips for a family model")
    key = tuple(str(p) for p in paths)
    if key not in _MODELS:
        _MODELS[key] = train_model([prepare(read_bvh(p)) for p in paths])
    return _MODELS[key]


def _model_coded(clip, **knob):
    from ..encoder.encode import encode
    from ..encoder.params import EncoderParams
    params = EncoderParams(reference_tables=True, **knob)
    return mbmc_coded(encode(clip.motion, params, tables=family_model(clip)))


@register("posture_model", POSTURE_D, knob_name="d",
          rate_note="whole stream; the family model, named by hash, is a one-time side cost")
def posture_model(clip, d: float):
    """Posture mode against the family's corpus model (`mbmc encode --mode posture --distance D
    --tables MODEL --reference-tables`); the root group hybrid, as the encoder does."""
    return _model_coded(clip, mode="posture", distance=d)


@register("gesture_model", GESTURE_E, knob_name="e",
          rate_note="whole stream; the family model, named by hash, is a one-time side cost")
def gesture_model(clip, e: float):
    """Gesture mode against the family's corpus model (`mbmc encode --mode gesture --threshold E
    --tables MODEL --reference-tables`)."""
    return _model_coded(clip, mode="gesture", threshold=e)
