"""``mbmc view`` pages in a real browser: headless Chromium opens the page from
file://, the test watches it play and inspects what the canvas shows.

Skipped when /usr/bin/chromium (Debian package ``chromium``, .ci/run installs
it) or the built web/ package (``cd web && npm ci && npm run build``) is absent.
"""

from __future__ import annotations

import base64
import json
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import tool_module

REPO = Path(__file__).resolve().parents[1]
cdp_pipe = tool_module("cdp_pipe")
CHROMIUM, Browser = cdp_pipe.CHROMIUM, cdp_pipe.Browser
PLAYER = REPO / "web" / "dist" / "player.js"

pytestmark = [
    pytest.mark.skipif(not CHROMIUM.exists(), reason="headless Chromium (/usr/bin/chromium) is absent"),
    pytest.mark.skipif(not PLAYER.is_file(), reason="web/dist/player.js is absent (cd web && npm ci && npm run build)"),
]

# The player's unlit colours (web/src/player/main.ts): decoded bones, reference bones.
DECODED = (0xff, 0x7a, 0x00)
REFERENCE = (0x1e, 0x90, 0xff)

# Counts, in the page, the canvas pixels near each colour and the distinct colours
# (a blank canvas has one), and a signature of the whole image.
CANVAS_STATS = """(() => {
  const src = document.getElementById('view');
  const c = document.createElement('canvas');
  c.width = src.width; c.height = src.height;
  const ctx = c.getContext('2d');
  ctx.drawImage(src, 0, 0);
  const px = ctx.getImageData(0, 0, c.width, c.height).data;
  const near = (i, r, g, b) => Math.abs(px[i] - r) + Math.abs(px[i + 1] - g) + Math.abs(px[i + 2] - b) < 40;
  let decoded = 0, reference = 0, hash = 0;
  const colours = new Set();
  for (let i = 0; i < px.length; i += 4) {
    if (near(i, %d, %d, %d)) decoded++;
    if (near(i, %d, %d, %d)) reference++;
    if (colours.size < 1000) colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
    hash = (Math.imul(hash, 31) + px[i] + 7 * px[i + 1] + 13 * px[i + 2]) | 0;
  }
  return {decoded, reference, colours: colours.size, hash, width: c.width, height: c.height};
})()""" % (DECODED + REFERENCE)


def _page(tmp_path: Path, motion: str = "walk", mode: str = "hybrid") -> Path:
    stream = tmp_path / f"{motion}.mbmc"
    page = tmp_path / f"{motion}.html"
    for argv in (["encode", f"builtin:{motion}", "-o", str(stream), "--mode", mode],
                 ["view", str(stream), "--reference", f"builtin:{motion}", "-o", str(page)]):
        subprocess.run([sys.executable, "-m", "mbmc.cli.main", *argv], check=True, capture_output=True)
    return page


def _wait(browser: Browser, expression: str, tries: int = 200):
    """Evaluate until the value is truthy (a bounded number of tries, each a round trip)."""
    for _ in range(tries):
        value = browser.evaluate(expression)
        if value:
            return value
        browser.evaluate("new Promise(r => requestAnimationFrame(() => setTimeout(r, 20)))")
    raise AssertionError(f"never true: {expression}")


def test_page_plays_offline_and_shows_both_skeletons(tmp_path):
    page = _page(tmp_path)
    browser = Browser(tmp_path / "profile")
    try:
        browser.attach_page()
        for domain in ("Runtime", "Log", "Network", "Page"):
            browser.send(f"{domain}.enable")
        browser.send("Page.navigate", {"url": page.as_uri()})
        _wait(browser, "window.mbmcPlayer && window.mbmcPlayer.framesShown > 0")
        assert browser.evaluate("window.mbmcPlayer.error || null") is None

        # Frames advance while it plays.
        first = browser.evaluate("window.mbmcPlayer.frame")
        _wait(browser, f"window.mbmcPlayer.frame !== {first}")
        assert browser.evaluate("window.mbmcPlayer.playing") is True

        # Both figures are drawn, each in its own colour, on a canvas that is not blank.
        stats = _wait(browser, f"(s => s.decoded > 200 && s.reference > 200 && s) ({CANVAS_STATS})")
        assert stats["colours"] > 10

        # Pause, then the scrubber moves the pose.
        browser.evaluate("document.getElementById('play').click()")
        assert browser.evaluate("window.mbmcPlayer.playing") is False
        scrub = "s => { const e = document.getElementById('scrub'); e.value = s; e.dispatchEvent(new Event('input')); }"
        browser.evaluate(f"({scrub})(0)")
        at_start = browser.evaluate(CANVAS_STATS)
        frames = browser.evaluate("window.mbmcPlayer.decoded.frames")
        browser.evaluate(f"({scrub})({frames // 2})")
        assert browser.evaluate("window.mbmcPlayer.frame") == frames // 2
        assert browser.evaluate("document.getElementById('time').textContent").startswith(f"frame {frames // 2 + 1} ")
        at_middle = browser.evaluate(CANVAS_STATS)
        assert at_middle["hash"] != at_start["hash"]
        # Keyboard: one frame step.
        browser.send("Input.dispatchKeyEvent", {"type": "keyDown", "key": "ArrowRight", "code": "ArrowRight",
                                                "windowsVirtualKeyCode": 39})
        assert browser.evaluate("window.mbmcPlayer.frame") == frames // 2 + 1

        shot = browser.send("Page.captureScreenshot", {"format": "png"})
        (tmp_path / "player.png").write_bytes(base64.b64decode(shot["data"]))

        events = browser.events
    finally:
        browser.close()

    errors = [e for e in events if e.get("method") == "Runtime.exceptionThrown"
              or (e.get("method") == "Runtime.consoleAPICalled" and e["params"]["type"] in ("error", "assert"))
              or (e.get("method") == "Log.entryAdded" and e["params"]["entry"]["level"] == "error")]
    assert not errors, json.dumps(errors)[:2000]
    requests = [e["params"]["request"]["url"] for e in events if e.get("method") == "Network.requestWillBeSent"]
    assert requests == [page.as_uri()], requests
    assert (tmp_path / "player.png").stat().st_size > 10_000


def test_view_rejects_a_bad_stream_in_one_line(tmp_path):
    bad = tmp_path / "bad.mbmc"
    bad.write_bytes(b"MBMC\x01\x02ab\x00\x00\x00\x00")
    result = subprocess.run([sys.executable, "-m", "mbmc.cli.main", "view", str(bad), "-o", str(tmp_path / "p.html")],
                            capture_output=True, text=True)
    assert result.returncode == 1
    assert result.stderr.startswith("mbmc: error: ") and "[crc]" in result.stderr
    assert result.stderr.count("\n") == 1
    assert not (tmp_path / "p.html").exists()


def test_pages_of_referenced_tables_and_of_a_stream_without_skeleton(tmp_path):
    # The page decodes with the table files given to mbmc view; a stream without a
    # skeleton gets its facts and a message instead of a figure, and no error either way.
    cases = {"enc_tables_referenced": ["--tables", str(REPO / "bitstreams" / "enc_tables_referenced" / "tables" /
                                                      "tables.mbmc")],
             "enc_no_skeleton": []}
    pages = {}
    for case, extra in cases.items():
        pages[case] = tmp_path / f"{case}.html"
        subprocess.run([sys.executable, "-m", "mbmc.cli.main", "view", str(REPO / "bitstreams" / case / "stream.mbmc"),
                        *extra, "-o", str(pages[case])], check=True, capture_output=True)
    browser = Browser(tmp_path / "profile")
    try:
        browser.attach_page()
        for domain in ("Runtime", "Log", "Page"):
            browser.send(f"{domain}.enable")
        seen = {}
        for case, page in pages.items():
            browser.send("Page.navigate", {"url": page.as_uri()})
            _wait(browser, f"location.href === {json.dumps(page.as_uri())} && window.mbmcPlayer && "
                           "(window.mbmcPlayer.framesShown > 0 || window.mbmcPlayer.error)")
            seen[case] = browser.evaluate("({error: window.mbmcPlayer.error || null, "
                                          "frames: window.mbmcPlayer.decoded.frames, "
                                          "status: document.getElementById('status').textContent, "
                                          "facts: document.getElementById('facts').textContent})")
        events = browser.events
    finally:
        browser.close()
    expected = {case: json.loads((REPO / "bitstreams" / case / "case.json").read_text())["expected"]["frames"]
                for case in cases}
    for case in cases:
        assert seen[case]["error"] is None and seen[case]["frames"] == expected[case], seen[case]
    assert "table_ref" in seen["enc_tables_referenced"]["facts"]
    assert "no skeleton" in seen["enc_no_skeleton"]["status"]
    errors = [e for e in events if e.get("method") == "Runtime.exceptionThrown"
              or (e.get("method") == "Runtime.consoleAPICalled" and e["params"]["type"] in ("error", "assert"))]
    assert not errors, json.dumps(errors)[:2000]


def _checksum(samples) -> int:
    """The page's checksum of the decoded samples, frame-major: h = h * 31 + v in 32-bit wrap."""
    h = 0
    for v in samples:
        h = ((h * 31 + int(v) + 2 ** 31) % 2 ** 32) - 2 ** 31
    return h


def test_the_scrubber_seeks_through_the_index_one_interval_at_a_time(tmp_path):
    # A page opened at #t=2.5 decodes the random access interval that holds frame 75
    # first (found through the index unit), shows that frame, and then decodes the
    # other intervals, those ahead of playback first; the samples it ends with are those of the
    # reference decoder's whole decode.
    from mbmc.decoder.decoder import decode_stream
    from mbmc.seek import access_points, has_index
    stream, page = tmp_path / "walk.mbmc", tmp_path / "walk.html"
    for argv in (["encode", "builtin:walk", "-o", str(stream), "--rap-interval", "1"],
                 ["view", str(stream), "--reference", "builtin:walk", "-o", str(page)]):
        subprocess.run([sys.executable, "-m", "mbmc.cli.main", *argv], check=True, capture_output=True)
    data = stream.read_bytes()
    points = [p.frame for p in access_points(data)]
    assert has_index(data) and len(points) >= 3 and points[-1] > 75
    holding = max(i for i, f in enumerate(points) if f == 0 or f < 75)
    expected = decode_stream(data).samples()
    browser = Browser(tmp_path / "profile")
    try:
        browser.attach_page()
        for domain in ("Runtime", "Log", "Page"):
            browser.send(f"{domain}.enable")
        browser.send("Page.navigate", {"url": page.as_uri() + "#t=2.5"})
        _wait(browser, "window.mbmcPlayer && window.mbmcPlayer.framesShown > 0")
        assert browser.evaluate("window.mbmcPlayer.error || null") is None
        assert browser.evaluate("window.mbmcPlayer.startFrame") == 75
        assert browser.evaluate("window.mbmcPlayer.decoded.points.map(p => p.frame)") == points
        _wait(browser, "window.mbmcPlayer.allDecoded")
        log = browser.evaluate("window.mbmcPlayer.decoded.log")
        got = browser.evaluate("Array.from(window.mbmcPlayer.decoded.samples).reduce((h, v) => (h * 31 + v) | 0, 0)")
        facts = browser.evaluate("document.getElementById('facts').textContent")
        events = browser.events
    finally:
        browser.close()
    assert log[0] == [holding, "first"]
    assert sorted(i for i, _ in log) == list(range(len(points)))          # each interval once
    # then ahead of playback, in the background (or on demand when playback gets there first)
    assert all(reason in ("background", "seek") for _, reason in log[1:])
    assert got == _checksum(expected.reshape(-1))
    assert "mean joint error" in facts
    errors = [e for e in events if e.get("method") == "Runtime.exceptionThrown"]
    assert not errors, json.dumps(errors)[:2000]
