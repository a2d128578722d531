"""A self-contained meshcat page: the viewer's own bundle inlined, the scene replayed.

No meshcat server is started. The scene is a list of meshcat commands (the dicts that
``meshcat.commands.*.lower()`` produce); each is packed with msgpack, base64-encoded and
replayed into ``viewer.handle_command_bytearray`` when the page loads — the same commands a
live viewer would receive over its websocket. The page fetches nothing: three.js and the
viewer come inline from the installed meshcat package.

An animated page opened with a time in its URL fragment, ``animation.html#t=2.5``, shows the
animation paused at that playback time [s] (0 to its length, 10 s for a run) and drawn at
once, without waiting for the browser's animation frames; changing the fragment moves it.
Without a fragment the animation plays.
"""

from __future__ import annotations

import base64
import html
from importlib import resources
from pathlib import Path
from typing import Any

import umsgpack

from toolkit.io_utils import write_text_atomic

_TEMPLATE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{policy}">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{bundle}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var scene = {commands};
scene.forEach(function (encoded) {{
  var text = atob(encoded);
  var bytes = new Uint8Array(text.length);
  for (var i = 0; i < text.length; i++) {{ bytes[i] = text.charCodeAt(i); }}
  viewer.handle_command_bytearray(bytes);
}});
// "#t=2.5": pause the animation at playback time 2.5 s and draw that frame now.
function showFragmentTime() {{
  var match = /(?:^#|&)t=([0-9]*\\.?[0-9]+)/.exec(window.location.hash);
  if (match === null || viewer.animator.actions.length === 0) {{ return; }}
  viewer.animator.pause();
  viewer.animator.seek(parseFloat(match[1]));
  viewer.animator.display_progress(parseFloat(match[1]));
  viewer.render();
}}
showFragmentTime();
window.addEventListener("hashchange", showFragmentTime);
</script>
</body>
</html>
"""


#: Nothing may be fetched: scripts and styles are inline, images only data:/blob: URLs.
_POLICY = (
    "default-src 'none'; script-src 'unsafe-inline' 'unsafe-eval'; "
    "style-src 'unsafe-inline'; img-src data: blob:; worker-src blob:"
)


def _bundle() -> str:
    """The installed meshcat viewer bundle (three.js included), safe inside a <script>."""
    path = resources.files("meshcat").joinpath("viewer", "dist", "main.min.js")
    source = path.read_text(encoding="utf-8")
    return source.replace("</script", "<\\/script")


def render_html(commands: list[dict[str, Any]], title: str) -> str:
    """The page replaying ``commands``; ``title`` is escaped (names are data, not markup)."""
    encoded = [base64.b64encode(umsgpack.packb(c)).decode("ascii") for c in commands]
    listing = "[\n" + ",\n".join(f'"{e}"' for e in encoded) + "\n]"
    return _TEMPLATE.format(
        policy=_POLICY, title=html.escape(title), bundle=_bundle(), commands=listing
    )


def write_html(commands: list[dict[str, Any]], title: str, path: str | Path) -> Path:
    """Write the page whole or not at all."""
    return write_text_atomic(Path(path), render_html(commands, title))
