"""Issue 4, paper note: the centre of a tight box around a container is not the image of its centre.

Pins the figures of docs/localization.md ("What equation 7 leaves open", item 4) on examples/site.toml.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from robocrane.localization import Site, bbox_center

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "site.toml"
LENGTH, WIDTH, HEIGHT = 6.0, 2.5, 2.6  # [m]
UNIT_CORNERS = np.array([[sx * LENGTH / 2, sy * WIDTH / 2, sz * HEIGHT]
                         for sx in (-1, 1) for sy in (-1, 1) for sz in (0, 1)])


def horizontal_misses(n: int = 200) -> np.ndarray:
    """``(setups, n, 2)``: horizontal miss [m] back-projecting onto the top and onto the mid-height."""
    rng = np.random.default_rng(20261213)
    site = Site.from_file(EXAMPLE)
    out = []
    for setup in site.setups:
        zone = setup.zone
        base = np.column_stack([rng.uniform(zone.x_min + 3.2, zone.x_max - 3.2, n),
                                rng.uniform(zone.y_min + 3.2, zone.y_max - 3.2, n), np.full(n, zone.z)])
        yaw = rng.uniform(0.0, np.pi, n)
        c, s = np.cos(yaw), np.sin(yaw)
        corners = base[:, None, :] + np.stack([c[:, None] * UNIT_CORNERS[:, 0] - s[:, None] * UNIT_CORNERS[:, 1],
                                               s[:, None] * UNIT_CORNERS[:, 0] + c[:, None] * UNIT_CORNERS[:, 1],
                                               np.broadcast_to(UNIT_CORNERS[:, 2], (n, 8))], axis=-1)
        uv = setup.camera.project(corners)
        centre = bbox_center(uv[..., 0].min(1), uv[..., 1].min(1), uv[..., 0].max(1), uv[..., 1].max(1))
        top = setup.camera.back_project(centre, zone.z + HEIGHT)
        mid = setup.camera.back_project(centre, zone.z + HEIGHT / 2)
        out.append(np.stack([np.linalg.norm((top - base)[:, :2], axis=1),
                             np.linalg.norm((mid - base)[:, :2], axis=1)], axis=-1))
    return np.array(out)


def test_tight_box_centre_bias_issue4() -> None:
    miss = horizontal_misses()
    median = np.median(miss, axis=1)  # (setups, 2)
    worst = miss.max(axis=1)
    # Back-projected onto the container top, the box centre misses by more than a metre...
    assert np.all((median[:, 0] > 1.2) & (median[:, 0] < 1.35)) and worst[:, 0].max() < 1.45
    # ...onto the mid-height by about 0.3 m.
    assert np.all((median[:, 1] > 0.25) & (median[:, 1] < 0.36)) and worst[:, 1].max() < 0.5
