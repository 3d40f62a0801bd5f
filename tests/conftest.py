"""Shared test fixtures.

Real motion-capture clips live outside the repository (``../shared/mocap``
beside the checkout, or ``$MBMC_MOCAP_DIR``); tests that use them skip when
they are absent.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def tool_module(name: str):
    """tools/NAME.py imported as the module ``name`` (registered in sys.modules, where
    dataclasses and pickling look their module up)."""
    import importlib.util
    import sys
    spec = importlib.util.spec_from_file_location(name, REPO / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def mocap_dir() -> Path:
    return Path(os.environ.get("MBMC_MOCAP_DIR", REPO.parent / "shared" / "mocap"))


def mocap_clips() -> list[Path]:
    d = mocap_dir()
    return sorted(d.glob("*.bvh")) if d.is_dir() else []


@pytest.fixture
def real_clips() -> list[Path]:
    clips = mocap_clips()
    if not clips:
        pytest.skip("real motion-capture clips (../shared/mocap) are absent")
    return clips


@pytest.fixture(autouse=True)
def empty_layout_library(tmp_path, monkeypatch):
    """Every test starts with an empty layout library (mbmc.encoder.layout_library), not
    the one of the user running the tests."""
    monkeypatch.setenv("MBMC_LIBRARY", str(tmp_path / "layout-library"))
