"""The arithmetic-coded syntax of a segment_data unit (clauses 9.8.2 and 9.9.3). Normative.

This is the one definition of the order in which a segment_data unit's
arithmetic-coded elements are decoded. ``tools/build_spec.py`` renders the
spec's syntax tables from it (:func:`render_rows`), and
``tests/test_segment_syntax.py`` walks the trace of every conformance case
(E.4: the reference decoder's element order) against it. The encoder's
streams are cases too, so the decoder of 9.8 / 9.9, the writer and the table
are held to this one text.

Unlike the bit-level tables of clause 6 (:mod:`mbmc.syntax.dsl`) these are not
interpreted while decoding: each element's context and binarization is a
process of clause 9 whose code the spec prints beside the table, and an
interpreter would only hide it. Conditions and loop counts are expressions
over the group's header fields (``group_mode``, ``group_num_dofs``,
``num_coeffs``), the unit's (``random_access``, ``num_segments``), the
elements decoded before them and, for a transform group, AvailableFrames
(9.9.4: the frames coded since the group's random access point, at most
MaxLtpDistance), and DictionaryEntries and DictionaryLength (9.9.5: the
layout dictionary's num_entries and entry_length, 0 without one), written
as the table shows them.
"""

from __future__ import annotations

from dataclasses import dataclass

from .dsl import Row


@dataclass(frozen=True)
class Coded:
    """An arithmetic-coded element. ``name`` carries its indices as the table and the
    trace write them (``coeff[j][k]``); ``traced`` names a trace line that shows
    another value than the element's (E.4: the lag, lag_minus1 + 1)."""
    name: str
    descriptor: str      # 9.7 binarization, the context set of 9.8.1 / 9.9.1 in parentheses
    legal: str = ""
    error_class: str = ""
    traced: tuple[str, int] | None = None   # (trace name, value added to the element's)


@dataclass(frozen=True)
class Choice:
    """if / else if / else: the first branch whose condition holds; a condition of
    ``None`` is the final else."""
    branches: tuple[tuple[str | None, tuple], ...]


@dataclass(frozen=True)
class For:
    index: str
    count: str
    body: tuple
    name: str = ""       # the trace's prefix for the iterations (E.4: segment[s].), if any


@dataclass(frozen=True)
class Call:
    name: str            # another structure of this module


@dataclass(frozen=True)
class ArithSyntax:
    name: str
    clause: str
    body: tuple


SEGMENT_DATA = ArithSyntax("segment_data", "9.8.2", (
    Choice((("random_access", (
        Choice((
            ("group_mode == 3", (
                For("j", "group_num_dofs", (
                    Coded("initial_level[j]", "svlc (initial[dof_kind])", "see [[clause:9.9.2]]", "range"),
                )),
            )),
            ("group_mode == 2", (
                For("j", "group_num_dofs", (
                    Coded("initial_value[j]", "svlc (initial)", "SampleMin..SampleMax", "range"),
                )),
            )),
            (None, (
                Coded("initial_posture_index", "tree(posture_bits) (posture_index)", "0..P − 1", "range"),
            )),
        )),
    )),)),
    For("s", "num_segments", (Call("segment"),), name="segment"),
))

SEGMENT = ArithSyntax("segment", "9.8.3", (
    Coded("lag_minus1", "tree(lag_bits) (lag)", "see [[clause:8.1.5]]", "range", traced=("lag", 1)),
    Choice((
        ("group_mode == 0", (
            Coded("posture_index", "tree(posture_bits) (posture_index)", "0..P − 1", "range"),
        )),
        ("group_mode == 1", (
            Coded("fallback_flag", "bit (kind)"),
            Choice((
                ("fallback_flag", (
                    Coded("posture_index", "tree(posture_bits) (posture_index)", "0..P − 1", "range"),
                )),
                (None, (
                    Coded("gesture_index", "tree(gesture_bits) (gesture_index)", "0..G − 1", "range"),
                )),
            )),
        )),
        ("group_mode == 3", (Call("transform_prediction"), Call("transform_coeffs"))),
        (None, (
            For("j", "group_num_dofs", (
                For("k", "Min( num_coeffs, lag_minus1 + 2 )", (
                    Coded("coeff[j][k]", "svlc (coeff[k])", "see [[clause:9.8.4]]", "range"),
                )),
            )),
        )),
    )),
))

TRANSFORM_COEFFS = ArithSyntax("transform_coeffs", "9.9.3", (
    For("j", "group_num_dofs", (
        Coded("coeff_count[j]", "uvlc (count[c])", "0..TransformSize( lag )", "range"),
        For("k", "coeff_count[j]", (
            Choice((
                ("k < coeff_count[j] - 1", (
                    Coded("coeff_level[j][k]", "svlc (level[l][m])", "see [[clause:9.9.3]]", "range"),
                )),
                (None, (
                    Coded("coeff_level[j][k]", "nonzero svlc (last[l][m])", "see [[clause:9.9.3]]", "range"),
                )),
            )),
        )),
    )),
))

TRANSFORM_PREDICTION = ArithSyntax("transform_prediction", "9.9.4", (
    Choice((
        ("AvailableFrames >= lag_minus1 + 1", (
            Coded("ltp_flag", "bit (ltp_flag[c])"),
            Choice((
                ("ltp_flag", (
                    Coded("ltp_distance_delta", "svlc (ltp_distance)", "see [[clause:9.9.4]]", "range"),
                )),
                (None, (Call("dictionary_prediction"),)),
            )),
        )),
        (None, (Call("dictionary_prediction"),)),
    )),
))

DICTIONARY_PREDICTION = ArithSyntax("dictionary_prediction", "9.9.5", (
    Choice((("DictionaryLength > lag_minus1 + 1", (
        Coded("dict_flag", "bit (dict_flag[c])"),
        Choice((("dict_flag", (
            Coded("dict_entry", "bits(CeilLog2( DictionaryEntries ))", "0..DictionaryEntries − 1", "range"),
            Coded("dict_offset", "bits(CeilLog2( DictionaryLength − lag_minus1 − 1 ))",
                  "0..DictionaryLength − lag_minus1 − 2", "range"),
        )),)),
    )),)),
))

SEGMENT_SYNTAX = (SEGMENT_DATA, SEGMENT, TRANSFORM_PREDICTION, DICTIONARY_PREDICTION, TRANSFORM_COEFFS)


def structure(name: str) -> ArithSyntax:
    for syntax in SEGMENT_SYNTAX:
        if syntax.name == name:
            return syntax
    raise KeyError(name)


# Spec rendering ------------------------------------------------------------

def render_rows(syntax: ArithSyntax) -> list[Row]:
    """The rows of the spec's table for ``syntax``, in the layout of the clause 6
    tables (:func:`mbmc.syntax.dsl.render_rows`): a row per element and per control
    statement; an else is written on the row of the branch it closes."""
    rows = [Row(0, f"{syntax.name}( ) {{")]
    _render_body(syntax.body, 1, rows)
    rows.append(Row(0, "}"))
    return rows


def _render_body(body, depth: int, rows: list[Row]) -> None:
    for element in body:
        if isinstance(element, Coded):
            rows.append(Row(depth, element.name, element.descriptor, element.legal, element.error_class))
        elif isinstance(element, Call):
            rows.append(Row(depth, f"{element.name}( )"))
        elif isinstance(element, For):
            i = element.index
            label = f" // {element.name}[{i}]" if element.name else ""
            rows.append(Row(depth, f"for ( {i} = 0; {i} < {element.count}; {i}++ ) {{{label}"))
            _render_body(element.body, depth + 1, rows)
            rows.append(Row(depth, "}"))
        elif isinstance(element, Choice):
            _render_choice(element, depth, rows)
        else:  # pragma: no cover - definitions are ours
            raise TypeError(element)


def _render_choice(choice: Choice, depth: int, rows: list[Row]) -> None:
    for n, (condition, body) in enumerate(choice.branches):
        if condition is None:
            head = "} else {"
        else:
            head = f"{'} else ' if n else ''}if ( {condition} ) {{"
        rows.append(Row(depth, head))
        _render_body(body, depth + 1, rows)
    rows.append(Row(depth, "}"))
