"""The layout library: ``mbmc layout --install``, then encoders and decoders find it."""

from __future__ import annotations

import json

from mbmc.cli import main as cli_main
from mbmc.syntax.units import split_units


def _header_bytes(path) -> int:
    return len(split_units(path.read_bytes())[0].payload)


def test_installed_layout_is_found_by_encode_and_decode(tmp_path, capsys):
    assert cli_main.main(["layout", "builtin:dance", "--install", "--json"]) == 0
    installed = json.loads(capsys.readouterr().out)["installed"]
    assert installed.startswith(str(tmp_path / "layout-library"))

    named, inline = tmp_path / "named.mbmc", tmp_path / "inline.mbmc"
    assert cli_main.main(["encode", "builtin:walk", "-o", str(named), "--json"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["layout_file"] == installed
    assert "layout library" in out.err
    assert cli_main.main(["encode", "builtin:walk", "-o", str(inline), "--layout", "none"]) == 0
    capsys.readouterr()
    assert _header_bytes(named) * 4 < _header_bytes(inline)

    # decode finds the layout in the library without --tables
    assert cli_main.main(["decode", str(named), "-o", str(tmp_path / "named.bvh")]) == 0
    assert cli_main.main(["decode", str(inline), "-o", str(tmp_path / "inline.bvh")]) == 0
    capsys.readouterr()
    named_bvh = (tmp_path / "named.bvh").read_text()
    assert named_bvh.split("MOTION")[0] == (tmp_path / "inline.bvh").read_text().split("MOTION")[0]


def test_a_broken_library_file_is_skipped_with_a_warning(tmp_path, capsys):
    library = tmp_path / "layout-library"
    library.mkdir()
    (library / "broken.mbmc").write_bytes(b"MBMC\x00junk")
    out = tmp_path / "walk.mbmc"
    assert cli_main.main(["encode", "builtin:walk", "-o", str(out)]) == 0
    assert "skipping" in capsys.readouterr().err
    assert cli_main.main(["decode", str(out), "-o", str(tmp_path / "walk.bvh")]) == 0
