"""Placing a container from its box: exact boxes give the pose back; the naive box centre is biased."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robocrane.errors import InvalidInputError
from robocrane.localization import Site
from robocrane.vision.locate import locate_container
from robocrane.vision.scene import Scene, container_boxes

SITE = Path(__file__).resolve().parents[2] / "examples" / "vision_site.toml"


def _scene(center: list[float], yaw: float) -> Scene:
    return Scene(centers=np.array([center]), yaws=np.array([yaw]), size=np.array([6.0, 2.5, 2.6]),
                 box_lo=np.zeros((0, 3)), box_hi=np.zeros((0, 3)), box_kinds=())


@pytest.mark.parametrize("setup_id, dx, dy, yaw", [(3, 0.8, -1.2, 0.3), (5, -2.0, 1.5, 1.2), (8, 1.0, 2.0, 2.6)])
def test_exact_box_gives_the_pose_back(setup_id: int, dx: float, dy: float, yaw: float) -> None:
    setup = Site.from_file(SITE).setup(setup_id)
    centre = [setup.zone.center[0] + dx, setup.zone.center[1] + dy, setup.zone.z + 1.3]
    box, visible = container_boxes(setup.camera, _scene(centre, yaw))
    assert visible[0]
    found = locate_container(setup.camera, box[0], setup.zone.z, zone=setup.zone)
    assert np.hypot(*(found.center - centre)[:2]) < 0.01
    assert found.center[2] == pytest.approx(setup.zone.z + 1.3)
    assert found.residual < 0.01
    with_point = locate_container(setup.camera, box[0], setup.zone.z, zone=setup.zone,
                                  center_px=setup.camera.project(np.array(centre)))
    assert np.hypot(*(with_point.center - centre)[:2]) < 0.01
    assert abs((with_point.yaw - yaw + math.pi / 2) % math.pi - math.pi / 2) < 0.01
    # The box centre back-projected at mid-height misses by decimetres (docs/localization.md, item 4).
    assert np.hypot(*(found.naive - centre)[:2]) > 0.05


def test_noisy_box_within_decimetres() -> None:
    setup = Site.from_file(SITE).setup(3)
    rng = np.random.default_rng(1)
    errors = []
    for _ in range(10):
        centre = [rng.uniform(setup.zone.x_min, setup.zone.x_max), rng.uniform(setup.zone.y_min, setup.zone.y_max),
                  setup.zone.z + 1.3]
        box, _ = container_boxes(setup.camera, _scene(centre, float(rng.uniform(0, math.pi))))
        found = locate_container(setup.camera, box[0] + rng.normal(0, 2.0, 4), setup.zone.z, zone=setup.zone)
        errors.append(np.hypot(*(found.center - centre)[:2]))
    assert np.median(errors) < 0.15


def test_noisy_box_and_point_within_three_decimetres() -> None:
    # The box alone is ill-conditioned (a shifted edge is as well explained by another yaw elsewhere); the image of
    # the container's centre pins the place: with 3 px of noise on every edge and on the point, every fit lands
    # within 0.3 m of the truth, equation 7 at mid-height giving about 0.04 m per pixel at this range.
    setup = Site.from_file(SITE).setup(3)
    rng = np.random.default_rng(2)
    errors = []
    for _ in range(20):
        centre = np.array([rng.uniform(setup.zone.x_min, setup.zone.x_max),
                           rng.uniform(setup.zone.y_min, setup.zone.y_max), setup.zone.z + 1.3])
        box, _ = container_boxes(setup.camera, _scene(centre.tolist(), float(rng.uniform(0, math.pi))))
        point = setup.camera.project(centre) + rng.normal(0, 3.0, 2)
        found = locate_container(setup.camera, box[0] + rng.normal(0, 3.0, 4), setup.zone.z, zone=setup.zone,
                                 center_px=point)
        errors.append(np.hypot(*(found.center - centre)[:2]))
    assert max(errors) < 0.3


def test_bad_box() -> None:
    setup = Site.from_file(SITE).setup(3)
    with pytest.raises(InvalidInputError, match="bbox"):
        locate_container(setup.camera, [1.0, 2.0, 3.0], 0.0)
    with pytest.raises(InvalidInputError, match="positive size"):
        locate_container(setup.camera, [500, 200, 700, 400], 0.0, size=(6.0, -1.0, 2.6))
    with pytest.raises(InvalidInputError, match="center_px"):
        locate_container(setup.camera, [500, 200, 700, 400], 0.0, center_px=[600.0])
    with pytest.raises(InvalidInputError, match="center_px"):
        locate_container(setup.camera, [500, 200, 700, 400], 0.0, center_px=[600.0, float("nan")])
