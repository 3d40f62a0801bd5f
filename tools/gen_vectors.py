"""Regenerate the conformance package (bitstreams/) from reference/mbmc/conformance/cases.py.

    python tools/gen_vectors.py            # rewrite bitstreams/
    python tools/gen_vectors.py --check    # regenerate into a temp dir, compare byte for byte (exit 1 on any difference)
    python tools/gen_vectors.py --case ID  # only these cases (with --check: compare only them)

Besides the case folders it writes README.md, lists/ (cases per profile and
per level) and SHA256SUMS (every file of the package; ``--check`` compares
it like every other file, and ``conformance/run_conformance.py --check``
verifies a copy of the package against it).

Every expected output comes from the reference decoder. EXR bytes are
compared byte for byte too: the same OpenEXR build writes the same bytes.
"""

from __future__ import annotations

import argparse
import filecmp
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "reference"))

from mbmc.conformance.cases import ALL_CASES  # noqa: E402
from mbmc.conformance.package import build_case, write_case, write_index  # noqa: E402


def generate(root: Path, only: list[str] | None = None, verbose: bool = True) -> list[dict]:
    metas = []
    for case in ALL_CASES:
        if only and case.id not in only:
            continue
        start = time.monotonic()
        metas.append(write_case(root, case, build_case(case)))
        if verbose:
            print(f"{case.id:40s} {time.monotonic() - start:6.2f} s", file=sys.stderr)
    if not only:
        write_index(root)   # README.md, lists/, SHA256SUMS
    return metas


def differences(a: Path, b: Path, only: list[str] | None = None) -> list[str]:
    """Relative paths that differ between the two trees (missing on either side included)."""
    def files(root: Path) -> set[str]:
        out = {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()}
        if only:
            out = {f for f in out if f.split("/")[0] in only}
        return out
    fa, fb = files(a), files(b)
    diff = sorted((fa ^ fb))
    diff += sorted(f for f in fa & fb if not filecmp.cmp(a / f, b / f, shallow=False))
    return diff


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare a fresh generation with bitstreams/")
    ap.add_argument("--case", action="append", help="only this case (repeatable)")
    ap.add_argument("--out", default=str(REPO / "bitstreams"))
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    target = Path(args.out)
    start = time.monotonic()
    if args.check:
        with tempfile.TemporaryDirectory(prefix="mbmc-vectors-") as tmp:
            generate(Path(tmp), args.case, not args.quiet)
            diff = differences(target, Path(tmp), args.case)
        if diff:
            print("bitstreams/ differs from a fresh generation:", *diff, sep="\n  ")
            return 1
        print(f"bitstreams/ is reproduced byte for byte ({time.monotonic() - start:.1f} s)")
        return 0
    if not args.case and target.exists():
        for child in target.iterdir():   # stale cases from removed definitions
            if child.is_dir() and (child / "case.json").exists():
                shutil.rmtree(child)
    metas = generate(target, args.case, not args.quiet)
    if args.case:
        write_index(target)   # the index covers every case folder, old and new
    size = sum(p.stat().st_size for p in target.rglob("*") if p.is_file())
    print(f"wrote {len(metas)} cases, {size / 1e6:.2f} MB, in {time.monotonic() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
