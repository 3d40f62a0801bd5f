"""Coverage-guided fuzzing of the decoder and the BVH reader.

Usage::

    python tools/fuzz.py --target decoder|bvh --minutes N [--corpus DIR] [--seed S]
    python tools/fuzz.py --target decoder --runs 200 --no-atheris   # a fixed number of inputs (CI)
    python tools/fuzz.py --target decoder --replay FILE...   # re-run saved inputs

The contract under test: for any input bytes, ``decode_stream`` (decoder)
or ``parse_bvh_text`` (bvh) returns or raises an ``MbmcError``; never
another exception, never more than ``--timeout`` CPU seconds (default 5;
CPU time, so a loaded machine does not turn slowness into findings) and
never a large allocation (``--rss-mb``, default 1500 MB of growth).
Every input that breaks the contract is saved to
``tests/fuzz_corpus/<target>/`` (named by its SHA-1), where
``tests/test_robustness.py`` replays it on every test run.

With atheris installed (``pip install atheris``; 3.0.0 is the newest on
this machine's index) the run is coverage guided by libFuzzer. Plain byte
mutation of a stream is almost useless because every unit carries a CRC:
the custom mutator splits the input into units, mutates one unit's payload
(or the unit layer itself) with libFuzzer's mutator and re-seals the CRCs,
so the mutations reach the syntax and arithmetic-decoding layers. Without
atheris the same mutations are applied by a seeded random loop.

Seeds are generated, not stored: small built-in motions encoded in every
mode (decoder), and short BVH texts (bvh). The run prints how many inputs
ran, for how long, and what it found; it exits 1 when something was found.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import random
import resource
import signal
import sys
import time
import zlib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT_CORPUS = REPO / "tests" / "fuzz_corpus"
SIGNATURE = b"MBMC"
END_OF_STREAM = 0x1F   # the unit type without a unit_crc (6.1)


def crc_bytes(unit_type: int) -> int:
    return 0 if unit_type == END_OF_STREAM else 4


# -- seeds --------------------------------------------------------------------

TINY_BVH = ("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n"
            "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
            "\tJOINT Chest\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "\t\tJOINT Head\n\t\t{\n\t\t\tOFFSET 0 5 0\n\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 3 0\n\t\t\t}\n\t\t}\n\t}\n"
            "\tJOINT LeftArm\n\t{\n\t\tOFFSET 5 8 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 4 0 0\n\t\t}\n\t}\n}\n"
            "MOTION\nFrames: 2\nFrame Time: 0.0333333\n" + " ".join(["0"] * 15) + "\n"
            + " ".join(["1.5"] * 15) + "\n")


def tiny_motion(frames: int = 20):
    """A 4-joint, 15-DOF motion: streams of a few hundred bytes that decode
    in milliseconds, so the fuzzer runs thousands of inputs a minute. Hips
    branches (Chest-Head, LeftArm), so the default group map gives it the
    groups root, torso, head and left_arm, which the mixed seed names."""
    import numpy as np
    from mbmc.io.bvh import parse_bvh_text
    from mbmc.motion.motion import Motion
    skeleton = parse_bvh_text(TINY_BVH).skeleton
    t = np.arange(frames) / 30.0
    values = np.stack([20 * np.sin(t * (i + 1)) for i in range(skeleton.num_dofs)], axis=1)
    return Motion(skeleton, 30.0, values, length_unit="cm")


def decoder_seeds() -> list[bytes]:
    """Small valid streams of every mode, live and mixed ones, for a tiny
    skeleton and for the built-in one."""
    from mbmc.encoder.encode import encode
    from mbmc.encoder.params import EncoderParams
    from mbmc.motion.builtin import builtin_motion
    params = [EncoderParams(mode="posture"), EncoderParams(mode="gesture"), EncoderParams(mode="hybrid"),
              EncoderParams(mode="posture", group_modes={"torso": "gesture", "left_arm": "hybrid"}),
              EncoderParams(mode="posture", live=True, unit_frames=4),
              EncoderParams(mode="gesture", live=True, unit_frames=4)]
    seeds = [encode(tiny_motion(), p).stream for p in params]
    walk = builtin_motion("walk", seconds=0.5)
    seeds += [encode(walk, p).stream for p in params[:4]]
    return seeds


def bvh_seeds() -> list[bytes]:
    from mbmc.io.bvh import format_bvh
    from mbmc.motion.builtin import builtin_motion
    from mbmc.motion.motion import Motion
    m = builtin_motion("walk", seconds=0.1)
    small = Motion(m.skeleton, m.frame_rate, m.values[:2])
    return [format_bvh(small, precision=2).encode(), TINY_BVH.encode(),
            TINY_BVH.replace("\n", "\r\n").encode()]


# -- targets ------------------------------------------------------------------

def run_decoder(data: bytes) -> None:
    from mbmc.decoder.decoder import decode_stream
    decode_stream(data)


def run_bvh(data: bytes) -> None:
    from mbmc.io.bvh import _decode, parse_bvh_text
    parse_bvh_text(_decode(data), path="fuzz.bvh")


TARGETS = {"decoder": (run_decoder, decoder_seeds), "bvh": (run_bvh, bvh_seeds)}


# -- structure-aware mutation -------------------------------------------------

def split_lenient(data: bytes) -> tuple[list[tuple[int, bytes]], bytes]:
    """(unit type, payload) of the well-formed units after the signature, and
    whatever follows them. CRCs are not checked: the mutator re-seals them."""
    units, pos = [], len(SIGNATURE)
    while pos < len(data):
        size, shift, n = 0, 0, 0
        while pos + 1 + n < len(data) and n < 4:
            byte = data[pos + 1 + n]
            size |= (byte & 0x7F) << shift
            shift += 7
            n += 1
            if byte < 0x80:
                break
        else:
            break
        end = pos + 1 + n + size + crc_bytes(data[pos])
        if end > len(data):
            break
        units.append((data[pos], data[pos + 1 + n:pos + 1 + n + size]))
        pos = end
    return units, data[pos:]


def seal(unit_type: int, payload: bytes) -> bytes:
    size, code = len(payload), bytearray()
    while True:
        code.append((size & 0x7F) | (0x80 if size >= 0x80 else 0))
        size >>= 7
        if not size:
            break
    header = bytes([unit_type & 0xFF]) + bytes(code)
    crc = zlib.crc32(payload, zlib.crc32(header)) & 0xFFFFFFFF
    return header + payload + crc.to_bytes(4, "big")[:crc_bytes(unit_type & 0xFF)]


def join(units: list[tuple[int, bytes]], tail: bytes = b"") -> bytes:
    return SIGNATURE + b"".join(seal(t, p) for t, p in units) + tail


def mutate_stream(data: bytes, rng: random.Random, byte_mutator, max_size: int) -> bytes:
    """One structure-aware mutation of a stream; ``byte_mutator(bytes, max)``
    is libFuzzer's mutator or a random one."""
    units, tail = split_lenient(data)
    choice = rng.random()
    if not units or choice < 0.1:
        return byte_mutator(data, max_size)          # the unit layer itself, CRCs and all
    i = rng.randrange(len(units))
    t, payload = units[i]
    if choice < 0.75:
        units[i] = (t, byte_mutator(payload, max(len(payload) * 2, 16)))
    elif choice < 0.82:
        del units[i]                                 # a dropped unit
    elif choice < 0.89:
        units.insert(rng.randrange(len(units) + 1), units[i])   # a duplicated unit
    elif choice < 0.94:
        j = rng.randrange(len(units))
        units[i], units[j] = units[j], units[i]      # reordered units
    elif choice < 0.97:
        units[i] = (rng.randrange(256), payload)     # another unit type
    else:
        return join(units, tail)[:rng.randrange(len(data) + 1)]  # truncated
    return join(units, tail)


def random_byte_mutator(rng: random.Random):
    """Fallback for libFuzzer's mutator: flips, overwrites, inserts, deletes."""
    interesting = [0x00, 0x01, 0x7F, 0x80, 0xFF]

    def mutate(data: bytes, max_size: int) -> bytes:
        buf = bytearray(data)
        for _ in range(rng.choice((1, 1, 2, 4))):
            op = rng.randrange(5)
            if not buf or op == 0:
                buf.insert(rng.randrange(len(buf) + 1), rng.randrange(256))
            elif op == 1:
                i = rng.randrange(len(buf))
                buf[i] ^= 1 << rng.randrange(8)
            elif op == 2:
                buf[rng.randrange(len(buf))] = rng.choice(interesting)
            elif op == 3:
                del buf[rng.randrange(len(buf))]
            else:
                i = rng.randrange(len(buf))
                buf[i:i + 4] = bytes(rng.randrange(256) for _ in range(4))
        return bytes(buf[:max_size])
    return mutate


def mutate_text(data: bytes, rng: random.Random, byte_mutator, max_size: int) -> bytes:
    """BVH: byte mutations plus line-level ones (duplicate, drop, swap tokens
    for numbers a BVH file should not hold)."""
    if rng.random() < 0.5:
        return byte_mutator(data, max_size)
    lines = data.split(b"\n")
    i = rng.randrange(len(lines))
    op = rng.randrange(4)
    if op == 0:
        del lines[i]
    elif op == 1:
        lines.insert(i, lines[rng.randrange(len(lines))])
    elif op == 2:
        words = lines[i].split()
        if words:
            words[rng.randrange(len(words))] = rng.choice(
                [b"nan", b"inf", b"-inf", b"1e999", b"99999999999999999999", b"0", b"-1", b"{", b"}", b""])
        lines[i] = b" ".join(words)
    else:
        lines = lines[:i]
    return b"\n".join(lines)[:max_size]


# -- the contract ---------------------------------------------------------------

class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout()


class Checker:
    """Runs one input under the contract; saves and counts the breakers."""

    def __init__(self, target: str, corpus: Path, timeout: float, rss_mb: int):
        self.run, _ = TARGETS[target]
        self.corpus = corpus / target
        self.timeout = timeout
        self.rss_limit_kb = rss_mb * 1024
        self.runs = 0
        self.found: dict[str, str] = {}
        self.started = time.monotonic()
        self.base_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        signal.signal(signal.SIGPROF, _alarm)

    def check(self, data: bytes) -> str | None:
        from mbmc.errors import MbmcError
        self.runs += 1
        problem = key = None
        signal.setitimer(signal.ITIMER_PROF, self.timeout)   # CPU time of the process
        try:
            self.run(data)
        except MbmcError:
            pass
        except _Timeout:
            problem = key = f"took more than {self.timeout:g} CPU seconds"
        except MemoryError:
            problem = key = "MemoryError"
        except Exception as exc:  # noqa: BLE001 - this is what we are looking for
            tb = exc.__traceback__
            while tb.tb_next:
                tb = tb.tb_next
            where = f"{tb.tb_frame.f_code.co_filename.split('/')[-1]}:{tb.tb_lineno}"
            problem = f"{type(exc).__name__}: {str(exc)[:200]} ({where})"
            key = f"{type(exc).__name__} at {where}"
        finally:
            signal.setitimer(signal.ITIMER_PROF, 0)
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        if problem is None and rss - self.base_rss > self.rss_limit_kb:
            problem = key = f"peak RSS grew by {(rss - self.base_rss) // 1024} MB"
            self.base_rss = rss
        if problem is not None:
            self.save(data, problem, key)
        return problem

    def save(self, data: bytes, problem: str, key: str) -> None:
        name = hashlib.sha1(data).hexdigest()[:16]
        if key in self.found:   # one file per kind of failure is enough for the corpus
            return
        self.corpus.mkdir(parents=True, exist_ok=True)
        (self.corpus / f"{name}.bin").write_bytes(data)
        self.found[key] = f"{name}.bin: {problem}"
        print(f"\nFOUND {name}.bin: {problem}", file=sys.stderr, flush=True)


# -- drivers ------------------------------------------------------------------

def fuzz_with_atheris(args, checker: Checker, seeds: list[bytes]) -> None:
    import atheris
    rng = random.Random(args.seed)
    mutate = mutate_stream if args.target == "decoder" else mutate_text
    workdir = Path(args.workdir or f"/tmp/mbmc_fuzz_{args.target}")
    workdir.mkdir(parents=True, exist_ok=True)
    for i, s in enumerate(seeds):
        (workdir / f"seed{i}").write_bytes(s)

    deadline = time.monotonic() + 60 * args.minutes

    def test_one(data: bytes) -> None:
        checker.check(data)
        done = checker.runs >= args.runs if args.runs is not None else time.monotonic() > deadline
        if done:
            # libFuzzer ends the process itself; report first, then leave.
            print_report(args, checker, "atheris")
            sys.stdout.flush()
            os._exit(1 if checker.found else 0)

    def custom_mutator(data: bytes, max_size: int, seed: int) -> bytes:
        rng.seed(seed)
        return mutate(data, rng, atheris.Mutate, max_size)[:max_size]  # libFuzzer insists

    max_len = max(len(s) for s in seeds) * 2
    argv = [sys.argv[0], str(workdir), f"-max_total_time={int(args.minutes * 60) + 120}",
            f"-max_len={max_len}", "-print_final_stats=1", f"-seed={args.seed}",
            "-timeout=60", "-rss_limit_mb=0"]
    atheris.Setup(argv, test_one, custom_mutator=custom_mutator)
    try:
        atheris.Fuzz()
    except SystemExit:
        pass


def fuzz_randomly(args, checker: Checker, seeds: list[bytes]) -> None:
    rng = random.Random(args.seed)
    byte_mutator = random_byte_mutator(rng)
    mutate = mutate_stream if args.target == "decoder" else mutate_text
    max_len = max(len(s) for s in seeds) * 2
    pool = list(seeds)
    deadline = time.monotonic() + 60 * args.minutes
    while checker.runs < args.runs if args.runs is not None else time.monotonic() < deadline:
        data = rng.choice(pool)
        for _ in range(rng.choice((1, 1, 2, 3))):
            data = mutate(data, rng, byte_mutator, max_len)
        checker.check(data)
        if len(pool) < 500 and rng.random() < 0.05:
            pool.append(data)  # keep some mutants as parents: deeper, without coverage feedback


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--target", choices=sorted(TARGETS), required=True)
    parser.add_argument("--minutes", type=float, default=1.0)
    parser.add_argument("--corpus", type=Path, default=DEFAULT_CORPUS,
                        help="where failing inputs are saved, under <target>/ (default tests/fuzz_corpus)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--runs", type=int, help="stop after this many inputs instead of --minutes")
    parser.add_argument("--timeout", type=float, default=5.0, help="CPU seconds an input may take")
    parser.add_argument("--rss-mb", type=int, default=1500, help="peak RSS growth that counts as a finding")
    parser.add_argument("--no-atheris", action="store_true", help="use the random mutator")
    parser.add_argument("--workdir", help="libFuzzer's working corpus (default /tmp/mbmc_fuzz_<target>)")
    parser.add_argument("--replay", nargs="*", type=Path, help="run these files once and report")
    args = parser.parse_args(argv)

    checker = Checker(args.target, args.corpus, args.timeout, args.rss_mb)
    if args.replay is not None:
        for path in args.replay:
            print(f"{path}: {checker.check(path.read_bytes()) or 'ok'}")
        return 0
    engine = "random"
    if not args.no_atheris:
        try:
            import atheris
            engine = "atheris"
        except ImportError:
            print("atheris is not installed: using the random mutator", file=sys.stderr)
    if engine == "atheris":
        # Coverage needs the code under test instrumented as it is imported,
        # so this comes before anything (the seeds) imports mbmc.
        with atheris.instrument_imports(include=["mbmc"]):
            import mbmc.decoder.decoder  # noqa: F401
            import mbmc.io.bvh  # noqa: F401
    seeds = TARGETS[args.target][1]()
    checker.started = time.monotonic()
    if engine == "atheris":
        fuzz_with_atheris(args, checker, seeds)
    else:
        fuzz_randomly(args, checker, seeds)
    print_report(args, checker, engine)
    return 1 if checker.found else 0


def print_report(args, checker: Checker, engine: str) -> None:
    elapsed = time.monotonic() - checker.started
    print(f"\n{args.target}: {checker.runs} inputs in {elapsed / 60:.1f} min with {engine} "
          f"({checker.runs / max(elapsed, 1e-9):.0f}/s); {len(checker.found)} kinds of failure found")
    for line in checker.found.values():
        print(f"  {line}")


if __name__ == "__main__":
    sys.exit(main())
