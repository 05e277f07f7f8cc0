"""The server-less meshcat window: the latest command per path wins, deletes drop subtrees, the page replays them."""

from __future__ import annotations

import base64
import re

import numpy as np
import pytest

pytest.importorskip("meshcat")

import meshcat.geometry as g  # noqa: E402
import umsgpack  # noqa: E402

from robocrane.viewer import offline_visualizer, write_html  # noqa: E402


def _sent(vis) -> list[dict]:
    return [umsgpack.unpackb(c) for c in vis.window.commands()]


def test_latest_command_per_path_and_property_wins() -> None:
    vis = offline_visualizer()
    vis["a"].set_transform(np.eye(4))
    moved = np.eye(4)
    moved[:3, 3] = (1.0, 2.0, 3.0)
    vis["a"].set_transform(moved)
    vis["a"].set_property("visible", False)
    vis["a"].set_object(g.Box([1, 1, 1]))  # a new object drops the old properties
    vis["a"].set_property("color", [1, 0, 0, 1])
    sent = _sent(vis)
    assert [c["type"] for c in sent] == ["set_object", "set_property", "set_transform"]  # replay order
    assert sent[1]["property"] == "color"
    assert sent[2]["matrix"][12:15] == [1.0, 2.0, 3.0]  # column-major: the translation is last


def test_delete_drops_the_subtree_only() -> None:
    vis = offline_visualizer()
    for path in ("crane/boom", "crane/boom/tip", "cranes", "site"):
        vis[path].set_object(g.Box([1, 1, 1]))
    vis["crane"].delete()
    assert sorted(c["path"] for c in _sent(vis)) == ["/meshcat/cranes", "/meshcat/site"]


def test_page_embeds_the_commands_in_order(tmp_path) -> None:
    vis = offline_visualizer("a title")
    vis["x"].set_object(g.Sphere(1.0))
    vis["x"].set_transform(np.eye(4))
    page = write_html(vis, tmp_path / "x.html").read_text()
    assert page == vis.static_html()
    assert "<title>a title</title>" in page
    blobs = re.findall(r'"([A-Za-z0-9+/=]{20,})"', page.split("var robocraneScene = [", 1)[1])
    assert [umsgpack.unpackb(base64.b64decode(b))["type"] for b in blobs] == ["set_object", "set_transform"]
    assert vis.url() is None  # no server
