"""Peak memory of reading a BVH file, as a ratio to the file's size.

For each clip (the real captures in ../shared/mocap, or the files given,
plus a generated long clip of ``--seconds`` of the built-in walk), reads it
with ``mbmc.io.bvh.read_bvh`` in a fresh process and reports:

- traced: the peak of Python allocations during the read (tracemalloc),
  divided by the file size;
- rss: the process's peak RSS during the read (VmHWM, reset just before
  it through /proc/self/clear_refs) less its RSS before, divided by the
  file size (Linux only).

The baseline of both ratios is the file size, measured in the same run
(issue 15's target is a peak of at most 3x the file; the previous reader
took about 12x). The float64 values alone take 8 bytes a value, about 1x
for typical capture text (7-10 characters a value).

Usage: python tools/peak_memory_bvh.py [FILE.bvh ...] [--seconds 600]
Writes only to a temporary folder.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MOCAP = Path(os.environ.get("MBMC_MOCAP_DIR", REPO.parent / "shared" / "mocap"))

CHILD = r"""
import json, sys, tracemalloc
from mbmc.io.bvh import read_bvh

def status_kb(field):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith(field + ":"))

path, traced = sys.argv[1], sys.argv[2] == "1"
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")   # reset the peak RSS (VmHWM) to the current RSS: imports do not count
before = status_kb("VmRSS") * 1024
if traced:
    tracemalloc.start()
motion = read_bvh(path)
peak = tracemalloc.get_traced_memory()[1] if traced else 0
after = status_kb("VmHWM") * 1024
print(json.dumps({"traced": peak, "rss": after - before, "frames": motion.num_frames,
                  "dofs": motion.skeleton.num_dofs}))
"""


def measure(path: Path, traced: bool) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, str(path), "1" if traced else "0"],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("files", nargs="*", type=Path)
    parser.add_argument("--seconds", type=float, default=600.0, help="length of the generated walk clip")
    args = parser.parse_args(argv)
    files = args.files or sorted(MOCAP.glob("*.bvh"))
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}")
    print(f"{'file':<40} {'MB':>7} {'frames':>7} {'DOFs':>5} {'traced MB':>9} {'traced/size':>11} {'rss/size':>9}")
    with tempfile.TemporaryDirectory(prefix="mbmc-peak-bvh-") as tmp:
        from mbmc.io.bvh import write_bvh
        from mbmc.motion.builtin import builtin_motion
        generated = Path(tmp) / f"walk_{args.seconds:g}s.bvh"
        write_bvh(builtin_motion("walk", seconds=args.seconds), generated)
        worst = 0.0
        for path in [*files, generated]:
            size = path.stat().st_size
            traced = measure(path, traced=True)
            rss = measure(path, traced=False)   # tracemalloc's own bookkeeping would count in RSS
            ratio = traced["traced"] / size
            worst = max(worst, ratio)
            print(f"{path.name[:40]:<40} {size / 1e6:7.2f} {traced['frames']:7d} {traced['dofs']:5d} "
                  f"{traced['traced'] / 1e6:9.2f} {ratio:11.2f} {rss['rss'] / size:9.2f}")
    print(f"largest traced/size: {worst:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
