"""Running the CTC: clips through configurations, in worker processes or in this one."""

from __future__ import annotations

import sys
from pathlib import Path

from .bdrate import summarise
from .clips import CtcClip, load_clip
from .configs import ANCHOR, select
from .measure import measure_clip


def _log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def code_path(job: tuple) -> tuple[str, dict]:
    """Worker: (clip path, configuration names, quick) -> (clip name, results)."""
    path, names, quick = job
    clip = load_clip(Path(path))
    _log(f"{clip.name} ({clip.kind}, {clip.duration:.1f} s coded, {clip.motion.frame_rate:g} Hz source)")
    return clip.name, measure_clip(clip, select(names), quick=quick, log=_log)


def run_paths(paths: list[Path], names=None, *, quick: bool = False, jobs: int = 1, worker=None) -> dict:
    """Results of every clip file, longest first across ``jobs`` processes, in
    the order given; ``worker`` (a module-level function of the job (path, names,
    quick), default code_path) measures one clip. Configurations registered
    outside mbmc.ctc.configs exist only in this process: run them with jobs=1."""
    worker = worker or code_path
    work = sorted(((str(p), names, quick) for p in paths), key=lambda j: -Path(j[0]).stat().st_size)
    if jobs > 1:
        import multiprocessing
        with multiprocessing.get_context("spawn").Pool(jobs) as pool:
            done = dict(pool.imap_unordered(worker, work))
    else:
        done = dict(map(worker, work))
    return {Path(p).stem: done[Path(p).stem] for p in paths}


def run_clips(clips: list[CtcClip], names=None, *, quick: bool = False, log=None) -> dict:
    """Results of clips already in memory (built-in motions, tests)."""
    configs = select(names)
    return {c.name: measure_clip(c, configs, quick=quick, log=log) for c in clips}


def results_with_bd(clips: dict) -> dict:
    return {"clips": clips, "bd_rate": summarise(clips, ANCHOR)}
