"""Render original and decoded poses side by side, like the seed's Figures 8-6b and 8-8b.

    .venv/bin/python tools/render_poses.py CLIP.bvh --mode posture [--param 20] -o strip.png
        [--gif out.gif] [--train OTHER.bvh ...] [--count 8] [--interval 1.0] [--start 0]
        [--azimuth 30] [--seconds 10]

Codes the clip at 30 Hz with the given mode and rate parameter (posture d,
gesture e or hybrid quality; the mode's default when omitted), decodes the
stream, and draws wireframe skeletons by forward kinematics: the original
in the top row, the decoded motion below, ``--count`` frames ``--interval``
seconds apart. Tables are trained on the ``--train`` clips (same skeleton)
or, without them, on the clip itself (what ``mbmc encode`` does without
``--tables``). ``--gif`` also writes an animation of both, when Pillow is
installed (matplotlib's PillowWriter).

The view is an orthographic projection of BVH's Y-up world, turned by
``--azimuth`` degrees about the vertical; each panel is centred on the
original figure's position (the root, or the first branching joint of the
root chain) at that frame, so a walking figure stays in view.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from mbmc.decoder.decoder import decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare, root_chain
from mbmc.encoder.training import train_tables
from mbmc.errors import MbmcError, ParameterError
from mbmc.io.atomic import atomic_path
from mbmc.io.bvh import read_bvh
from mbmc.metrics import dequantise, evaluate
from mbmc.motion.fk import forward_kinematics, point_parents
from mbmc.motion.motion import Motion

PARAMS = {"posture": "distance", "gesture": "threshold", "hybrid": "quality"}


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        original, decoded, parents, title = code_and_decode(args)
        draw_strip(original, decoded, parents, args, title)
        print(f"wrote {args.output}", file=sys.stderr)
        if args.gif:
            if write_gif(original, decoded, parents, args, title):
                print(f"wrote {args.gif}", file=sys.stderr)
    except MbmcError as exc:
        print(f"render_poses: error: {exc}", file=sys.stderr)
        return 1
    return 0


def code_and_decode(args):
    """World points (frames, points, 3) of the original and decoded motion, the
    parent of every point, and a title line."""
    motion = _cut(read_bvh(args.clip), args.seconds)
    params = EncoderParams(mode=args.mode, **({PARAMS[args.mode]: args.param} if args.param is not None else {}))
    prepared = prepare(motion, frame_rate=params.frame_rate)
    tables = None
    if args.train:
        modes = [params.mode_of(n) for n in prepared.group_names]
        training = [prepare(_cut(read_bvh(p), None), frame_rate=params.frame_rate) for p in args.train]
        tables = train_tables(training, params, modes)
    result = encode(motion, params, tables=tables, prepared=prepared)
    samples = decode_stream(result.stream, library=result.library).samples()
    values = dequantise(samples, prepared.steps)
    skeleton = prepared.motion.skeleton
    original = forward_kinematics(skeleton, prepared.motion.values, include_end_sites=True)
    decoded = forward_kinematics(skeleton, values, include_end_sites=True)
    m = evaluate(result)
    value = getattr(params, PARAMS[args.mode])
    title = (f"{Path(args.clip).stem}: {args.mode} {PARAMS[args.mode]}={value:g}, "
             f"{8 * result.unit_bytes.get('segments', 0) / result.duration:.0f} bit/s payload, "
             f"VPSNR {m['vpsnr_db']:.1f} dB, joint RMS {m['joint_rms_cm']:.1f} file units "
             f"({'tables from the clip itself' if tables is None else f'tables from {len(args.train)} other clip(s)'})")
    parents = drawn_parents(skeleton)
    centre = max(root_chain(skeleton))  # the figure's position (Bandai: Hips, not joint_Root)
    return original - original[:, centre:centre + 1], decoded - original[:, centre:centre + 1], parents, title


def drawn_parents(skeleton) -> np.ndarray:
    """The parent of every point, -1 where no bone is drawn: the root and, above the
    figure's position, the placeholder joints of the root chain (Bandai's joint_Root
    sits at the world origin; a bone from it to the hips would cross the picture)."""
    parents = point_parents(skeleton, include_end_sites=True).copy()
    chain = root_chain(skeleton)
    for point, parent in enumerate(parents):
        if parent in chain and point in chain:
            parents[point] = -1
    return parents


def _cut(motion: Motion, seconds: float | None) -> Motion:
    if seconds is None:
        return motion
    keep = max(2, min(motion.num_frames, int(round(seconds * motion.frame_rate))))
    return Motion(motion.skeleton, motion.frame_rate, motion.values[:keep], motion.length_unit, motion.name)


def project(points: np.ndarray, azimuth_deg: float) -> np.ndarray:
    """(..., 3) Y-up world points to (..., 2) screen points, turned about Y."""
    a = math.radians(azimuth_deg)
    x = points[..., 0] * math.cos(a) + points[..., 2] * math.sin(a)
    return np.stack([x, points[..., 1]], axis=-1)


def frame_indices(frames: int, rate: float, args) -> list[int]:
    start = int(round(args.start * rate))
    step = max(1, int(round(args.interval * rate)))
    picked = [start + i * step for i in range(args.count)]
    picked = [f for f in picked if f < frames]
    if not picked:
        raise ParameterError(f"no frame to draw: the clip has {frames} frames at {rate:g} Hz")
    return picked


def _draw_pose(ax, pts2: np.ndarray, parents: np.ndarray, colour: str) -> None:
    drawn = [p for p, parent in enumerate(parents) if parent >= 0]
    for child in drawn:
        ax.plot(*zip(pts2[parents[child]], pts2[child]), color=colour, linewidth=1.4)
    ax.plot(pts2[drawn, 0], pts2[drawn, 1], ".", color=colour, markersize=2.5)


def _limits(original2: np.ndarray, decoded2: np.ndarray, parents: np.ndarray, frames: list[int]) -> float:
    """Half the side of every panel's square view (centred on the figure's position,
    the origin after code_and_decode): large enough for every drawn pose."""
    drawn = [p for p, parent in enumerate(parents) if parent >= 0]
    half = max(float(np.abs(pts[frames][:, drawn]).max()) for pts in (original2, decoded2))
    return 1.08 * half or 1.0


def draw_strip(original, decoded, parents, args, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    frames = frame_indices(original.shape[0], 30.0, args)
    o2, d2 = project(original, args.azimuth), project(decoded, args.azimuth)
    half = _limits(o2, d2, parents, frames)
    fig, axes = plt.subplots(2, len(frames), figsize=(1.7 * len(frames), 4.2), squeeze=False)
    for col, f in enumerate(frames):
        for row, (pts, colour, label) in enumerate(((o2, "black", "original"), (d2, "tab:red", "decoded"))):
            ax = axes[row][col]
            _pose_panel(ax, pts[f], parents, colour, half)
            if row == 0:
                ax.set_title(f"{f / 30.0:.1f} s", fontsize=8)
            if col == 0:
                ax.set_ylabel(label, fontsize=9)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    with atomic_path(args.output) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def _pose_panel(ax, points, parents, colour, half: float) -> None:
    """One pose on square, unmarked axes of half-width ``half``."""
    _draw_pose(ax, points, parents, colour)
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def write_gif(original, decoded, parents, args, title: str) -> bool:
    try:
        import PIL  # noqa: F401  (PillowWriter needs it)
    except ImportError:
        print("render_poses: Pillow is not installed; no GIF written", file=sys.stderr)
        return False
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    o2, d2 = project(original, args.azimuth), project(decoded, args.azimuth)
    shown = list(range(0, original.shape[0], 2))  # 15 frames per second of motion
    half = _limits(o2, d2, parents, shown)
    fig, axes = plt.subplots(1, 2, figsize=(6, 3.4))
    fig.suptitle(title, fontsize=7)

    def update(i):
        f = shown[i]
        for ax, pts, colour, label in ((axes[0], o2, "black", "original"), (axes[1], d2, "tab:red", "decoded")):
            ax.clear()
            _pose_panel(ax, pts[f], parents, colour, half)
            ax.set_title(f"{label}  {f / 30.0:.1f} s", fontsize=8)
        return []

    animation = FuncAnimation(fig, update, frames=len(shown))
    with atomic_path(args.gif) as tmp:
        animation.save(tmp, writer=PillowWriter(fps=15), dpi=80)
    plt.close(fig)
    return True


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("clip", metavar="CLIP.bvh")
    p.add_argument("--mode", choices=sorted(PARAMS), required=True)
    p.add_argument("--param", type=float, help="posture d, gesture e or hybrid quality (mode default if omitted)")
    p.add_argument("-o", "--output", required=True, metavar="STRIP.png")
    p.add_argument("--gif", metavar="OUT.gif", help="also write an animation (needs Pillow)")
    p.add_argument("--train", nargs="+", metavar="OTHER.bvh",
                   help="train the tables on these clips (default: on the clip itself)")
    p.add_argument("--count", type=int, default=8, help="poses in the strip (default 8)")
    p.add_argument("--interval", type=float, default=1.0, help="seconds between poses (default 1)")
    p.add_argument("--start", type=float, default=0.0, help="time of the first pose, s (default 0)")
    p.add_argument("--azimuth", type=float, default=30.0, help="view turned about the vertical, degrees")
    p.add_argument("--seconds", type=float, default=None, help="code only the first S seconds")
    return p


if __name__ == "__main__":
    sys.exit(main())
