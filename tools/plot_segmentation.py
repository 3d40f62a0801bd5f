"""Plot the gesture segmentation (seed 8.2.2) of one DOF group, like the seed's Figure 8-4b.

    python tools/plot_segmentation.py CLIP.bvh --group right_arm --dof 2 \\
        --frame-rate 30 -o out.png [--start S --seconds T] [--posture-distance D]

Panels, sharing a time axis in seconds:

1. the chosen DOF of the group with the gesture boundaries (and, with
   ``--posture-distance``, the posture boundaries of (8-1) for comparison,
   as in Figure 8-3);
2. the group speed omega (8-2) and the threshold zeta (8-4) at the top-level beta;
3. the acceleration alpha (8-3) and its zero line.

Speed and acceleration are drawn per second (the segmentation itself works
per frame; the scale does not change where boundaries fall).  The whole clip
is segmented, then the requested time window is drawn, so boundaries near
the window's edges are the real ones.

Gesture options default to ``GestureSegmentationParams().for_frame_rate(rate)``;
``--beta`` etc. override the 30 Hz values before scaling.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from mbmc.encoder.gesture_segmentation import (GestureSegmentationParams, gesture_segment,
                                               smoothed_speed, speed_and_acceleration)
from mbmc.errors import MbmcError, ParameterError
from mbmc.io.atomic import atomic_path
from mbmc.io.bvh import read_bvh


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        figure_path = plot(args)
    except MbmcError as exc:
        print(f"plot_segmentation: error: {exc}", file=sys.stderr)
        return 1
    print(figure_path)
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("clip", help="BVH file")
    p.add_argument("--group", required=True, help="group name from the default group map")
    p.add_argument("--dof", type=int, default=0, help="index of the DOF within the group to draw")
    p.add_argument("--frame-rate", type=float, default=None,
                   help="resample to this rate first (default: the clip's own rate)")
    p.add_argument("-o", "--output", required=True, help="PNG to write")
    p.add_argument("--start", type=float, default=0.0, help="first second to draw")
    p.add_argument("--seconds", type=float, default=None, help="how many seconds to draw (default: all)")
    p.add_argument("--posture-distance", type=float, default=None,
                   help="also draw the posture segmentation (8-1) with this distance d")
    defaults = GestureSegmentationParams()
    for name in ("beta", "beta_step", "beta_max"):
        p.add_argument(f"--{name.replace('_', '-')}", type=float, default=getattr(defaults, name))
    for name in ("window", "filter_length", "min_length", "max_length", "absolute_max_length"):
        p.add_argument(f"--{name.replace('_', '-')}", type=int, default=getattr(defaults, name),
                       help="30 Hz value" if name != "absolute_max_length" else "frames (level limit)")
    p.add_argument("--filter-shape", default=defaults.filter_shape, choices=("hann", "box"))
    p.add_argument("--candidates-per-window", default=defaults.candidates_per_window,
                   choices=("lowest", "all"))
    return p


def load_group(clip: str, group: str, frame_rate: float | None) -> tuple[np.ndarray, list[str], float]:
    """(frames, K) unwrapped values of ``group``, its DOF names, and the frame rate."""
    from mbmc.motion.groups import default_group_map
    from mbmc.motion.signal import resample, unwrap_angles

    motion = read_bvh(clip)
    if frame_rate is not None and abs(frame_rate - motion.frame_rate) > 1e-6 * frame_rate:
        motion = resample(motion, frame_rate)
    groups = default_group_map(motion.skeleton)
    names = list(groups.names)
    if group not in names:
        raise ParameterError(f"{clip}: no group {group!r}; this skeleton has {', '.join(names)}")
    dofs = np.asarray(groups.dofs[names.index(group)], dtype=np.int64)
    if dofs.size == 0:
        raise ParameterError(f"{clip}: group {group!r} has no DOFs on this skeleton")
    values = unwrap_angles(motion.values[:, dofs], motion.skeleton.dof_is_rotation[dofs])
    dof_names = [motion.dof_names[i] for i in dofs]
    return np.asarray(values, dtype=np.float64), dof_names, float(motion.frame_rate)


def posture_boundaries(values: np.ndarray, distance: float) -> tuple[np.ndarray, np.ndarray]:
    """Path length s(n) of (8-1) and the first frames where it passes k * d, k = 1, 2, ...

    A plain comparison aid for the figure, not the encoder's posture segmenter.
    """
    if not distance > 0:
        raise ParameterError(f"--posture-distance must be > 0, got {distance}")
    step = np.sqrt(np.sum(np.diff(values, axis=0) ** 2, axis=1))
    s = np.concatenate(([0.0], np.cumsum(step)))
    marks = np.arange(1, int(s[-1] // distance) + 1) * distance
    frames = np.searchsorted(s, marks, side="left")
    inner = np.unique(frames[(frames > 0) & (frames < len(s) - 1)])
    return s, np.concatenate(([0], inner, [len(s) - 1]))


def plot(args: argparse.Namespace) -> Path:
    values, dof_names, rate = load_group(args.clip, args.group, args.frame_rate)
    if not 0 <= args.dof < values.shape[1]:
        raise ParameterError(f"--dof {args.dof} out of range: group {args.group!r} has "
                             f"{values.shape[1]} DOFs ({', '.join(dof_names)})")
    params = _params(args).for_frame_rate(rate)
    boundaries = gesture_segment(values, params)
    omega, alpha = speed_and_acceleration(values, params.window)
    zeta = params.beta * smoothed_speed(omega, params)
    posture = posture_boundaries(values, args.posture_distance) if args.posture_distance else None

    first = max(0, int(round(args.start * rate)))
    last = values.shape[0] if args.seconds is None else min(values.shape[0],
                                                          first + int(round(args.seconds * rate)) + 1)
    if last - first < 2:
        raise ParameterError(f"--start {args.start} / --seconds {args.seconds} select no frames "
                             f"(clip has {values.shape[0]} frames at {rate:g} Hz)")
    view = slice(first, last)
    t = np.arange(values.shape[0]) / rate
    shown = boundaries[(boundaries >= first) & (boundaries < last)]

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(11, 7.5),
                             gridspec_kw={"height_ratios": [2, 1.3, 1]})
    ax_sig, ax_speed, ax_acc = axes
    ax_sig.plot(t[view], values[view, args.dof], color="black", lw=1.2, label=dof_names[args.dof])
    ax_sig.plot(t[shown], values[shown, args.dof], "o", color="tab:red", ms=4,
                label=f"gesture boundaries ({len(boundaries) - 1} segments)")
    for ax in axes:
        for b in shown:
            ax.axvline(t[b], color="tab:red", lw=0.6, alpha=0.5)
    if posture is not None:
        s, pb = posture
        pshown = pb[(pb >= first) & (pb < last)]
        ax_sig.plot(t[pshown], values[pshown, args.dof], "x", color="tab:blue", ms=6,
                    label=f"posture boundaries, d={args.posture_distance:g} ({len(pb) - 1} segments)")
        ax_s = ax_sig.twinx()
        ax_s.plot(t[view], s[view], color="tab:blue", lw=0.8, alpha=0.5)
        ax_s.set_ylabel("s(n) (8-1)", color="tab:blue")
    ax_sig.set_ylabel(dof_names[args.dof])
    ax_sig.legend(loc="upper left", fontsize=8)
    ax_sig.set_title(f"{Path(args.clip).name}  group {args.group}  ({values.shape[1]} DOFs, "
                     f"{rate:g} Hz)   beta={params.beta:g}..{params.beta_max:g}  "
                     f"M={params.filter_length} ({params.filter_shape})  "
                     f"len {params.min_length}..{params.max_length} (cap {params.absolute_max_length})",
                     fontsize=9)

    ax_speed.plot(t[view], omega[view] * rate, color="tab:green", lw=1, label="speed omega (8-2)")
    ax_speed.plot(t[view], zeta[view] * rate, color="tab:orange", lw=1, ls="--",
                  label=f"threshold zeta (8-4), beta={params.beta:g}")
    ax_speed.set_ylabel("per second")
    ax_speed.legend(loc="upper left", fontsize=8)

    ax_acc.plot(t[view], alpha[view] * rate * rate, color="tab:purple", lw=1,
                label="acceleration alpha (8-3)")
    ax_acc.axhline(0, color="gray", lw=0.6)
    ax_acc.set_ylabel("per second^2")
    ax_acc.set_xlabel("time (s)")
    ax_acc.legend(loc="upper left", fontsize=8)
    fig.tight_layout()

    out = Path(args.output)
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return out


def _params(args: argparse.Namespace) -> GestureSegmentationParams:
    names = ("beta", "beta_step", "beta_max", "window", "filter_length", "filter_shape",
             "candidates_per_window", "min_length", "max_length", "absolute_max_length")
    return replace(GestureSegmentationParams(), **{n: getattr(args, n) for n in names})


if __name__ == "__main__":
    raise SystemExit(main())
