"""``mbmc view``: one self-contained HTML page that plays a stream in 3-D.

The page holds everything it needs (no network request of any kind, so it
works from a ``file://`` URL): the stream and any table files in base64, the
player script bundled by esbuild from ``web/`` (three.js and the TypeScript
decoder, which decodes the stream in the page), and, with ``--reference``,
the reference motion at the stream's frame rate, whose joint positions the
page computes with the same forward kinematics as the decoded motion's, so
the per-joint error shows the coding, not two FK conventions.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path

from ..errors import ParameterError

WEB = Path(__file__).resolve().parents[3] / "web"
PLAYER_SCRIPT = WEB / "dist" / "player.js"
TEMPLATE = Path(__file__).with_name("view_template.html")


def register(subparsers) -> None:
    p = subparsers.add_parser("view", help="write a self-contained HTML player for a stream",
                              description="Write one HTML file that decodes STREAM in the page with the "
                                          "TypeScript decoder and plays it in 3-D, offline from file://. "
                                          "The page decodes one random access interval at a time, found "
                                          "through the stream's index: open PAGE.html#t=SECONDS (or "
                                          "#frame=N) to start at that time. "
                                          "Needs the built web/ package (cd web && npm ci && npm run build).")
    p.add_argument("stream", metavar="STREAM.mbmc")
    p.add_argument("--reference", metavar="CLIP.bvh",
                   help="the original motion (BVH or builtin:NAME), drawn in its own colour, with per-joint error")
    p.add_argument("--tables", action="append", metavar="T.mbmc",
                   help="table file(s) the stream references by hash (repeatable)")
    p.add_argument("-o", "--output", required=True, metavar="PAGE.html")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..io.atomic import write_text_atomic
    from .common import check_output_suffix
    check_output_suffix(args.output, (".html",))
    page = build_page(Path(args.stream), reference=args.reference,
                      tables=[Path(t) for t in args.tables or []])
    write_text_atomic(Path(args.output), page)
    print(f"wrote {args.output} ({len(page.encode('utf-8'))} bytes)")
    return 0


def build_page(stream: Path, *, reference: str | None = None, tables: list[Path] = ()) -> str:
    """The page's HTML. The stream is decoded here too, so that a bad stream
    or a reference of another skeleton is a one-line error, not a broken page."""
    from ..decoder.decoder import decode_stream, load_table_library
    if not PLAYER_SCRIPT.is_file():
        raise ParameterError(f"{PLAYER_SCRIPT} is missing: build it with (cd web && npm ci && npm run build)")
    data = stream.read_bytes()
    decoded = decode_stream(data, library=load_table_library(tables), path=str(stream))
    page_data = {
        "name": stream.name,
        "stream": base64.b64encode(data).decode("ascii"),
        "tables": [base64.b64encode(Path(t).read_bytes()).decode("ascii") for t in tables],
        "reference": _reference(reference, decoded) if reference else None,
    }
    script = PLAYER_SCRIPT.read_text(encoding="utf-8")
    legend = ('<span style="background:#1e90ff"></span>reference' if reference else "")
    # JSON and script go inside <script> elements: no "</" may appear in them.
    data_text = json.dumps(page_data, separators=(",", ":")).replace("<", "\\u003c")
    script = script.replace("</script", "<\\/script").replace("<!--", "<\\!--")
    return (TEMPLATE.read_text(encoding="utf-8")
            .replace("__TITLE__", _escape(stream.name))
            .replace("__REFERENCE_LEGEND__", legend)
            .replace("__DATA__", data_text)
            .replace("__SCRIPT__", script))


def _reference(source: str, decoded) -> dict:
    """The reference motion as the encoder saw it (at the stream's rate), with its skeleton."""
    import numpy as np
    from .common import load_motion
    from .eval import _prepared_reference
    motion = load_motion(source)
    prepared = _prepared_reference(motion, decoded.seq, len(decoded.frames), source)
    values = np.ascontiguousarray(prepared.motion.values, dtype="<f4")
    return {
        "name": Path(source).name if not source.startswith("builtin:") else source,
        "joints": [{"name": j.name, "parent": j.parent, "offset": list(j.offset), "channels": list(j.channels),
                    "endSite": list(j.end_site) if j.end_site is not None else None}
                   for j in prepared.motion.skeleton.joints],
        "frames": int(values.shape[0]),
        "dofs": int(values.shape[1]),
        "values": base64.b64encode(values.tobytes()).decode("ascii"),
    }


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
