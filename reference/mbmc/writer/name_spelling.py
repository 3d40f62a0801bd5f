"""Writing a `name` (4.10.4): the shortest spelling of a string in name pieces.

Informative: any list of pieces whose concatenation is the string is a valid
spelling. This one minimises the coded bits - ue(v) piece count, 7 bits a piece,
and for a literal piece its string's ue(v) byte count and bytes - by dynamic
programming over (bytes spelled, pieces used), so it is the same on every run.
"""

from __future__ import annotations

from functools import lru_cache

from ..syntax.name_words import LITERAL_PIECE, NAME_WORDS

PIECE_BITS = 7
_WORDS = tuple((i, w.encode("utf-8")) for i, w in enumerate(NAME_WORDS))


def _ue_bits(v: int) -> int:
    return 2 * (v + 1).bit_length() - 1


def name_bits(pieces: tuple) -> int:
    """Bits the pieces cost as a name: count, indices, literal strings."""
    bits = _ue_bits(len(pieces))
    for piece in pieces:
        bits += PIECE_BITS
        if isinstance(piece, bytes):
            bits += _ue_bits(len(piece)) + 8 * len(piece)
    return bits


@lru_cache(maxsize=4096)
def spell(name: str) -> tuple:
    """The cheapest pieces for ``name``: word indices (int) and literal byte strings."""
    raw = name.encode("utf-8")
    n = len(raw)
    # best[pos][count]: (bits of the pieces so far, pieces) for raw[:pos] spelled in count pieces
    best: list[dict[int, tuple[int, tuple]]] = [dict() for _ in range(n + 1)]
    best[0][0] = (0, ())
    for pos in range(n):
        for count, (bits, pieces) in sorted(best[pos].items()):
            steps = [(pos + len(w), PIECE_BITS, i) for i, w in _WORDS if w and raw.startswith(w, pos)]
            steps += [(end, PIECE_BITS + _ue_bits(end - pos) + 8 * (end - pos), raw[pos:end])
                      for end in range(pos + 1, n + 1)]
            for end, cost, piece in steps:
                slot = best[end].get(count + 1)
                candidate = (bits + cost, pieces + (piece,))
                if slot is None or candidate[0] < slot[0]:
                    best[end][count + 1] = candidate
    return min(((bits + _ue_bits(count), pieces) for count, (bits, pieces) in best[n].items()),
               key=lambda c: (c[0], len(c[1])))[1]


def piece_bytes(piece) -> bytes:
    """The bytes a piece stands for."""
    return piece if isinstance(piece, bytes) else NAME_WORDS[piece].encode("utf-8")


__all__ = ["LITERAL_PIECE", "name_bits", "piece_bytes", "spell"]
