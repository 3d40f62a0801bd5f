"""Conformance package: case definitions, the stress-stream generator, the
package writer and the checker that runs any decoder over the package.

Informative (not part of the decoding process): it uses the encoder's unit
writers and the reference decoder, and is used by ``mbmc conform``,
``mbmc vectors`` and ``tools/gen_vectors.py``.
"""
