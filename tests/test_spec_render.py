"""The built specification renders in a real browser (headless Chromium).

Skipped when /usr/bin/chromium is absent (Debian package ``chromium``).
Checks the rendered DOM - MathML and tables present, every internal link
resolving - and saves a screenshot of the first syntax table as a build
artefact, spec/build/first_syntax_table.png.
"""

from __future__ import annotations

import re
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

from mbmc.syntax.structures import ALL_SYNTAX
from conftest import tool_module

REPO = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
BUILD = REPO / "spec" / "build"
SCREENSHOT = BUILD / "first_syntax_table.png"

pytestmark = pytest.mark.skipif(not CHROMIUM.exists(), reason="headless Chromium (/usr/bin/chromium) is absent")


def _load_build_spec():
    return tool_module("build_spec")


def _chromium(args: list[str], profile: Path) -> subprocess.CompletedProcess:
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}"]
    return subprocess.run([str(CHROMIUM), *flags, *args], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def page(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("spec") / "mbmc.html"
    assert _load_build_spec().main(["--out", str(out)]) == 0
    return out


class _Dom(HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.hrefs, self.tags = set(), [], {}

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags[tag] = self.tags.get(tag, 0) + 1
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and (a.get("href") or "").startswith("#"):
            self.hrefs.append(a["href"][1:])


def test_rendered_dom_has_mathml_tables_and_no_broken_reference(page, tmp_path):
    result = _chromium(["--dump-dom", page.as_uri()], tmp_path / "profile")
    assert result.returncode == 0, result.stderr[-2000:]
    dom = _Dom()
    dom.feed(result.stdout)
    assert dom.tags.get("math", 0) > 40, "equations did not render as MathML"
    assert dom.tags.get("table", 0) > 20
    for syntax in ALL_SYNTAX:
        assert f"syntax-{syntax.name}" in dom.ids
    assert "clause-8.4.4" in dom.ids and "table-levels" in dom.ids
    broken = sorted({h for h in dom.hrefs if h not in dom.ids})
    assert not broken
    assert not re.search(r"\[\[(clause|table|eq|fig|bib):|\{\{(syntax|code|docstring|table):", result.stdout), \
        "an unexpanded directive or reference"


def test_screenshot_of_the_first_syntax_table(page, tmp_path):
    # Headless Chromium paints a blank page when the top-level document is
    # scrolled to a fragment, so the page is framed: the frame scrolls to the
    # anchor and the capture shows it.
    first = ALL_SYNTAX[0].name
    frame = tmp_path / "frame.html"
    frame.write_text('<!DOCTYPE html><html><body style="margin:0">'
                     f'<iframe src="{page.as_uri()}#syntax-{first}" '
                     'style="border:0;width:100vw;height:100vh"></iframe></body></html>', encoding="utf-8")
    BUILD.mkdir(parents=True, exist_ok=True)
    shot = tmp_path / "shot.png"
    result = _chromium(["--hide-scrollbars", "--window-size=1100,1400", "--virtual-time-budget=3000",
                        f"--screenshot={shot}", frame.as_uri()], tmp_path / "profile")
    assert result.returncode == 0, result.stderr[-2000:]
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > 20_000, "the screenshot looks blank"
    SCREENSHOT.write_bytes(data)
