"""Ablation configurations (Annex G.8): the best configuration with one coding tool off.

Each is ``transform_layout`` (the family layout named by hash, every encoder
default) with one tool switched off or changed, so its BD-rate against the
anchor, compared with transform_layout's, is what that tool earns.
``tools/ablation.py`` runs them and writes the table.
"""

from __future__ import annotations

from .configs import TRANSFORM_QP, Coded, family_layouts, layouts_coded, mbmc_coded, register

FULL = "transform_layout"
#: name -> (what is off, EncoderParams overrides, family layout with DOF weights)
ABLATIONS = {
    "abl_no_rdoq": ("RDOQ (dead-zone quantiser instead)", {"rdoq": 0.0}, True),
    "abl_no_split": ("block split (fixed 32-frame blocks)", {"split": 0.0}, True),
    "abl_no_dof_weights": ("qp offsets from the FK Jacobian (every DofQpOffset 0)", {}, False),
    "abl_block16": ("32-frame blocks (16-frame blocks at most)", {"block": 16}, True),
    "abl_rap_2s": ("10 s between random access points (2 s instead)", {"rap_interval": 2.0}, True),
    "abl_no_context_init": ("trained initial context states (Table B.4 emptied: every context fresh)",
                            {"fresh_contexts": True}, True),
    "abl_exact_skeleton": ("skeleton precision by rate-distortion (every offset delta coded, C.12.2)",
                           {"skeleton_rd": 0.0}, True),
    "abl_no_ltp": ("long-term prediction (8.8.4: no block copies the group's past motion)", {"ltp": False}, True),
    "abl_no_dictionary": ("the layout's dictionary (8.8.5: the family layouts name none)", {"no_dictionary": True},
                          True),
    "transform": ("the family layout by hash (layout carried in the header)", None, True),
}
#: The random-access interval curve (issue 17): interval in seconds -> configuration; 0: frame 0 only.
RAP_CURVE = {0.0: "abl_rap_none", 10.0: FULL, 2.0: "abl_rap_2s", 1.0: "abl_rap_1s", 0.5: "abl_rap_0_5s"}
EXTRA = {"abl_rap_none": {"rap_interval": 0.0}, "abl_rap_1s": {"rap_interval": 1.0},
         "abl_rap_0_5s": {"rap_interval": 0.5}}


def fresh_contexts(fn):
    """``fn`` with Table B.4 emptied for its duration, in the encoder and in the decoder
    that encode() runs: every transform context starts fresh. Ablation only: such a stream
    decodes with no conforming decoder."""
    def run(clip, qp: int) -> Coded:
        from ..decoder import transform
        saved = transform.PREFIX_INIT, transform.SUFFIX_INIT
        transform.PREFIX_INIT = transform.SUFFIX_INIT = ()
        try:
            return fn(clip, qp)
        finally:
            transform.PREFIX_INIT, transform.SUFFIX_INIT = saved
    return run


def transform_variant(overrides: dict, *, layout: bool = True, weights: bool = True):
    """``fn(clip, qp) -> Coded``: the transform configuration with EncoderParams
    ``overrides``, the family layout named by hash when ``layout`` (with or without
    its DOF weights). The ablations use it, and so does ``tools/ctc_variant.py``;
    the override ``fresh_contexts: True`` runs it with Table B.4 emptied (fresh_contexts), and
    ``no_dictionary: True`` with family layouts that name no dictionary (7.3.6)."""
    overrides = dict(overrides)
    fresh = overrides.pop("fresh_contexts", False)
    dictionary = not overrides.pop("no_dictionary", False)

    def encode_with(clip, qp: int) -> Coded:
        from ..encoder.encode import encode
        from ..encoder.params import EncoderParams
        if not layout:
            return mbmc_coded(encode(clip.motion, EncoderParams(mode="transform", qp=qp, **overrides)))
        layouts = family_layouts(clip, weights=weights, dictionary=dictionary)
        return layouts_coded(encode(clip.motion, EncoderParams(mode="transform", qp=qp, layout=layouts,
                                                               **overrides)), layouts)
    return fresh_contexts(encode_with) if fresh else encode_with


for _name, (_what, _overrides, _weights) in ABLATIONS.items():
    if _overrides is not None:
        register(_name, TRANSFORM_QP, knob_name="qp", description=f"transform_layout without {_what}",
                 rate_note="whole stream; the family layout is a one-time side cost")(transform_variant(_overrides, weights=_weights))
for _name, _overrides in EXTRA.items():
    register(_name, TRANSFORM_QP, knob_name="qp", description=f"transform_layout with {_overrides}",
             rate_note="whole stream; the family layout is a one-time side cost")(transform_variant(_overrides))
