"""4.10.4 names: the piece code, checked against bits written by hand from Table B.5, and
the writer's spelling (name_spelling, informative) against its two promises: the pieces
spell the name, and they never cost much more than the name as a plain string."""

from __future__ import annotations

from hypothesis import given, settings, strategies as st

from mbmc.errors import BitstreamError
from mbmc.syntax import dsl
from mbmc.writer.syntax import build_syntax
from mbmc.syntax.bits import BitReader
from mbmc.writer.bits import BitWriter
from mbmc.syntax.dsl import NAME, Field, Syntax
from mbmc.writer.name_spelling import name_bits, piece_bytes, spell
from mbmc.syntax.name_words import LITERAL_PIECE, NAME_WORDS

SETTINGS = settings(max_examples=100, deadline=None)

ONE_NAME = Syntax("one_name", "4.10.4", (Field("n", NAME),), byte_aligned_end=False)


def _read(bits: str):
    data = int(bits.ljust(-(-len(bits) // 8) * 8, "0"), 2).to_bytes(-(-len(bits) // 8), "big")
    return dsl.parse(ONE_NAME, BitReader(data), limits={})["n"]


def test_table_b5_spellings_by_hand():
    # Table B.5 as the spec prints it: "_" is word 0, "Root" 19, "Hips" 20, "joint" 109, "WRIST" 112
    assert (NAME_WORDS[0], NAME_WORDS[19], NAME_WORDS[20], NAME_WORDS[109], NAME_WORDS[112]) == \
        ("_", "Root", "Hips", "joint", "WRIST")
    assert LITERAL_PIECE == 127 and len(NAME_WORDS) == 127
    # "Hips": ue(1) = 010, then word 20 in u(7) = 0010100
    assert _read("010" + "0010100") == "Hips"
    # "joint_Root": ue(3) = 00100, words 109 (1101101), 0 (0000000), 19 (0010011)
    assert _read("00100" + "1101101" + "0000000" + "0010011") == "joint_Root"
    # a literal piece: ue(1), u(7) = 127, then a string: ue(2) = 011, "Q" 0x51, "7" 0x37
    assert _read("010" + "1111111" + "011" + "01010001" + "00110111") == "Q7"
    # ue(0): the empty name
    assert _read("1") == ""


def test_writer_spells_known_names_in_words():
    assert spell("Hips") == (20,)
    assert spell("joint_Root") == (109, 0, 19)
    assert name_bits(spell("Hips")) == 10          # against ue(4) + 32 = 37 bits as a string
    assert name_bits(spell("THUMB_CMC_FE")) == 5 + 5 * 7


def test_name_errors():
    # 65 pieces: the count is checked first [range]; 17 words Hips, 68 bytes [range]
    for bits, cls in (("0000001000010", "range"),
                      ("000010010" + "0010100" * 17, "range")):
        try:
            _read(bits + "0" * 16)
        except BitstreamError as e:
            assert e.error_class == cls
        else:
            raise AssertionError(bits)


names = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=20).filter(
    lambda s: len(s.encode()) <= 64)
words = st.lists(st.sampled_from(NAME_WORDS[:40] + ("x", "Q", "é")), max_size=12).map("".join).filter(
    lambda s: len(s.encode()) <= 64)


def _string_bits(s: str) -> int:
    n = len(s.encode())
    return 2 * (n + 1).bit_length() - 1 + 8 * n


@SETTINGS
@given(st.one_of(names, words))
def test_spelling_round_trips_and_is_never_much_dearer(s):
    pieces = spell(s)
    assert b"".join(piece_bytes(p) for p in pieces) == s.encode()
    # one literal piece is always a spelling: count ue(1) 3 bits + 7 bits + the string
    assert name_bits(pieces) <= 10 + _string_bits(s)
    w = BitWriter()
    build_syntax(ONE_NAME, {"n": s}, w)
    assert w.pos == name_bits(pieces)
    w.bits.extend([0] * (-w.pos % 8))
    assert dsl.parse(ONE_NAME, BitReader(w.to_bytes()), limits={})["n"] == s
