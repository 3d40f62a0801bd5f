"""Models: `mbmc train` over clips and folders, table files valid at some level,
the bulk table writer, and training / batch coding on a Dask cluster."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from conftest import mocap_dir
from mbmc.cli import main as cli_main
from mbmc.decoder.decoder import decode_stream, load_table_library
from mbmc.encoder import stream_writer, table_packing
from mbmc.encoder.angles import circular_centres
from mbmc.encoder.cluster import LocalRunner, batch_encode, train_corpus
from mbmc.encoder.corpus import collect_clips, skeleton_difference
from mbmc.encoder.params import EncoderParams
from mbmc.encoder.prepare import prepare
from mbmc.encoder.table_file import read_table_file, table_file_bytes, table_file_level
from mbmc.encoder.training import reduce_centres, summarise_clip
from mbmc.errors import BvhError, MbmcError, ParameterError, SkeletonMismatchError
from mbmc.io.bvh import format_bvh
from mbmc.motion.builtin import builtin_motion
from mbmc.syntax.levels import LEVELS
from mbmc.syntax.units import split_units

HANDS = ["manipnet_cube_med2_right_hand.bvh", "manipnet_cup1_right_hand.bvh"]


def run_cli(argv, capsys):
    code = cli_main.main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# --- the bulk table writer gives the syntax-driven writer's bytes -----------

@st.composite
def tables(draw, gesture: bool):
    m = draw(st.integers(1, 8))
    k = draw(st.integers(1, 5))
    length = draw(st.integers(2, 6)) if gesture else None
    shape = (m, length, k) if gesture else (m, k)
    # Per column a span of 0 (a zero-width column) up to 2^20.
    spans = draw(st.lists(st.sampled_from([0, 1, 2, 255, 256, 1 << 20]), min_size=k, max_size=k))
    lows = draw(st.lists(st.integers(-(1 << 22), 1 << 21), min_size=k, max_size=k))
    seed = draw(st.integers(0, 2 ** 32 - 1))
    rng = np.random.default_rng(seed)
    values = np.stack([lo + rng.integers(0, span + 1, size=shape[:-1]) for lo, span in zip(lows, spans)],
                      axis=-1)
    return values.astype(np.int64)


@settings(max_examples=60, deadline=None)
@given(tables(gesture=False), st.integers(0, 7), st.sampled_from([1, 2, 3]))
def test_posture_payload_is_the_syntax_writers(entries, group, level):
    assert table_packing.posture_table_payload(group, entries, level) == \
        stream_writer.posture_table_payload(group, entries, level)


@settings(max_examples=60, deadline=None)
@given(tables(gesture=True), st.integers(0, 7), st.sampled_from([1, 2, 3]))
def test_gesture_payload_is_the_syntax_writers(entries, group, level):
    assert table_packing.gesture_table_payload(group, entries, level) == \
        stream_writer.gesture_table_payload(group, entries, level)


def test_payload_over_the_level_counts_is_refused():
    too_many = np.zeros((LEVELS[1].MaxPostureEntries + 1, 2), dtype=np.int64)
    with pytest.raises(ValueError):  # the syntax's own range check, as in stream_writer
        table_packing.posture_table_payload(0, too_many, 1)


# --- clips and folders --------------------------------------------------------

def write_clip(path, motion, rename: dict[str, str] | None = None) -> str:
    text = format_bvh(motion)
    for old, new in (rename or {}).items():
        text = text.replace(f"JOINT {old}\n", f"JOINT {new}\n")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return str(path)


def test_folders_expand_to_their_bvh_files_in_path_order(tmp_path):
    walk = builtin_motion("walk")
    b = write_clip(tmp_path / "corpus" / "b" / "z.bvh", walk)
    a = write_clip(tmp_path / "corpus" / "a.bvh", walk)
    c = write_clip(tmp_path / "corpus" / "b" / "c.BVH", walk)
    (tmp_path / "corpus" / "notes.txt").write_text("not a clip")
    other = write_clip(tmp_path / "other.bvh", walk)
    assert collect_clips([other, str(tmp_path / "corpus"), a, "builtin:wave"]) == \
        [other, a, c, b, "builtin:wave"]


def test_empty_or_missing_sources_are_one_line_errors(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    for source, words in ((tmp_path / "empty", "no .bvh file"), (tmp_path / "nothing", "no such file")):
        code, _, err = run_cli(["train", str(source), "-o", str(tmp_path / "m.mbmc")], capsys)
        assert code == 1 and words in err and str(source) in err and len(err.strip().splitlines()) == 1


def test_skeleton_differences_name_the_joint_and_how():
    base = (("Hips", -1, ("Xposition", "Zrotation")), ("Spine", 0, ("Zrotation",)), ("Head", 1, ()))
    assert skeleton_difference(base, base) is None
    renamed = (base[0], ("Chest", 0, ("Zrotation",)), base[2])
    assert skeleton_difference(base, renamed) == "joint 1 is 'Chest' where the first clip has 'Spine'"
    moved = (base[0], base[1], ("Head", 0, ()))
    assert skeleton_difference(base, moved) == "joint 'Head' has parent 'Hips' where the first clip has 'Spine'"
    channels = (base[0], ("Spine", 0, ("Xrotation",)), base[2])
    assert "channels Xrotation where the first clip has Zrotation" in skeleton_difference(base, channels)
    assert skeleton_difference(base, base[:2]) == "2 joints where the first clip has 3"


def test_train_names_the_first_clip_of_another_skeleton(tmp_path, capsys):
    walk = builtin_motion("walk")
    joint = walk.skeleton.joints[3].name
    first = write_clip(tmp_path / "c" / "1.bvh", walk)
    write_clip(tmp_path / "c" / "2.bvh", walk)
    odd = write_clip(tmp_path / "c" / "3.bvh", walk, rename={joint: "Renamed"})
    write_clip(tmp_path / "c" / "4.bvh", walk, rename={joint: "Other"})
    code, _, err = run_cli(["train", str(tmp_path / "c"), "-o", str(tmp_path / "m.mbmc")], capsys)
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert err.startswith(f"mbmc: error: {odd}: not the skeleton of {first}: joint 3 is 'Renamed'")
    assert not (tmp_path / "m.mbmc").exists()


def test_errors_survive_pickling_with_their_place():
    # A worker process's error reaches the user as raised (Dask pickles it).
    for error in (BvhError("bad number", path="a.bvh", line=7), SkeletonMismatchError("x", path="b.bvh"),
                  ParameterError("p")):
        back = pickle.loads(pickle.dumps(error))
        assert type(back) is type(error) and str(back) == str(error)


def test_centres_of_one_clip_are_its_circular_mean():
    prepared = prepare(builtin_motion("dance"))
    modes = [EncoderParams(mode="posture").mode_of(n) for n in prepared.group_names]
    centres = reduce_centres([summarise_clip(prepared, modes)])
    for name, dofs in zip(prepared.group_names, prepared.group_dofs):
        if name in centres:
            assert np.array_equal(centres[name], circular_centres(prepared.motion.values[:, dofs]))


def test_clip_candidates_are_each_clips_own_greedy_spread():
    from mbmc.encoder.training import clip_features
    from mbmc.encoder.vq import sq_distances
    params = EncoderParams(mode="posture")
    prepared = [prepare(builtin_motion(n)) for n in ("walk", "counting")]
    modes = [params.mode_of(n) for n in prepared[0].group_names]
    centres = reduce_centres([summarise_clip(p, modes) for p in prepared])
    d2 = params.table_distance ** 2
    for p in prepared:
        full = clip_features(p, params, modes, centres)
        thin = clip_features(p, params, modes, centres, clip_candidates=True)
        for name, positions in full.positions.items():
            kept = thin.positions[name]
            rows = [int(np.flatnonzero((positions == k).all(axis=1))[0]) for k in kept]
            assert rows == sorted(rows) and rows[0] == 0  # a subset of the clip's frames, in order
            assert np.array_equal(thin.samples[name], full.samples[name][rows])
            for i in range(1, kept.shape[0]):  # candidates at least d apart
                assert sq_distances(kept[i], kept[:i]).min() >= d2
            nearest = np.array([sq_distances(x, kept).min() for x in positions])
            assert (nearest < d2).all()  # every frame closer than d to a candidate (or one itself)


# --- every table file is a valid stream; encode accepts it ----------------------

def encode_and_decode(clip, model, tmp_path, capsys, mode, *extra):
    out = tmp_path / f"{mode}{''.join(extra)}.mbmc"
    code, _, err = run_cli(["encode", clip, "--tables", str(model), "--mode", mode, "-o", str(out),
                            *extra], capsys)
    assert code == 0, err
    data = out.read_bytes()
    library = load_table_library([str(model)])
    decoded = decode_stream(data, library=library)
    assert decoded.samples().shape[0] > 0
    return data


def test_two_right_hands_in_gesture_mode_fit_a_level(tmp_path, capsys):
    """Issue 13: the gesture table of two right-hand ManipNet clips (115,138
    bytes) was written at level 1, whose MaxUnitSize is 65,536."""
    clips = [mocap_dir() / n for n in HANDS]
    if not all(c.is_file() for c in clips):
        pytest.skip(f"ManipNet clips {HANDS} absent from {mocap_dir()}")
    model = tmp_path / "hand.mbmc"
    code, out, err = run_cli(["train", *map(str, clips), "--mode", "gesture", "-o", str(model), "--json"],
                             capsys)
    assert code == 0, err
    data = model.read_bytes()
    sizes = [len(u.payload) for u in split_units(data)]
    level = table_file_level(data)
    assert max(sizes) > LEVELS[1].MaxUnitSize and level == 2 and json.loads(out)["level"] == 2
    assert max(sizes) <= LEVELS[level].MaxUnitSize
    for extra in ((), ("--reference-tables",)):
        encode_and_decode(str(clips[0]), model, tmp_path, capsys, "gesture", *extra)
    # Asked for level 1, the gesture table is trained smaller until it fits.
    capped = tmp_path / "hand1.mbmc"
    code, out, err = run_cli(["train", *map(str, clips), "--mode", "gesture", "--level", "1", "-o",
                              str(capped), "--json"], capsys)
    assert code == 0, err
    data = capped.read_bytes()
    assert table_file_level(data) == 1
    assert max(len(u.payload) for u in split_units(data)) <= LEVELS[1].MaxUnitSize
    assert 1 <= json.loads(out)["gesture_entries"]["right_hand"] < 64
    encode_and_decode(str(clips[0]), capped, tmp_path, capsys, "gesture", "--level", "1")


@pytest.mark.parametrize("mode", ["posture", "gesture", "hybrid"])
def test_hand_models_in_every_mode_encode(mode, tmp_path, capsys):
    folder = mocap_dir()
    clips = sorted(folder.glob("manipnet_*_right_hand.bvh")) if folder.is_dir() else []
    if len(clips) < 2:
        pytest.skip(f"two right-hand ManipNet clips are needed in {folder}")
    model = tmp_path / "model.mbmc"
    # Train on all but the last, code the last: a clip the model has not seen.
    train_args = ["train", *map(str, clips[:-1]), "--mode", mode, "-o", str(model), "--json"]
    code, out, err = run_cli(train_args, capsys)
    if mode == "hybrid":  # every group hybrid: no table to train, said in one line
        assert code == 1 and "no group needs a table" in err
        return
    assert code == 0, err
    data = model.read_bytes()
    level = table_file_level(data)
    assert max(len(u.payload) for u in split_units(data)) <= LEVELS[level].MaxUnitSize
    tables, _ = read_table_file(model)
    assert tables.posture and (bool(tables.gesture) == (mode == "gesture"))
    for extra in ((), ("--reference-tables",)):
        encode_and_decode(str(clips[-1]), model, tmp_path, capsys, mode, *extra)
    # A gesture model holds the posture tables too: it serves every mode.
    for other in ("posture", "hybrid") if mode == "gesture" else ("hybrid",):
        encode_and_decode(str(clips[-1]), model, tmp_path, capsys, other)


def test_table_file_of_the_local_trainer_matches_train_tables(tmp_path):
    from mbmc.encoder.training import train_tables
    params = EncoderParams(mode="gesture")
    clips = ["builtin:walk", "builtin:wave", "builtin:counting"]
    model = train_corpus(clips, params)
    prepared = [prepare(builtin_motion(c.split(":")[1])) for c in clips]
    direct = train_tables(prepared, params, model.modes)
    assert table_file_bytes(model.tables, model.first, params, model.modes) == \
        table_file_bytes(direct, prepared[0], params, model.modes)


# --- Dask: same bytes for any number of workers -----------------------------------

@pytest.fixture(scope="module")
def dask_runners():
    pytest.importorskip("distributed", reason="Dask (mbmc[cluster]) is not installed")
    from mbmc.encoder.cluster import DaskRunner
    runners = {n: DaskRunner(workers=n, processes=False) for n in (1, 2)}
    yield runners
    for r in runners.values():
        r.close()


def test_dask_training_is_identical_for_one_and_two_workers(dask_runners, tmp_path):
    params = EncoderParams(mode="gesture")
    clips = ["builtin:walk", "builtin:wave"]
    files = {}
    from mbmc.encoder.cluster import make_runner
    # --scheduler ADDRESS: a client of an existing cluster (here the 2-worker one).
    remote = make_runner(scheduler=dask_runners[2].cluster.scheduler_address)
    try:
        for name, runner in [("local", LocalRunner()), *dask_runners.items(), ("address", remote)]:
            model = train_corpus(clips, params, runner)
            files[name] = table_file_bytes(model.tables, model.first, params, model.modes)
    finally:
        remote.close()
    assert dask_runners[2].workers == 2 and remote.workers == 2
    assert files["local"] == files[1] == files[2] == files["address"]


def test_dask_task_errors_reach_the_caller_whole(dask_runners, tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n")
    with pytest.raises(MbmcError) as info:
        train_corpus(["builtin:walk", str(bad)], EncoderParams(mode="posture"), dask_runners[2])
    assert str(bad) in str(info.value)


def test_batch_encode_is_identical_for_any_runner(dask_runners, tmp_path):
    walk, wave = builtin_motion("walk"), builtin_motion("wave")
    clips = [write_clip(tmp_path / "lib" / "walk.bvh", walk), write_clip(tmp_path / "lib" / "wave.bvh", wave)]
    params = EncoderParams(mode="posture")
    model = train_corpus(["builtin:dance", "builtin:counting"], params)
    tables = tmp_path / "model.mbmc"
    tables.write_bytes(table_file_bytes(model.tables, model.first, params, model.modes))
    rows = {}
    for name, runner in [("local", LocalRunner()), ("dask2", dask_runners[2])]:
        out = tmp_path / name
        rows[name] = batch_encode(clips, str(out), params, [str(tables)], runner)
        rows[name] = [(r["clip"], (out / f"{r['clip'].split('/')[-1][:-4]}.mbmc").read_bytes(),
                       r["joint_rms_cm"]) for r in rows[name]]
    assert [r[0] for r in rows["local"]] == clips
    assert rows["local"] == rows["dask2"]


# --- group positions from the part of the skeleton they need ---------------------

@pytest.mark.parametrize("name", ["walk", "dance", "counting"])
def test_group_positions_are_those_of_the_whole_skeleton(name):
    # The definition (group_positions.py): FK of the whole skeleton with every
    # DOF outside the group at zero; the part-skeleton FK must give the same floats.
    from mbmc.encoder.group_positions import group_points, group_positions
    from mbmc.motion.fk import forward_kinematics
    prepared = prepare(builtin_motion(name))
    skeleton = prepared.motion.skeleton
    for group, dofs in zip(prepared.group_names, prepared.group_dofs):
        values = prepared.motion.values[:, dofs]
        top, points = group_points(skeleton, dofs)
        full = np.zeros((values.shape[0], skeleton.num_dofs))
        full[:, dofs] = values
        world = forward_kinematics(skeleton, full, include_end_sites=True)
        expected = (world[:, points, :] - world[:, top:top + 1, :]).reshape(values.shape[0], -1) \
            if points else values
        assert np.array_equal(group_positions(skeleton, values, dofs), expected), group


# --- the command line: train --workers, batch ------------------------------------

def test_train_with_worker_processes_writes_the_same_file(tmp_path, capsys):
    pytest.importorskip("distributed", reason="Dask (mbmc[cluster]) is not installed")
    files = []
    for extra in ([], ["--workers", "2"]):
        out = tmp_path / f"m{len(files)}.mbmc"
        code, text, err = run_cli(["train", "builtin:walk", "builtin:wave", "-o", str(out), "--json", *extra],
                                  capsys)
        assert code == 0, err
        assert json.loads(text)["workers"] == (2 if extra else 1)
        files.append(out.read_bytes())
    assert files[0] == files[1]


def test_batch_codes_a_library_and_reports_a_bad_clip(tmp_path, capsys):
    walk = builtin_motion("walk")
    lib = tmp_path / "lib"
    good = write_clip(lib / "a_walk.bvh", walk)
    odd = write_clip(lib / "b_odd.bvh", walk, rename={walk.skeleton.joints[3].name: "Renamed"})
    model = tmp_path / "model.mbmc"
    assert run_cli(["train", "builtin:dance", "builtin:counting", "-o", str(model)], capsys)[0] == 0
    code, out, err = run_cli(["batch", str(lib), "--tables", str(model), "--mode", "posture",
                              "-o", str(tmp_path / "out"), "--json"], capsys)
    assert code == 1
    # one error line, the last; before it only the progress lines a slow (loaded) machine
    # prints after 5 s (cli/progress.py)
    lines = err.strip().splitlines()
    assert lines[-1].startswith(f"mbmc: error: {odd}: ")
    assert all(line.startswith("encoding clips: ") for line in lines[:-1]), lines
    rows = json.loads(out)
    assert [r["clip"] for r in rows] == [good, odd] and "error" in rows[1]
    stream = (tmp_path / "out" / "a_walk.mbmc").read_bytes()
    assert rows[0]["bytes"] == len(stream) and rows[0]["joint_rms_cm"] > 0
    decode_stream(stream, library=load_table_library([str(model)]))
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["clips"][0]["clip"] == good


def test_worker_options_without_dask_or_out_of_range_are_one_line_errors(tmp_path, capsys, monkeypatch):
    out = str(tmp_path / "m.mbmc")
    code, _, err = run_cli(["train", "builtin:walk", "-o", out, "--workers", "0"], capsys)
    assert code == 1 and "--workers must be >= 1" in err and len(err.strip().splitlines()) == 1
    monkeypatch.setitem(__import__("sys").modules, "distributed", None)  # as if not installed
    code, _, err = run_cli(["train", "builtin:walk", "-o", out, "--workers", "2"], capsys)
    assert code == 1 and "mbmc[cluster]" in err and len(err.strip().splitlines()) == 1


def test_positions_use_the_first_clips_bones():
    # Clips of one skeleton family may differ in bone lengths (Bandai's actors
    # do); posture entries are spaced in the first clip's body, whatever the others'.
    from dataclasses import replace as dc_replace
    from mbmc.encoder.training import train_tables
    from mbmc.motion.motion import Motion
    from mbmc.motion.skeleton import Skeleton
    walk, wave = builtin_motion("walk"), builtin_motion("wave")
    longer = Skeleton([dc_replace(j, offset=tuple(1.5 * v for v in j.offset)) for j in wave.skeleton.joints])
    wave_long = Motion(longer, wave.frame_rate, wave.values, wave.length_unit, wave.name)
    params = EncoderParams(mode="posture")
    same, longer_bones = ([prepare(walk), prepare(m)] for m in (wave, wave_long))
    modes = [params.mode_of(n) for n in same[0].group_names]
    a, b = train_tables(same, params, modes), train_tables(longer_bones, params, modes)
    assert a.posture.keys() == b.posture.keys()
    assert all(np.array_equal(a.posture[k], b.posture[k]) for k in a.posture)
    # ... while the bones of the first clip do count (same clips, same order).
    c, d = train_tables(same[::-1], params, modes), train_tables(longer_bones[::-1], params, modes)
    assert any(c.posture[k].shape != d.posture[k].shape or not np.array_equal(c.posture[k], d.posture[k])
               for k in c.posture)
