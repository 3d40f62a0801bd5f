"""What the Annex G tools (tools/ablation.py, tools/low_rate.py) share: their run
arguments and the check that there are clips to run on."""

from __future__ import annotations

import sys
from pathlib import Path

from .clips import mocap_dir


def add_run_arguments(parser, region: str, out: Path) -> None:
    """--jobs, --clips, --out and --no-spec; ``region`` names the part of Annex G the tool writes."""
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--clips", nargs="+", metavar="NAME", help="clip names (default: every CTC clip)")
    parser.add_argument("--out", default=str(out), help="output directory (default build/ctc)")
    parser.add_argument("--no-spec", action="store_true", help=f"do not rewrite the {region} region of Annex G")


def clip_folder(tool: str) -> Path | None:
    """The motion-capture folder, or None (after saying so) when it holds no clip."""
    source = mocap_dir()
    if not source.is_dir() or not any(source.glob("*.bvh")):
        print(f"{tool}: no motion-capture clips in {source}; nothing to do", file=sys.stderr)
        return None
    return source


def run_settings(tool: str, argv, measured: str, started: float, **extra) -> dict:
    """What a report says about its run: the command as typed, the commit, the machine, the time."""
    import time
    from .stamp import machine
    shown = " ".join(argv if argv is not None else sys.argv[1:])
    return {"command": f"python tools/{tool}.py {shown}".strip(), "commit": measured, "machine": machine(),
            "elapsed_s": time.perf_counter() - started, **extra}


def write_results(out: Path, name: str, results: dict) -> None:
    """OUT/NAME.json, written before the table so that a long run survives a fault in it."""
    import json
    from ..io.atomic import write_text_atomic
    from ..metrics import json_safe
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / f"{name}.json", json.dumps(json_safe(results), indent=1, default=str) + "\n")


def write_table(out: Path, name: str, text: str, *, annex: Path | None = None, markers=None) -> None:
    """OUT/NAME.md, the region of ``annex`` between ``markers`` when given, and the text on stdout."""
    from ..io.atomic import write_text_atomic
    from .report import update_annex
    write_text_atomic(out / f"{name}.md", text)
    if annex is not None:
        update_annex(annex, text, markers=markers)
    print(text)


def one_line_errors(tool: str, code: int = 2):
    """Decorator of a tool's main(): an MbmcError becomes one line on stderr and exit ``code``."""
    import functools
    from ..errors import MbmcError

    def wrap(main):
        @functools.wraps(main)
        def run(*args, **kwargs) -> int:
            try:
                return main(*args, **kwargs)
            except MbmcError as exc:
                print(f"{tool}: {exc}", file=sys.stderr)
                return code
        return run
    return wrap
