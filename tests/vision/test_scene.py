"""Scenes and their boxes: the corners and the projected boxes against hand computations."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robocrane.errors import InvalidInputError
from robocrane.localization import Camera, Site
from robocrane.vision.scene import CONTAINER_GAP, Scene, container_boxes, container_corners, sample_scene

ROOT = Path(__file__).resolve().parents[2]
SITE = ROOT / "examples" / "vision_site.toml"


def _down_camera(size: tuple[int, int] | None = (1280, 720)) -> Camera:
    """A camera 20 m above the origin looking straight down: camera x = site x, camera y = -site y."""
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # columns: camera axes in the site
    K = np.array([[1000.0, 0.0, 640.0], [0.0, 1000.0, 360.0], [0.0, 0.0, 1.0]])
    return Camera.from_pose(K, [0.0, 0.0, 20.0], rotation=rotation, image_size=size)


def _one(center: list[float], yaw: float) -> Scene:
    return Scene(centers=np.array([center]), yaws=np.array([yaw]), size=np.array([6.0, 2.5, 2.6]),
                 box_lo=np.zeros((0, 3)), box_hi=np.zeros((0, 3)), box_kinds=())


def test_corners_by_hand() -> None:
    corners = container_corners(_one([2.0, 1.0, 1.3], math.pi / 2))[0]
    # Turned a quarter turn: the 6 m side lies along y, the 2.5 m side along x.
    np.testing.assert_allclose(corners.min(axis=0), [2.0 - 1.25, 1.0 - 3.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(corners.max(axis=0), [2.0 + 1.25, 1.0 + 3.0, 2.6], atol=1e-12)


def test_box_by_hand_computation() -> None:
    # The top face (z = 2.6, depth 17.4 m) is nearest to the camera, so it spans the box:
    # u = 640 + 1000 X / 17.4 with X in [-1, 5]; v = 360 - 1000 Y / 17.4 with Y in [-0.25, 2.25].
    boxes, visible = container_boxes(_down_camera(), _one([2.0, 1.0, 1.3], 0.0))
    assert visible.tolist() == [True]
    np.testing.assert_allclose(boxes[0], [640 - 1000 / 17.4, 360 - 2250 / 17.4, 640 + 5000 / 17.4,
                                          360 + 250 / 17.4], atol=1e-9)


def test_box_by_hand_turned_45_degrees() -> None:
    # Yaw 45 deg: the top face's corners reach +-(3 cos 45 + 1.25 sin 45) = +-4.2426... m from the centre in x and y.
    reach = (3.0 + 1.25) / math.sqrt(2.0)
    boxes, _ = container_boxes(_down_camera(), _one([0.0, 0.0, 1.3], math.pi / 4))
    np.testing.assert_allclose(boxes[0], [640 - 1000 * reach / 17.4, 360 - 1000 * reach / 17.4,
                                          640 + 1000 * reach / 17.4, 360 + 1000 * reach / 17.4], atol=1e-9)


def test_box_clipped_to_the_image_and_out_of_view() -> None:
    camera = _down_camera()
    boxes, visible = container_boxes(camera, _one([11.0, 0.0, 1.3], 0.0))
    # x from 8 to 14 m: the left edge is the bottom face's (depth 20 m: 640 + 8000 / 20 = 1040 px, left of the top
    # face's 640 + 8000 / 17.4 = 1099.8 px); the right edge lies past the 1280 px border, where it is cut.
    np.testing.assert_allclose(boxes[0, [0, 2]], [640 + 8000 / 20, 1280.0], atol=1e-9)
    boxes, visible = container_boxes(camera, _one([100.0, 0.0, 1.3], 0.0))
    assert visible.tolist() == [False] and boxes[0].tolist() == [0.0, 0.0, 0.0, 0.0]
    boxes, visible = container_boxes(camera, _one([0.0, 0.0, 25.0], 0.0))  # above the camera: behind it
    assert visible.tolist() == [False]


def test_sample_scene_places_containers_in_the_zone_apart() -> None:
    site = Site.from_file(SITE)
    for seed in range(20):
        setup = site.setups[seed % len(site.setups)]
        scene = sample_scene(site, setup.id, np.random.default_rng(seed))
        assert len(scene.centers) == 3
        assert np.all(setup.zone.contains(scene.centers))
        np.testing.assert_allclose(scene.centers[:, 2], setup.zone.z + 1.3)
        assert np.all((scene.yaws >= 0) & (scene.yaws < math.pi))
        corners = container_corners(scene)[:, :, :2]
        for i in range(3):  # no footprint corner lies inside another footprint (grown by the gap)
            for j in range(3):
                if i != j:
                    c, s = math.cos(scene.yaws[j]), math.sin(scene.yaws[j])
                    local = (corners[i] - scene.centers[j, :2]) @ np.array([[c, -s], [s, c]])
                    inside = (np.abs(local[:, 0]) < 3.0 + CONTAINER_GAP / 2) & \
                        (np.abs(local[:, 1]) < 1.25 + CONTAINER_GAP / 2)
                    assert not inside.any()
        assert "building" in scene.box_kinds and scene.box_kinds.count("carrier") == 2


def test_sample_scene_is_reproducible_and_rejects_an_impossible_zone() -> None:
    site = Site.from_file(SITE)
    a = sample_scene(site, 3, np.random.default_rng(7))
    b = sample_scene(site, 3, np.random.default_rng(7))
    np.testing.assert_array_equal(a.centers, b.centers)
    np.testing.assert_array_equal(a.box_lo, b.box_lo)
    with pytest.raises(InvalidInputError, match="cannot place 12 containers"):
        sample_scene(site, 3, np.random.default_rng(0), n_containers=12)
    with pytest.raises(InvalidInputError, match="n_containers"):
        sample_scene(site, 3, np.random.default_rng(0), n_containers=-1)
