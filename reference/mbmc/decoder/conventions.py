"""Arithmetic conventions (clause 4.6). Normative.

The helpers are defined once, in :mod:`mbmc.syntax.arith`, below both the
syntax and the entropy layers that use them too; the decoding processes
import them from here.
"""

from ..syntax.arith import CeilLog2, Clip3, Mod, Round2, RoundDiv, WrapDiff

__all__ = ["CeilLog2", "Clip3", "Mod", "Round2", "RoundDiv", "WrapDiff"]
