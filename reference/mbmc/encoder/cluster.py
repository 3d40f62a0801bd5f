"""Training and batch coding over many clips, in one process or on a Dask
cluster (informative).

The expensive work is per clip: reading and preparing it, its training
features (forward kinematics, gesture segmentation), or encoding and
evaluating it. That is mapped over the clips; what comes back is reduced
in clip order (:mod:`mbmc.encoder.training`), so the tables are the same
bytes whether the map ran here, on one worker or on a hundred.

Engine: Dask distributed (optional extra ``mbmc[cluster]``). It is pure
Python, starts a local cluster on the loopback interface in a second, and
its Client is the same API for a laptop's processes and for a scheduler
on another machine (``--scheduler tcp://host:8786``). Nothing here imports
Dask unless a run asks for it (``--workers N`` or ``--scheduler ADDRESS``).
On a real cluster the clips (and, for batch runs, the output folder) must
be at the same paths on every worker, as with any shared filesystem.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable

from ..errors import ParameterError
from .params import EncoderParams

DASK_MISSING = ("--workers/--scheduler need Dask: pip install 'mbmc[cluster]' "
                "(dask and distributed)")


class _Quiet:
    def update(self, done: int, note: str = "") -> None:
        pass

    def done(self, note: str = "") -> None:
        pass


#: What reports progress: ``factory(label, total)`` -> an object with
#: ``update(done)`` and ``done()`` (the CLI passes mbmc.cli.progress.Progress).
ProgressFactory = Callable[[str, int], object]


def _quiet(label: str, total: int):
    return _Quiet()


class LocalRunner:
    """The default: every task in this process, one after another.

    A runner has two calls: ``map(fn, items, *args, label=, progress=)`` runs
    ``fn(item, *args)`` for every item (an item may be a handle from an
    earlier map), reports to ``progress`` (a ProgressFactory) and returns
    handles in item order once all are done;
    ``results(handles)`` turns handles into values. Here handles are the
    values themselves."""

    workers = 1

    def map(self, fn: Callable, items: list, *args, label: str = "",
            progress: ProgressFactory = _quiet) -> list:
        progress = progress(label, len(items))
        out = []
        for i, item in enumerate(items):
            out.append(fn(item, *args))
            progress.update(i + 1)
        progress.done()
        return out

    def results(self, handles: list) -> list:
        return list(handles)

    def close(self) -> None:
        pass


class DaskRunner:
    """Tasks on a Dask cluster: a new LocalCluster of ``workers`` processes on
    127.0.0.1, or the scheduler at ``address``. Results of a map stay on the
    workers until gathered, so a clip prepared once is used where it is."""

    def __init__(self, *, workers: int | None = None, address: str | None = None,
                 processes: bool = True, threads_per_worker: int = 1):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ParameterError(DASK_MISSING) from None
        if address:
            try:
                self.client = Client(address, timeout=30)
            except (OSError, TimeoutError) as exc:
                raise ParameterError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
            self.cluster = None
        else:
            if workers is None or workers < 1:
                raise ParameterError(f"--workers must be >= 1, got {workers}")
            self.cluster = LocalCluster(n_workers=workers, threads_per_worker=threads_per_worker,
                                        processes=processes, host="127.0.0.1", protocol="tcp",
                                        silence_logs=logging.ERROR,  # no nanny chatter on stderr
                                        dashboard_address=":0")  # HTTP on a free port, never 8787
            self.client = Client(self.cluster)
        self.workers = len(self.client.scheduler_info()["workers"])

    def map(self, fn: Callable, items: list, *args, label: str = "",
            progress: ProgressFactory = _quiet) -> list:
        from distributed import as_completed
        # One task per item; items may be futures of an earlier map, which
        # then stay on the worker that holds them.
        futures = [self.client.submit(fn, item, *args, pure=False) for item in items]
        progress = progress(f"{label} ({self.workers} workers)", len(futures))
        for done, future in enumerate(as_completed(futures), start=1):
            if future.status == "error":
                future.result()  # raises the task's own error (MbmcError pickles whole)
            progress.update(done)
        progress.done()
        return futures

    def results(self, handles: list) -> list:
        return self.client.gather(handles)

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def make_runner(workers: int | None = None, scheduler: str | None = None, **kwargs):
    """LocalRunner unless ``workers`` or ``scheduler`` asks for Dask."""
    if scheduler or workers is not None:
        return DaskRunner(workers=workers, address=scheduler, **kwargs)
    return LocalRunner()


# --- training -------------------------------------------------------------

def _prepare_task(clip: str, frame_rate: float | None):
    from .corpus import load_prepared
    return load_prepared(clip, frame_rate)


def _summary_task(prepared_and_name, params: EncoderParams):
    from .training import summarise_clip
    prepared, name = prepared_and_name
    return summarise_clip(prepared, [params.mode_of(n) for n in prepared.group_names], name)


def _features_task(prepared, params: EncoderParams, centres, skeleton, clip_candidates: bool):
    from .training import clip_features
    return clip_features(prepared, params, [params.mode_of(n) for n in prepared.group_names],
                         centres, skeleton=skeleton, clip_candidates=clip_candidates)


@dataclass
class TrainedModel:
    tables: object            # TableSet
    first: object             # the first clip prepared: the layout of the table file
    modes: list[int]
    clips: list[str]
    frames: int
    features: list            # per clip ClipFeatures, in clip order (to refit smaller tables)


def train_corpus(clips: list[str], params: EncoderParams, runner=None, *,
                 clip_candidates: bool = False, progress: ProgressFactory = _quiet) -> TrainedModel:
    """Tables from clips (paths or builtin:NAME), mapped over ``runner``."""
    from .training import check_summaries, reduce_centres, tables_from_features
    if not clips:
        raise ParameterError("no training clip")
    runner = runner or LocalRunner()
    prepared = runner.map(_prepare_task, clips, params.frame_rate, label="preparing clips",
                          progress=progress)
    summaries = runner.results(runner.map(_summary_task, list(zip(prepared, clips)), params))
    check_summaries(summaries)
    centres = reduce_centres(summaries)
    first = runner.results(prepared[:1])[0]
    features = runner.results(runner.map(_features_task, prepared, params, centres, first.motion.skeleton,
                                         clip_candidates, label="training features", progress=progress))
    modes = [params.mode_of(n) for n in first.group_names]
    building = progress("building tables", 0)
    tables = tables_from_features(summaries[0].signature, features, first, params, modes)
    building.done()
    return TrainedModel(tables, first, modes, list(clips), sum(s.frames for s in summaries), features)


# --- batch encode and evaluate ----------------------------------------------

@lru_cache(maxsize=4)
def _tables_of(paths: tuple[str, ...], stamp: tuple):
    from .table_file import merge_table_files
    return merge_table_files(list(paths))[0]


def _encode_task(job: tuple[str, str], params: EncoderParams, table_paths: tuple[str, ...]) -> dict:
    """One clip's row; a clip that fails gives a row with its one-line error,
    so one bad clip does not stop a library."""
    from ..errors import MbmcError
    try:
        return _encode_one(job, params, table_paths)
    except MbmcError as exc:
        text = str(exc)
        return {"clip": job[0], "error": text if text.startswith(job[0]) else f"{job[0]}: {text}"}


def _encode_one(job: tuple[str, str], params: EncoderParams, table_paths: tuple[str, ...]) -> dict:
    from ..cli.eval import evaluate_stream  # the figures of 'mbmc eval', computed where the clip is
    from ..io.atomic import write_bytes_atomic
    from .corpus import load_clip
    from .encode import encode
    clip, output = job
    stamp = tuple(Path(p).stat().st_mtime_ns for p in table_paths)
    tables = _tables_of(table_paths, stamp) if table_paths else None
    result = encode(load_clip(clip), params, tables=tables)
    write_bytes_atomic(output, result.stream)
    row = {"clip": clip, "stream": output, "frames": result.prepared.num_frames,
           "bytes": len(result.stream)}
    if not clip.startswith("builtin:"):
        report = evaluate_stream(output, clip, tables=list(table_paths) or None)
        row.update({k: report[k] for k in ("bits_per_second", "bits_per_second_without_tables",
                                           "snr_db", "vpsnr_db", "joint_rms_cm", "joint_max_cm")})
    return row


def output_names(clips: list[str], folder: str) -> list[str]:
    """``folder/STEM.mbmc`` per clip; two clips of one stem are an error."""
    outputs, seen = [], {}
    for clip in clips:
        stem = clip.split(":", 1)[1] if clip.startswith("builtin:") else Path(clip).stem
        if stem in seen:
            raise ParameterError(f"two clips would both be coded to {stem}.mbmc: {seen[stem]} and {clip}")
        seen[stem] = clip
        outputs.append(str(Path(folder) / f"{stem}.mbmc"))
    return outputs


def batch_encode(clips: list[str], folder: str, params: EncoderParams, table_paths: list[str],
                 runner=None, *, progress: ProgressFactory = _quiet) -> list[dict]:
    """Encode (and, for BVH clips, evaluate) every clip into ``folder``; rows in
    clip order, a clip that failed as ``{"clip", "error"}``."""
    runner = runner or LocalRunner()
    outputs = output_names(clips, folder)
    Path(folder).mkdir(parents=True, exist_ok=True)
    tables = tuple(str(Path(p).resolve()) for p in table_paths or [])
    jobs = list(zip(clips, outputs))
    return runner.results(runner.map(_encode_task, jobs, params, tables, label="encoding clips",
                                     progress=progress))
