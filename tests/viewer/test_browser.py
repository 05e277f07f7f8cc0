"""The written HTML in a real headless chromium: no console error, nothing fetched, the crane where the camera puts it.

The boom tip's pixel is computed here from the camera the test sets (a textbook pinhole, conftest.project)
and the crane's closed-form FK; the screenshot must show the crane's yellow there and not elsewhere.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("meshcat")

import robocrane  # noqa: E402
from robocrane.viewer import Camera, draw_lift, record_lift, show, write_html  # noqa: E402

from .conftest import HEIGHT, WIDTH, crane_colored, crane_near, project  # noqa: E402

D = math.radians


def _clean(loaded) -> None:
    assert loaded.errors == []
    assert [m for m in loaded.console if m[0] == "error"] == []
    assert {url.split(":")[0] for url in loaded.requests} == {"file"}, loaded.requests  # no network, no CDN


def test_configuration_in_the_browser(browser, tmp_path) -> None:
    crane = robocrane.copma510()
    q = [D(30), D(-40), D(80), 5.0, 1.0, 1.0, 0.0]
    camera = Camera(eye=(18.0, -16.0, 14.0), target=(3.0, 1.0, 6.0), fov_deg=45.0)
    page = write_html(show(crane, q, camera=camera), tmp_path / "crane.html")
    loaded = browser.open(page)
    _clean(loaded)
    image = loaded.screenshot()
    assert image.shape == (HEIGHT, WIDTH, 3)
    tip = crane.position(q)
    at_tip = project(tip, camera.eye, camera.target, camera.fov_deg)
    assert 0 < at_tip[0] < WIDTH and 0 < at_tip[1] < HEIGHT
    assert crane_near(image, at_tip) >= 30  # the outer boom's end
    assert crane_near(image, project(tip + [0.0, 0.0, 6.0], camera.eye, camera.target, camera.fov_deg)) == 0  # sky
    pivot = project([0.0, 0.0, crane.l1], camera.eye, camera.target, camera.fov_deg)
    assert crane_near(image, pivot) >= 30  # the inner boom's root
    assert crane_colored(image).sum() > 2000  # a scene, not a blank page


def test_lift_animation_in_the_browser(browser, tmp_path) -> None:
    record = record_lift(2, 3)
    base = record.setup.base
    tips = base.site_from_crane(record.crane.position(record.q))  # boom tips in the site frame [m]
    centre = (tips.min(axis=0) + tips.max(axis=0)) / 2
    camera = Camera(eye=tuple((centre + [-20.0, -24.0, 40.0]).tolist()), target=tuple(centre.tolist()), fov_deg=50.0)
    page = write_html(draw_lift(record, camera=camera), tmp_path / "lift.html")
    loaded = browser.open(page)
    _clean(loaded)
    pixels = []
    for i in (0, len(record.t) // 2, len(record.t) - 1):
        loaded.page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({record.t[i]})")
        loaded.page.wait_for_timeout(400)
        image = loaded.screenshot()
        pixel = project(tips[i], camera.eye, camera.target, camera.fov_deg)
        assert crane_near(image, pixel) >= 20, f"no crane at the boom tip of instant {i}, pixel {pixel}"
        pixels.append(np.array(pixel))
    assert np.linalg.norm(pixels[0] - pixels[-1]) > 40  # the tip travelled across the picture
