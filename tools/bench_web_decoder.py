#!/usr/bin/env python3
"""Speed of the TypeScript decoder (web/, under node) against the Python
reference decoder on the same streams in the same run, and the size of the
player page for a 60 s clip.

    python tools/bench_web_decoder.py [--clip PATH] [--repeats N]

The stream: a 66-DOF 30 Hz clip made from a real capture in ../shared/mocap
(default bandai_dance_short_normal.bvh, 63 s): the rotation channels of its 22
joints (3 each, the root's position dropped), coded in transform mode (the
default) and in posture, gesture and hybrid mode with tables trained on the clip
and embedded. For each, the script decodes with the reference decoder (in this
process) and with the TypeScript decoder (node, in one process after a first
decode; and the CLI from a cold start), checks both give the same samples, and
prints each as a multiple of real time and the ratio of the two. Then it makes
the `mbmc view` page of the first 60 s (default encoder) with the clip as
reference, prints its size without the stream, and times its first pose in
headless Chromium, in a cold browser and in one already open.

Needs node and a built web/ (cd web && npm ci && npm run build).
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mbmc.decoder.decoder import decode_stream
from mbmc.encoder.encode import encode
from mbmc.encoder.params import EncoderParams
from mbmc.io.bvh import read_bvh, write_bvh
from mbmc.motion.motion import Motion
from mbmc.motion.skeleton import Joint, Skeleton

REPO = Path(__file__).resolve().parents[1]
WEB = REPO / "web"
MOCAP = Path(os.environ.get("MBMC_MOCAP_DIR", REPO.parent / "shared" / "mocap"))


def cpu_name() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown CPU"


def rotations_only(motion: Motion, seconds: float | None = None) -> Motion:
    """The clip with only its rotation channels: 3 per joint (66 DOFs for 22 joints)."""
    keep, joints, first = [], [], 0
    for j in motion.skeleton.joints:
        rot = [k for k, c in enumerate(j.channels) if c.endswith("rotation")]
        keep += [first + k for k in rot]
        joints.append(Joint(j.name, j.parent, j.offset, [j.channels[k] for k in rot], j.end_site))
        first += len(j.channels)
    values = motion.values[:, keep]
    if seconds is not None:
        values = values[:int(round(seconds * motion.frame_rate))]
    return Motion(Skeleton(joints), motion.frame_rate, values, motion.length_unit, motion.name)


def raw_md5(samples: np.ndarray) -> str:
    return hashlib.md5(np.ascontiguousarray(samples, dtype="<i4").tobytes()).hexdigest()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clip", default=str(MOCAP / "bandai_dance_short_normal.bvh"))
    ap.add_argument("--repeats", type=int, default=20, help="decodes per stream in the node process")
    args = ap.parse_args()
    node = shutil.which("node")
    if node is None or not (WEB / "dist" / "mbmc.js").is_file():
        print("bench_web_decoder: node or web/dist is absent (cd web && npm ci && npm run build)", file=sys.stderr)
        return 1
    clip = Path(args.clip)
    if not clip.is_file():
        print(f"bench_web_decoder: {clip} is absent; nothing measured", file=sys.stderr)
        return 1
    node_version = subprocess.run([node, "--version"], capture_output=True, text=True).stdout.strip()
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}, node {node_version}")
    motion = rotations_only(read_bvh(clip))
    with tempfile.TemporaryDirectory(prefix="mbmc-bench-web-") as tmp:
        tmp = Path(tmp)
        for mode in ("transform", "posture", "gesture", "hybrid"):
            result = encode(motion, EncoderParams(mode=mode, frame_rate=30.0))
            stream = tmp / f"{mode}.mbmc"
            stream.write_bytes(result.stream)
            t = time.perf_counter()
            decoded = decode_stream(result.stream)
            python_s = time.perf_counter() - t
            samples = decoded.samples()
            seconds = samples.shape[0] / (decoded.seq.frame_rate_num / decoded.seq.frame_rate_den)
            bench = json.loads(subprocess.run([node, str(WEB / "scripts" / "bench-decode.mjs"), str(stream),
                                               str(args.repeats)], capture_output=True, text=True,
                                              check=True).stdout)
            raw = tmp / f"{mode}.raw"
            t = time.perf_counter()
            subprocess.run([node, str(WEB / "dist" / "mbmc-decode.js"), str(stream), str(raw)], check=True)
            cli_s = time.perf_counter() - t
            same = hashlib.md5(raw.read_bytes()).hexdigest() == raw_md5(samples)
            ts_s = bench["median_ms"] / 1000
            best_s = bench["min_ms"] / 1000
            print(f"{mode:8s} {clip.name}: {samples.shape[1]} DOFs, {samples.shape[0]} frames at 30 Hz "
                  f"({seconds:.1f} s), {len(result.stream)} bytes; same samples: {same}")
            print(f"         Python reference decode {python_s:7.3f} s = {seconds / python_s:9.1f}x real time")
            print(f"         TypeScript (node, warm) {ts_s:7.4f} s = {seconds / ts_s:9.1f}x real time, median of "
                  f"{args.repeats} (best {best_s:.4f} s = {seconds / best_s:.1f}x); {python_s / ts_s:.0f}x the "
                  f"Python reference")
            print(f"         TypeScript first decode {bench['first_ms'] / 1000:7.4f} s = "
                  f"{seconds / (bench['first_ms'] / 1000):9.1f}x real time (before the JIT has warmed up)")
            print(f"         TypeScript CLI, cold start {cli_s:7.3f} s = {seconds / cli_s:9.1f}x real time "
                  f"(node start-up, file I/O and raw output included)")
            if not same:
                print("bench_web_decoder: the decoders disagree", file=sys.stderr)
                return 1
        page_size(motion, tmp)
    return 0


def page_size(motion: Motion, tmp: Path) -> None:
    """Bytes of the `mbmc view` page of a 60 s clip with its reference, with and without the stream."""
    clip = rotations_only(motion, 60.0) if motion.duration >= 60 else motion
    reference = tmp / "reference.bvh"
    write_bvh(clip, reference)
    stream = tmp / "page.mbmc"
    result = encode(clip, EncoderParams(frame_rate=30.0))
    stream.write_bytes(result.stream)
    page = tmp / "page.html"
    subprocess.run([sys.executable, "-m", "mbmc.cli.main", "view", str(stream), "--reference", str(reference),
                    "-o", str(page)], check=True, capture_output=True)
    page_bytes = page.stat().st_size
    embedded = len(base64.b64encode(result.stream))
    player = (WEB / "dist" / "player.js").stat().st_size
    load = _page_load_ms(page, tmp)
    print(f"page for a {clip.duration:.1f} s clip ({clip.values.shape[1]} DOFs, default encoder, with reference): "
          f"{page_bytes / 1e6:.3f} MB; stream {len(result.stream)} bytes ({embedded} in base64); "
          f"page without the stream {(page_bytes - embedded) / 1e6:.3f} MB, of which the player script "
          f"{player / 1e6:.3f} MB")
    if load is not None:
        print(f"page in headless Chromium, cold browser: {_steps(load['cold'])}")
        print(f"page in headless Chromium, open browser (median of {load['loads']} loads): {_steps(load['warm'])}")
        print(f"frames advancing: {load['advancing']}")


def _page_load_ms(page: Path, tmp: Path, loads: int = 5) -> dict | None:
    """Open the page from file:// in headless Chromium (when installed) and read the player's
    own clock: milliseconds from navigation start to the first pose drawn, with the steps
    of the page's start() (script evaluated, stream decoded, kinematics, player built).
    The first load starts a cold browser (its GPU process comes up alongside the page);
    the page is then loaded `loads` more times in the same browser and the median taken,
    the case of a reader whose browser is already open."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from cdp_pipe import CHROMIUM, Browser
    if not CHROMIUM.exists():
        print("page load: /usr/bin/chromium is absent; not measured")
        return None
    browser = Browser(tmp / "chromium-profile")
    try:
        browser.attach_page()
        browser.send("Page.enable")
        runs = []
        for _ in range(1 + loads):
            browser.send("Page.navigate", {"url": page.as_uri()})
            for _ in range(600):
                if browser.evaluate("!!(window.mbmcPlayer && window.mbmcPlayer.readyMs)"):
                    break
                browser.evaluate("new Promise(r => setTimeout(r, 20))")
            runs.append(browser.evaluate("window.mbmcPlayer.marks"))
        first = browser.evaluate("window.mbmcPlayer.frame")
        browser.evaluate("new Promise(r => setTimeout(r, 300))")
        advancing = browser.evaluate(f"window.mbmcPlayer.frame !== {first}")
    finally:
        browser.close()
    warm = sorted(runs[1:], key=lambda m: m["player"])[len(runs[1:]) // 2]
    return {"cold": runs[0], "warm": warm, "loads": loads, "advancing": advancing}


def _steps(marks: dict) -> str:
    return (f"first pose drawn {marks['player']:.0f} ms after navigation started (script evaluated at "
            f"{marks['start']:.0f}, decode {marks['decoded'] - marks['start']:.0f}, kinematics "
            f"{marks['kinematics'] - marks['decoded']:.0f}, player {marks['player'] - marks['kinematics']:.0f} ms)")


if __name__ == "__main__":
    sys.exit(main())
