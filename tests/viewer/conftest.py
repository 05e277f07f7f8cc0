"""Fixtures of the viewer tests: a real headless chromium (Debian's package) driven by playwright.

The browser tests skip, saying why, only when chromium is not installed; CI installs it (.ci/run).
The flags are those that work on a machine without network access: no sandbox (root in a container),
software WebGL (no GPU), and none of chromium's background connections.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("meshcat")

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
WIDTH, HEIGHT = 960, 640


@dataclass
class LoadedPage:
    """A page opened in chromium, with what it said and fetched."""

    page: Any
    console: list[tuple[str, str]] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)

    def screenshot(self) -> np.ndarray:
        """The viewport as an ``(HEIGHT, WIDTH, 3)`` uint8 RGB array."""
        import io

        from PIL import Image

        return np.asarray(Image.open(io.BytesIO(self.page.screenshot())).convert("RGB"))


class Browser:
    """Opens files in one headless chromium, each in a new tab."""

    def __init__(self, context: Any) -> None:
        self.context = context

    def open(self, path: Path, settle_ms: int = 1500) -> LoadedPage:
        page = self.context.new_page()
        page.set_viewport_size({"width": WIDTH, "height": HEIGHT})
        loaded = LoadedPage(page)
        page.on("console", lambda m: loaded.console.append((m.type, m.text)))
        page.on("pageerror", lambda e: loaded.errors.append(str(e)))
        page.on("request", lambda r: loaded.requests.append(r.url))
        page.goto(path.resolve().as_uri(), wait_until="load")
        page.wait_for_function("document.title.endsWith('commands)')", timeout=20_000)  # the scene was replayed
        page.wait_for_timeout(settle_ms)  # a few frames rendered
        return loaded


@pytest.fixture(scope="session")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Browser]:
    """A headless chromium with a new, empty profile."""
    if CHROMIUM is None:
        pytest.skip("chromium is not installed (Debian: apt-get install chromium); the browser tests need it")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM, headless=True,
            args=FLAGS[1:], viewport={"width": WIDTH, "height": HEIGHT})
        try:
            yield Browser(context)
        finally:
            context.close()


def project(point: Any, eye: Any, target: Any, fov_deg: float, width: int = WIDTH, height: int = HEIGHT) -> tuple[
        float, float]:
    """Pixel (column, row) of a site point seen by a pinhole camera at ``eye`` looking at ``target``, z up.

    The textbook look-at camera (forward f, right r = f x z, up u = r x f) with a vertical field of view
    ``fov_deg`` and square pixels; written here, independently of the viewer's code.
    """
    eye, target, p = (np.asarray(v, dtype=float) for v in (eye, target, point))
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    v = p - eye
    depth = v @ f
    half = math.tan(math.radians(fov_deg) / 2)
    x_ndc = (v @ r) / (depth * half * width / height)
    y_ndc = (v @ u) / (depth * half)
    return (x_ndc + 1) / 2 * width, (1 - y_ndc) / 2 * height


def crane_colored(image: np.ndarray) -> np.ndarray:
    """Pixels of the crane's yellow (0xF2B600) under any white light: red strong, green 0.6-0.9 of it, no blue."""
    rgb = image.astype(float)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > 90) & (g > 0.6 * r) & (g < 0.9 * r) & (b < 0.35 * r)


def crane_near(image: np.ndarray, pixel: tuple[float, float], radius: int = 14) -> int:
    """How many crane-coloured pixels lie within ``radius`` pixels of ``pixel``."""
    col, row = int(round(pixel[0])), int(round(pixel[1]))
    window = crane_colored(image)[max(row - radius, 0):row + radius + 1, max(col - radius, 0):col + radius + 1]
    return int(window.sum())
