"""CTC test clips: what each one is, how it is coded and what may train on it.

Every clip in ``../shared/mocap`` (or ``$MBMC_MOCAP_DIR``) is a test clip,
coded at 30 Hz (:data:`FRAME_RATE`). Its reference is the file's own samples
at the coded instants (:func:`mbmc.motion.signal.sample_original`).

Training rule: anything that needs tables or trained state learns from the
unpacked corpus of the clip's skeleton family (``~/.cache/mbmc/corpus`` or
``$MBMC_CORPUS_DIR``, see ``../shared/corpus/README.md``) plus the other test
clips of that family, never from the coded clip: :func:`training_clips` drops
every file whose SHA-256 equals the coded clip's, so a corpus copy of a test
clip is excluded too.
"""

from __future__ import annotations

import fnmatch
import hashlib
import os
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from ..errors import ParameterError
from ..motion.motion import Motion
from ..motion.signal import sample_original

FRAME_RATE = 30.0
REPO = Path(__file__).resolve().parents[3]

# Motion types of the mocap README (its letters a-e and "other"); the four
# ManipNet hands, "other: real finger motion" there, are a type of their own
# because nothing else in the set is a hand without a body.
CLIP_TYPES = {
    "conversational": ["bandai_guide_feminine"],
    "gesture": ["bandai_call_normal"],
    "wave": ["bandai_wave_right_hand_normal", "bandai_byebye_both_hands_happy"],
    "dance": ["bandai_dance_short_normal", "cmu_60_04_salsa", "cmu_indian_dance_07"],
    "locomotion": ["bandai_walk_normal", "bandai_run_normal", "cmu_131_01_start_walk_stop"],
    "other": ["bandai_punch_normal", "cmu_131_03_start_hop_stop", "cmu_martial_arts_04"],
    "hand manipulation": ["manipnet_cup1_right_hand", "manipnet_teapot2_left_hand",
                          "manipnet_cube_med2_right_hand", "manipnet_cyl_med3_left_hand"],
}
# --quick: three short clips of three skeleton families and rates.
QUICK_CLIPS = ("bandai_run_normal", "bandai_call_normal", "cmu_131_01_start_walk_stop")

# Skeleton families by file-name pattern (first match wins), the corpus
# folder and file pattern that share the skeleton, and cm per file length
# unit. ManipNet hands split by side: the group map names the hand.
FAMILIES = {
    "bandai": ("bandai_*", "bandai", "*.bvh"),
    "cmu_131": ("cmu_131_*", None, None),
    "cmu_daz": ("cmu_*", "cmu_daz", "*.bvh"),
    "manipnet_left": ("manipnet_*_left*", "manipnet", "*_left_hand.bvh"),
    "manipnet_right": ("manipnet_*_right*", "manipnet", "*_right_hand.bvh"),
}
LENGTH_UNIT_CM = {
    "bandai": (1.0, "cm (mocap README)"),
    "cmu_131": (5.64, "CMU units, 1 unit = 0.0564 m (mocap README)"),
    "cmu_daz": (1.0, "about cm (mocap README; the rest pose is about 153 units tall)"),
    "manipnet_left": (10.0, "about dm (mocap README; the hand spans about 1.4 units)"),
    "manipnet_right": (10.0, "as manipnet_left"),
}


def mocap_dir() -> Path:
    return Path(os.environ.get("MBMC_MOCAP_DIR", REPO.parent / "shared" / "mocap"))


def corpus_dir() -> Path:
    return Path(os.environ.get("MBMC_CORPUS_DIR", Path.home() / ".cache" / "mbmc" / "corpus"))


def family_of(name: str) -> str:
    return next((f for f, (pattern, _, _) in FAMILIES.items() if fnmatch.fnmatch(name, pattern)), name)


def type_of(name: str) -> str:
    return next((t for t, names in CLIP_TYPES.items() if name in names), "other")


@dataclass
class CtcClip:
    """One test clip: the motion as read, and its reference at the coded instants."""

    name: str
    motion: Motion                # the file's values at the file's rate
    length_unit_cm: float
    kind: str = "other"
    family: str = ""
    path: Path | None = None

    @cached_property
    def reference(self) -> Motion:
        return sample_original(self.motion, FRAME_RATE)

    @property
    def frames(self) -> int:
        return self.reference.num_frames

    @property
    def duration(self) -> float:
        """Seconds of coded motion: coded frames over the coded rate."""
        return self.frames / FRAME_RATE

    def training_clips(self) -> list[Path]:
        return training_clips(self.path, self.family) if self.path is not None else []


def load_clip(path: Path) -> CtcClip:
    from ..io.bvh import read_bvh
    path = Path(path)
    family = family_of(path.stem)
    return CtcClip(path.stem, read_bvh(path), LENGTH_UNIT_CM.get(family, (1.0, ""))[0],
                   type_of(path.stem), family, path)


def clip_paths(names=None, source: Path | None = None) -> list[Path]:
    """The named clips (file stems) of the mocap folder, or all of them."""
    source = source or mocap_dir()
    available = {p.stem: p for p in sorted(source.glob("*.bvh"))}
    if names is None:
        return list(available.values())
    missing = [n for n in names if n not in available]
    if missing:
        raise ParameterError(f"unknown clip(s) {', '.join(missing)}; available: {', '.join(available)}")
    return [available[n] for n in names]


def corpus_clips(family: str, corpus: Path | None = None) -> list[Path]:
    """The family's clips in the corpus (``corpus`` or corpus_dir()), in path order; none
    for a family without a corpus."""
    _, folder, pattern = FAMILIES.get(family, (None, None, None))
    return sorted((corpus or corpus_dir()).joinpath(folder).glob(pattern)) if folder else []


def training_clips(test_clip: Path, family: str | None = None, *, source: Path | None = None,
                   corpus: Path | None = None) -> list[Path]:
    """The training files for ``test_clip``: its family's corpus clips and the
    other test clips of its family, without any file equal to it."""
    test_clip = Path(test_clip)
    family = family or family_of(test_clip.stem)
    source = source or test_clip.parent
    candidates = [p for p in sorted(source.glob("*.bvh")) if family_of(p.stem) == family]
    candidates += corpus_clips(family, corpus)
    own = _sha256(test_clip)
    hashes = _manifest_hashes(candidates)
    return [p for p in candidates if p.resolve() != test_clip.resolve() and hashes.get(p, _sha256(p)) != own]


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _manifest_hashes(paths: list[Path]) -> dict[Path, str]:
    """SHA-256 of corpus files from their folder's MANIFEST.tsv (name, repo, path, sha256),
    so a corpus of hundreds of clips is not hashed on every call."""
    out: dict[Path, str] = {}
    for folder in {p.parent for p in paths}:
        manifest = folder / "MANIFEST.tsv"
        if manifest.is_file():
            for line in manifest.read_text(encoding="utf-8").splitlines():
                fields = line.split("\t")
                if len(fields) >= 4:
                    out[folder / fields[0]] = fields[3].strip()
    return out
