"""Common test conditions (informative, Annex G): the yardstick every coding
change is judged by. ``tools/ctc.py`` runs it.

* :mod:`.clips`: the test clips, their motion types, length units and the
  training rule (never the coded clip);
* :mod:`.configs`: the registry of configurations (a name, knob values, an
  encode function) with the DCT16 anchor and today's MBMC modes;
* :mod:`.measure`: one clip through every configuration's knobs, honest
  metrics (:mod:`mbmc.metrics`) against the file's samples at the coded instants;
* :mod:`.bdrate`: Bjontegaard delta rate against the anchor, per clip, per
  motion type and on average;
* :mod:`.report`: tables, plots and the Annex G results region.
"""
