"""Peak memory and time of decoding a large legal stream of the highest level.

Builds a level-3, profile-1 (Model) stream at the level's limits, scaled by
``--scale`` (1.0 is the largest practical one): 512 DOFs in 32 gesture
groups of 16 DOFs, each group with a posture table of 4096 entries and a
gesture table of 1024 entries x 64 samples (2^20 samples per group,
2^25 gesture samples in all; a table of 2^23 samples would need a group of
128 DOFs), 8-bit columns, and segment data of ``--frames`` frames per
group in segments of up to 2^10 frames. Then decodes it with the streaming
decoder (frames are counted and dropped as they come out, so the figure is
the decoder's own state, not the output) and reports time, the peak of
traced Python allocations (tracemalloc; makes the decode ~2x slower) and
the process's peak RSS (getrusage maxrss).

Table payloads are written with numpy bit packing, checked against
``mbmc.encoder.stream_writer``'s builders on a small table (those build a
dict per sample and are too slow and big for millions of samples); the
sequence header and segment data use the stream_writer builders.

Usage: python tools/peak_memory.py [--scale 0.25] [--frames 4096] [--no-tracemalloc]
Prints the figures; writes nothing.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc

import numpy as np

from mbmc.decoder.decoder import StreamDecoder
from mbmc.decoder.segments import KIND_FALLBACK, KIND_GESTURE
from mbmc.encoder.stream_writer import (CodedSegment, GroupLayout, StreamLayout, gesture_table_payload,
                                        posture_table_payload, segment_data_payload, sequence_header_payload)
from mbmc.writer.syntax import build_syntax
from mbmc.syntax.levels import LEVELS, MODE_GESTURE
from mbmc.syntax.structures import (GESTURE_TABLE_HEADER, POSTURE_TABLE_HEADER, STREAM_SIGNATURE,
                                    UNIT_END_OF_STREAM, UNIT_GESTURE_TABLE, UNIT_POSTURE_TABLE,
                                    UNIT_SEGMENT_DATA, UNIT_SEQUENCE_HEADER, level_limits)
from mbmc.writer.units import build_unit

LEVEL = 3
COLUMN_BITS = 8


def table_payload(group: int, values: np.ndarray, *, gesture: bool) -> bytes:
    """A table unit payload; values (M, K) posture or (M, L, K) gesture, 0..255."""
    k = values.shape[-1]
    header = {"table_group": group, "table_num_dofs": k, "num_entries": values.shape[0],
              "columns": [{"column_min": 0, "column_bits": COLUMN_BITS}] * k}
    if gesture:
        header["entry_length"] = values.shape[1]
    syntax = GESTURE_TABLE_HEADER if gesture else POSTURE_TABLE_HEADER
    bits = build_syntax(syntax, header, limits=level_limits(LEVEL)).bits
    entry_bits = np.unpackbits(values.astype(np.uint8).reshape(-1))
    trailing = [1] + [0] * ((-(len(bits) + len(entry_bits) + 1)) % 8)
    all_bits = np.concatenate([np.array(bits, np.uint8), entry_bits, np.array(trailing, np.uint8)])
    return np.packbits(all_bits).tobytes()


def check_table_writer() -> None:
    rng = np.random.default_rng(0)
    p = rng.integers(0, 256, (5, 3))
    p[0] = 0
    p[1] = 255   # every column spans the full 8 bits, as table_payload declares
    g = rng.integers(0, 256, (3, 4, 3))
    g[0, 0] = 0
    g[1, 1] = 255
    assert table_payload(2, p, gesture=False) == posture_table_payload(2, p, LEVEL)
    assert table_payload(2, g, gesture=True) == gesture_table_payload(2, g, LEVEL)


def build_stream(scale: float, frames: int) -> tuple[bytes, dict]:
    level = LEVELS[LEVEL]
    groups = max(1, int(round(level.MaxGroups * scale)))
    dofs_per_group = level.MaxDofs // level.MaxGroups
    posture_entries = max(2, int(level.MaxPostureEntries * scale))
    gesture_entries = max(2, int(level.MaxGestureEntries * scale))
    length = level.MaxGestureLength
    num_dofs = groups * dofs_per_group
    layout = StreamLayout(
        profile=1, level=LEVEL, frame_rate_num=30, frame_rate_den=1, num_frames=frames, length_unit="cm",
        dof_names=[f"dof{i}" for i in range(num_dofs)], dof_kinds=[0] * num_dofs, dof_steps=[(1, -2)] * num_dofs,
        groups=[GroupLayout(f"g{g}", MODE_GESTURE, list(range(g * dofs_per_group, (g + 1) * dofs_per_group)),
                            level.MaxLagBits, blend_length=8) for g in range(groups)])
    rng = np.random.default_rng(1)
    units = [(UNIT_SEQUENCE_HEADER, sequence_header_payload(layout))]
    for g in range(groups):
        posture = rng.integers(0, 256, (posture_entries, dofs_per_group))
        gesture = rng.integers(0, 256, (gesture_entries, length, dofs_per_group))
        posture[0], gesture[0, 0] = 0, 0
        posture[1], gesture[1, 1] = 255, 255
        units.append((UNIT_POSTURE_TABLE, table_payload(g, posture, gesture=False)))
        units.append((UNIT_GESTURE_TABLE, table_payload(g, gesture, gesture=True)))
    for g, group in enumerate(layout.groups):
        segments, frame = [], 0
        while frame < frames - 1:
            lag = min(int(rng.integers(1, 1 << level.MaxLagBits)), frames - 1 - frame)
            kind = KIND_FALLBACK if rng.random() < 0.2 else KIND_GESTURE
            index = int(rng.integers(0, posture_entries if kind == KIND_FALLBACK else gesture_entries))
            segments.append(CodedSegment(kind, lag, index))
            frame += lag
        units.append((UNIT_SEGMENT_DATA, segment_data_payload(g, group, 0, LEVEL, segments, posture_entries,
                                                              gesture_entries, initial_index=0)))
    units.append((UNIT_END_OF_STREAM, b""))
    stream = STREAM_SIGNATURE + b"".join(build_unit(t, p) for t, p in units)
    shape = {"groups": groups, "dofs": num_dofs, "posture_entries": posture_entries,
             "gesture_entries": gesture_entries, "gesture_length": length, "frames": frames,
             "table_samples": groups * dofs_per_group * (posture_entries + gesture_entries * length),
             "stream_bytes": len(stream)}
    return stream, shape


def decode(stream: bytes, *, chunk: int = 1 << 16) -> tuple[int, float]:
    decoder = StreamDecoder()
    count = 0
    start = time.perf_counter()
    for i in range(0, len(stream), chunk):
        count += len(decoder.feed(stream[i:i + chunk]))
    decoder.finish()
    return count, time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scale", type=float, default=1.0, help="fraction of the level's groups and table sizes")
    parser.add_argument("--frames", type=int, default=4096)
    parser.add_argument("--no-tracemalloc", action="store_true")
    args = parser.parse_args(argv)
    check_table_writer()
    stream, shape = build_stream(args.scale, args.frames)
    for key, value in shape.items():
        print(f"{key:<16} {value}")
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    frames, seconds = decode(stream)
    rss_after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert frames == args.frames
    print(f"decode time      {seconds:.1f} s ({shape['table_samples'] / seconds / 1e6:.2f} M table samples/s)")
    print(f"peak RSS         {rss_after / 1024:.0f} MB (grew {(rss_after - rss_before) / 1024:.0f} MB "
          f"while decoding; {1024 * (rss_after - rss_before) / max(shape['table_samples'], 1):.1f} "
          f"bytes per table sample)")
    if not args.no_tracemalloc:
        tracemalloc.start()
        decode(stream)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        print(f"traced peak      {peak / 1e6:.0f} MB ({peak / max(shape['table_samples'], 1):.1f} bytes "
              f"per table sample)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
