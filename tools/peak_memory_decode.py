"""Peak memory of ``mbmc decode`` on a long legal stream, per output sample.

Builds, with the stress generator, a level-3 profile-0 stream of one DOF
in one posture group, every segment of the longest lag (2^10 frames), of
``--frames`` frames in ``--units`` segment_data units: a stream of a few
hundred bytes that decodes to millions of samples (issue 15: a 131-byte
stream of 16.7 M frames took 3.7 GB). Then decodes it to a raw file in
fresh processes, three ways, and prints each one's peak RSS (getrusage
maxrss of the process):

- ``floor``: the same process decoding a 2-frame stream (interpreter,
  numpy, OpenEXR): subtracted from the others;
- ``whole``: the whole-stream path ``mbmc decode`` used before (all frames
  as Python lists from ``decode_stream``, copied into numpy, then written);
- ``streaming``: ``mbmc decode`` as it is (frames written as each unit
  completes).

Figures are bytes per output sample above the floor, and the ratio of
streaming to whole, measured in the same run. The decoder hands out each
unit's frames as Python lists, so the streaming figure is bounded by the
largest unit's output, not by the stream: ``--units`` shows it.

``--preset`` builds instead one of the level-limit streams of issue 15:

- ``level3``: level 3, one DOF, MaxFrames (2^24 = 16,777,216) frames in one
  segment_data unit: the 131-byte stream that took 3.7 GB;
- ``level2``: level 2, ten DOFs in one group, MaxFrames (2^20) frames, as
  many units as MaxSegmentsPerUnit needs: the 3 kB stream that grew to 2.26 GB.

and checks the goal: peak RSS at most 64 MB plus 8 bytes a sample of the
largest unit's output. Each preset decodes for one to two minutes a decode.

Usage: python tools/peak_memory_decode.py [--frames 500000] [--units 64] [--preset level3|level2]
Runs in about half a minute at the defaults; writes only to a temporary folder.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

# The child: run one decode, print its own peak RSS in bytes.
CHILD = r"""
import resource, sys
how, stream, out = sys.argv[1:4]
if how == "whole":
    from pathlib import Path
    from mbmc.decoder.decoder import decode_stream
    from mbmc.io.raw import write_raw
    write_raw(out, decode_stream(Path(stream).read_bytes(), path=stream).samples())
else:
    from mbmc.cli.main import main
    assert main(["decode", stream, "-o", out, "--quiet"]) == 0
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def long_stream(frames: int, units: int, level: int = 3, dofs: int = 1) -> bytes:
    from mbmc.conformance.stress import _Generator
    recipe = {"seed": 1, "profile": 0, "level": level, "num_dofs": dofs, "num_groups": 1, "modes": [0],
              "lag_bits": "max", "lags": "max", "frames": frames, "posture_entries": 2,
              "values": "constant", "indices": "run0", "units_per_group": units}
    # _Generator: generate() would first decode the stream whole to check it,
    # which is the very cost measured here; the decodes below check it instead.
    return _Generator(recipe).run().stream


# The level-limit streams: (level, DOFs, units asked for); frames are the level's MaxFrames.
PRESETS = {"level3": (3, 1, 1), "level2": (2, 10, 1)}


def largest_unit_frames(stream: bytes, dofs: int) -> int:
    """Output samples of the unit that completes the most frames, fed a unit at a time."""
    import io
    from mbmc.decoder.decoder import StreamDecoder
    from mbmc.io.stream_chunks import unit_pieces
    decoder = StreamDecoder()
    return dofs * max(len(decoder.feed(piece)) for piece in unit_pieces(io.BytesIO(stream)))


def peak_rss(how: str, stream: Path, out: Path) -> int:
    proc = subprocess.run([sys.executable, "-c", CHILD, how, str(stream), str(out)],
                          capture_output=True, text=True, check=True)
    return int(proc.stdout.split()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=500_000)
    parser.add_argument("--units", type=int, default=64, help="segment_data units the frames are split into")
    parser.add_argument("--preset", choices=sorted(PRESETS), help="a level-limit stream instead (see above)")
    args = parser.parse_args(argv)
    if args.preset:
        return preset(args.preset)
    with tempfile.TemporaryDirectory(prefix="mbmc-peak-decode-") as tmp:
        tmp = Path(tmp)
        (tmp / "long.mbmc").write_bytes(long_stream(args.frames, args.units))
        (tmp / "short.mbmc").write_bytes(long_stream(2, 1))
        floor = peak_rss("streaming", tmp / "short.mbmc", tmp / "short.raw")
        whole = peak_rss("whole", tmp / "long.mbmc", tmp / "whole.raw")
        streaming = peak_rss("streaming", tmp / "long.mbmc", tmp / "streaming.raw")
        same = (tmp / "whole.raw").read_bytes() == (tmp / "streaming.raw").read_bytes()
        size = (tmp / "long.mbmc").stat().st_size
    samples = args.frames  # one DOF
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}")
    print(f"stream: {size} bytes, {samples} samples (1 DOF), {args.units} segment_data unit(s); "
          f"outputs identical: {same}")
    print(f"floor (2-frame decode): {floor / 2**20:.1f} MiB peak RSS")
    for name, peak in (("whole", whole), ("streaming", streaming)):
        print(f"{name:>9}: {peak / 2**20:8.1f} MiB peak RSS, {(peak - floor) / samples:6.1f} bytes/sample "
              f"above the floor")
    print(f"streaming / whole (above the floor): {(streaming - floor) / max(whole - floor, 1):.2f}")
    return 0 if same else 1


def preset(name: str) -> int:
    from mbmc.syntax.levels import LEVELS
    from mbmc.syntax.units import split_units
    level, dofs, units = PRESETS[name]
    frames = LEVELS[level].MaxFrames
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}")
    with tempfile.TemporaryDirectory(prefix="mbmc-peak-decode-") as tmp:
        tmp = Path(tmp)
        stream = long_stream(frames, units, level, dofs)
        (tmp / "long.mbmc").write_bytes(stream)
        (tmp / "short.mbmc").write_bytes(long_stream(2, 1, level, dofs))
        floor = peak_rss("streaming", tmp / "short.mbmc", tmp / "short.raw")
        peak = peak_rss("streaming", tmp / "long.mbmc", tmp / "long.raw")
        written = (tmp / "long.raw").stat().st_size
    unit = largest_unit_frames(stream, dofs)
    goal = 64e6 + 8 * unit
    print(f"{name}: level {level}, {dofs} DOF(s), {frames} frames, {len(stream)} bytes in "
          f"{len(split_units(stream))} units; {written // 4} samples written; largest unit's output "
          f"{unit} samples")
    print(f"mbmc decode peak RSS {peak / 1e6:.1f} MB (floor {floor / 1e6:.1f} MB); goal 64 MB + 8 bytes x "
          f"{unit} = {goal / 1e6:.1f} MB: {'met' if peak <= goal else 'NOT met'}")
    return 0 if peak <= goal else 1


if __name__ == "__main__":
    sys.exit(main())
