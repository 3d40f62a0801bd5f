"""MBMC - Model-Based Motion Coding.

Reference decoder (normative, ``mbmc.decoder``), syntax layer shared by
encoder and decoder (``mbmc.syntax``, ``mbmc.entropy``), informative encoder
(``mbmc.encoder``), motion model and file I/O (``mbmc.motion``, ``mbmc.io``).
The decoder never imports the encoder.
"""

__version__ = "0.1.0"
