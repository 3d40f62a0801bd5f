"""The decoder command template of ``mbmc conform`` and how it is expanded.

Rules (also in ``mbmc conform --help`` and conformance/README.md):

- The template is split into words by POSIX shell rules (``shlex.split``);
  nothing runs through a shell unless the template itself calls one
  (``sh -c '...'``).
- ``{input}``, ``{output}`` and ``{tables}`` standing as a whole word are
  replaced by the value as one argument, whatever characters it holds.
  ``{tables}`` must stand alone; it becomes the table flag and path of each
  table file (nothing for cases without tables).
- ``{start}`` is optional and must stand alone. In the run of a case from its
  start it becomes nothing; in a run that starts decoding at frame N (a
  case's ``expected.joins``, spec E.5) it becomes the start flag and
  ``frame:N`` (``--start frame:N`` unless told otherwise). A template
  without it runs no such starts.
- ``{input}`` or ``{output}`` inside a longer word (``--out={output}``, or a
  script given to ``sh -c``) is replaced by the shell-quoted value
  (``shlex.quote``; ordinary paths are unchanged), so a path with spaces or
  shell characters stays one word and never runs as a command.
- Every word is expanded in one pass: text a value brings in is never
  scanned for placeholders again (a folder named ``{output}`` stays as it is).
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

from ..errors import ParameterError

PLACEHOLDERS = ("{input}", "{output}", "{tables}", "{start}")
STANDALONE = ("{tables}", "{start}")
_EMBEDDED = re.compile(r"\{(input|output)\}")


def parse_template(template: str) -> list[str]:
    """The template's words; ParameterError when it cannot be split or lacks
    a placeholder the checker needs."""
    try:
        words = shlex.split(template)
    except ValueError as exc:  # "No closing quotation", "No escaped character"
        raise ParameterError(f"--decoder {template!r}: {exc}") from None
    if not words:
        raise ParameterError("--decoder: the command is empty")
    if words[0] in PLACEHOLDERS:
        raise ParameterError(f"--decoder: the command must start with the decoder program, not {words[0]}")
    for needed in ("{input}", "{output}"):
        if not any(needed in word for word in words):
            raise ParameterError(f"--decoder: the command must contain {needed}")
    for word in words:
        for alone in STANDALONE:
            if alone in word and word != alone:
                raise ParameterError(f"--decoder: {alone} must be a word of its own, not part of {word!r}")
    return words


def takes_start(words: list[str]) -> bool:
    """Whether the template can start a decoder at a frame ({start})."""
    return "{start}" in words


def expand(words: list[str], stream: Path, output: Path, tables: list[Path],
           tables_flag: str = "--tables", start: int | None = None, start_flag: str = "--start") -> list[str]:
    """The argv of one case: ``words`` from :func:`parse_template` with the
    case's paths substituted by the rules of the module docstring; ``start``
    is the frame a join run starts at (None: the run from the stream's start)."""
    values = {"input": str(stream), "output": str(output)}
    argv: list[str] = []
    for word in words:
        if word == "{tables}":
            for table in tables:
                argv += ([tables_flag] if tables_flag else []) + [str(table)]
        elif word == "{start}":
            if start is not None:
                argv += ([start_flag] if start_flag else []) + [f"frame:{start}"]
        elif word in ("{input}", "{output}"):
            argv.append(values[word[1:-1]])
        else:
            argv.append(_EMBEDDED.sub(lambda m: shlex.quote(values[m[1]]), word))
    return argv
