"""The ``mbmc`` command.

Conventions for every subcommand: ``--help``; errors as one line on stderr
(``mbmc: error: ...``) naming the file, the place and what is wrong; exit
status 1 for bad input, 2 for bad usage; no traceback unless ``--debug``;
``--json`` wherever results are printed; progress on stderr for long work.

Each subcommand lives in its own module under ``mbmc.cli`` and provides
``register(subparsers)``, which adds its parser and sets ``func``.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys

from ..errors import MbmcError

# Modules in the order their subcommands are listed by --help.
SUBCOMMANDS = [
    "demo",
    "info",
    "train",
    "encode",
    "layout",
    "batch",
    "decode",
    "trace",
    "eval",
    "conform",
    "vectors",
    "view",
]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # bad usage: exit 2, one line
        self.print_usage(sys.stderr)
        print(f"mbmc: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mbmc", description="MBMC - Model-Based Motion Coding tools.")
    parser.add_argument("--debug", action="store_true", help="show a traceback on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in SUBCOMMANDS:
        importlib.import_module(f"{__package__}.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    with _terminate_as_exit():
        return _run(args)


def _run(args) -> int:
    try:
        return int(args.func(args) or 0)
    except MbmcError as exc:
        if args.debug:
            raise
        print(f"mbmc: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into head and the like
        sys.stderr.close()
        return 0
    except OSError as exc:
        if args.debug:
            raise
        name = getattr(exc, "filename", None)
        print(f"mbmc: error: {name + ': ' if name else ''}{exc.strerror or exc}", file=sys.stderr)
        return 1
    except MemoryError:
        if args.debug:
            raise
        print("mbmc: error: out of memory (the input is too large for this machine)", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("mbmc: interrupted", file=sys.stderr)
        return 130


class _Terminated(SystemExit):
    """SIGTERM as an exception, so finally blocks (temporary outputs) run."""


@contextlib.contextmanager
def _terminate_as_exit():
    def handler(signum, frame):
        print("mbmc: terminated", file=sys.stderr)
        raise _Terminated(128 + signum)
    try:
        old = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread (main() called from a worker): leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":
    sys.exit(main())
