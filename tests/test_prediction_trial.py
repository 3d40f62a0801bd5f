"""tools/prediction_trial.py (Annex G.11) routes the transform coder's blocks through its
codebook: the hook must keep up with the coder's own calls, long-term prediction's included
(it stopped every run with a TypeError from 8.8.4 until it took the prediction argument)."""

from __future__ import annotations

import numpy as np
from conftest import tool_module

from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.motion.builtin import builtin_motion

def test_the_codebook_hook_codes_blocks_beside_long_term_prediction():
    tool = tool_module("prediction_trial")
    walk = builtin_motion("walk", seconds=4.0)
    samples = prepare(walk).samples
    dofs = samples.shape[1]
    # a codebook without training: every 8th pose of the clip itself, the root left out
    books = object.__new__(tool.Codebooks)
    books.groups = [np.arange(tool.ROOT_DOFS, dofs)]
    books.books = [samples[::8, tool.ROOT_DOFS:].astype(np.float64)]
    books.turn, books.weights = np.zeros(dofs), np.ones(dofs)
    books.entries, books.candidates, books.margin, books.mu = len(books.books[0]), 2, 0.0, 0.12
    params = EncoderParams(mode="transform", qp=40)
    plain = encode(walk, params)
    assert any(s.distance for c in plain.coded for s in c.segments)   # the walk copies its past
    with tool.trial_tool(books, "block"):
        tried = encode(walk, params)
    assert len(books.choices) > 0 and any(books.choices)                # entries were named
    assert not np.array_equal(tried.encoder_reconstruction, plain.encoder_reconstruction)
    assert any(s.distance for c in tried.coded for s in c.segments)     # and distances still coded
