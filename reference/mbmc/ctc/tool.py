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
