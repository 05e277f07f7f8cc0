"""A meshcat viewer without a server: the scene is kept in memory and written as one self-contained HTML file.

meshcat's :class:`meshcat.Visualizer` sends every command (``set_object``, ``set_transform``,
``set_property``, ``set_animation``, ``delete``) to a window object. :class:`SceneRecorder` is such a
window: it keeps the latest command per path and property, as meshcat's own server does, and
:meth:`SceneRecorder.get_scene` turns them into an HTML page that embeds meshcat's viewer script
(``meshcat/viewer/dist/main.min.js``, shipped inside the meshcat package) and replays the commands in
order. The page loads nothing from the network and needs no server; ``vis.static_html()`` returns it
and ``vis.render_static()`` shows it in a notebook.
"""

from __future__ import annotations

import base64
import html
import os
from importlib import resources
from pathlib import Path
from typing import Any

from robocrane._files import output_file

__all__ = ["SceneRecorder", "offline_visualizer", "write_html"]

# Replay order: objects first, then their properties and transforms, the animation last (it refers to
# the objects by path).
_ORDER = {"set_object": 0, "set_property": 1, "set_transform": 2, "set_animation": 3}


class SceneRecorder:
    """A meshcat window that records the scene instead of sending it to a server.

    Attributes:
        web_url: None: there is no server (``vis.url()`` returns it).
        title: The page's title.
    """

    web_url: str | None = None
    title = "robocrane view"

    def __init__(self) -> None:
        self._commands: dict[tuple[str, str, str], bytes] = {}

    def send(self, command: Any) -> None:
        """Keep ``command`` (a meshcat command object), replacing the one it supersedes."""
        import umsgpack

        data = command.lower()
        kind, path = data["type"], data.get("path", "")
        if kind == "delete":
            prefix = path.rstrip("/") + "/"
            self._commands = {k: v for k, v in self._commands.items() if not (k[1] + "/").startswith(prefix)}
            return
        if kind not in _ORDER:
            return  # capture_image and the like need a browser on the other side: nothing to record
        if kind == "set_object":  # a new object drops the properties set on the old one, as meshcat's server does
            self._commands = {k: v for k, v in self._commands.items() if not (k[0] == "set_property" and k[1] == path)}
        self._commands[(kind, path, str(data.get("property", "")))] = umsgpack.packb(data)

    def commands(self) -> list[bytes]:
        """The recorded commands as msgpack bytes, in replay order."""
        keys = sorted(self._commands, key=lambda k: _ORDER[k[0]])  # stable: insertion order within a kind
        return [self._commands[k] for k in keys]

    def get_scene(self) -> str:
        """The scene as one self-contained HTML page (meshcat's viewer script inlined)."""
        script = (resources.files("meshcat") / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
        blobs = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in self.commands())
        return _PAGE.format(title=html.escape(self.title), script=script, blobs=blobs)

    def wait(self) -> str:
        """Nothing to wait for: no browser connects to a recorder."""
        return "ok"

    def close(self) -> None:
        """Nothing to close."""

    def __repr__(self) -> str:
        return f"SceneRecorder({len(self._commands)} commands)"


# The viewer's own bootstrap: decode each command and hand it to the viewer synchronously, in order.
_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{script}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var robocraneScene = [
{blobs}
];
for (const text of robocraneScene) {{
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}}
document.title = document.title + " (" + robocraneScene.length + " commands)";
</script>
</body>
</html>
"""


def offline_visualizer(title: str = "robocrane view") -> Any:
    """A :class:`meshcat.Visualizer` on a :class:`SceneRecorder` (no server, no port)."""
    import meshcat

    recorder = SceneRecorder()
    recorder.title = title
    return meshcat.Visualizer(window=recorder)


def write_html(vis: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``vis.static_html()`` to ``path`` atomically, so a failed or interrupted write keeps the old file.

    Raises:
        ModelFileError: When the file cannot be written (a missing or read-only folder, a folder in its place).
    """
    page = vis.static_html()
    with output_file(path, "the HTML view") as temporary:
        temporary.write_text(page, encoding="utf-8")
    return Path(path)
