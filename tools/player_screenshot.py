#!/usr/bin/env python3
"""The README's screenshot of the player: encode a built-in motion, make its
page with ``mbmc view --reference``, open it in headless Chromium, pause at a
frame and save the PNG.

    python tools/player_screenshot.py [-o docs/player.png] [--motion dance] [--mode hybrid]

Needs /usr/bin/chromium and the built web/ package.
"""

from __future__ import annotations

import argparse
import base64
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cdp_pipe import Browser  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default=str(REPO / "docs" / "player.png"))
    parser.add_argument("--motion", default="dance")
    parser.add_argument("--mode", default="hybrid")
    parser.add_argument("--frame", type=float, default=0.4, help="where to pause, as a fraction of the clip")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="mbmc-shot-") as tmp:
        tmp = Path(tmp)
        stream, page = tmp / "clip.mbmc", tmp / f"{args.motion}.html"
        mbmc = [sys.executable, "-m", "mbmc.cli.main"]
        subprocess.run([*mbmc, "encode", f"builtin:{args.motion}", "-o", str(stream), "--mode", args.mode],
                       check=True, capture_output=True)
        subprocess.run([*mbmc, "view", str(stream), "--reference", f"builtin:{args.motion}", "-o", str(page)],
                       check=True, capture_output=True)
        browser = Browser(tmp / "profile", window=(1280, 760))
        try:
            browser.attach_page()
            browser.send("Page.enable")
            browser.send("Page.navigate", {"url": page.as_uri()})
            for _ in range(200):
                if browser.evaluate("!!(window.mbmcPlayer && window.mbmcPlayer.framesShown)"):
                    break
                browser.evaluate("new Promise(r => setTimeout(r, 50))")
            browser.evaluate("document.getElementById('play').click()")
            browser.evaluate(f"(() => {{ const e = document.getElementById('scrub'); "
                             f"e.value = Math.round(window.mbmcPlayer.decoded.frames * {args.frame}); "
                             f"e.dispatchEvent(new Event('input')); }})()")
            browser.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
            shot = browser.send("Page.captureScreenshot", {"format": "png"})
        finally:
            browser.close()
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_bytes(base64.b64decode(shot["data"]))
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
