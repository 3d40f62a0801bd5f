"""The decoder command template of ``mbmc conform`` and how it is expanded.

Rules (also in ``mbmc conform --help`` and conformance/README.md):

- The template is split into words by POSIX shell rules (``shlex.split``);
  nothing runs through a shell unless the template itself calls one
  (``sh -c '...'``).
- ``{input}``, ``{output}`` and ``{tables}`` standing as a whole word are
  replaced by the value as one argument, whatever characters it holds.
  ``{tables}`` must stand alone; it becomes the table flag and path of each
  table file (nothing for cases without tables).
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

PLACEHOLDERS = ("{input}", "{output}", "{tables}")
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
        if "{tables}" in word and word != "{tables}":
            raise ParameterError(f"--decoder: {{tables}} must be a word of its own, not part of {word!r}")
    return words


def expand(words: list[str], stream: Path, output: Path, tables: list[Path],
           tables_flag: str = "--tables") -> list[str]:
    """The argv of one case: ``words`` from :func:`parse_template` with the
    case's paths substituted by the rules of the module docstring."""
    values = {"input": str(stream), "output": str(output)}
    argv: list[str] = []
    for word in words:
        if word == "{tables}":
            for table in tables:
                argv += ([tables_flag] if tables_flag else []) + [str(table)]
        elif word in ("{input}", "{output}"):
            argv.append(values[word[1:-1]])
        else:
            argv.append(_EMBEDDED.sub(lambda m: shlex.quote(values[m[1]]), word))
    return argv
