"""Renders: the drawn silhouettes fill exactly the boxes of equation 7; randomization stays in its bounds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyrender")

from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.localization import Site  # noqa: E402
from robocrane.vision.randomization import CAMERA_JITTER, LIGHTING, draw_appearance  # noqa: E402
from robocrane.vision.render import render  # noqa: E402
from robocrane.vision.scene import Scene, sample_scene  # noqa: E402

SITE = Path(__file__).resolve().parents[2] / "examples" / "vision_site.toml"


@pytest.fixture(scope="module")
def site() -> Site:
    return Site.from_file(SITE)


def _silhouette_box(depth: np.ndarray, camera: object, ground_z: float) -> list[float]:
    """The extent of the pixels nearer than the ground plane: the container's silhouette (independent of the boxes).

    The ground's depth at each pixel centre is found from the pixel's ray and the plane z = ground_z
    (Camera.back_project), so a pixel belongs to the container where the drawn depth is 5 cm short of it.
    """
    height, width = depth.shape
    v, u = np.mgrid[0:height, 0:width]
    centres = np.stack([u + 0.5, v + 0.5], axis=-1).reshape(-1, 2)
    ground = camera.back_project(centres, ground_z)  # type: ignore[attr-defined]
    ground_depth = ((ground @ camera.R.T + camera.t)[:, 2]).reshape(height, width)  # type: ignore[attr-defined]
    rows, cols = np.nonzero((depth > 0) & (depth < ground_depth - 0.05))
    return [cols.min(), rows.min(), cols.max() + 1, rows.max() + 1]


@pytest.mark.parametrize("setup_id", [3, 5])
def test_silhouette_fills_the_projected_box(site: Site, setup_id: int) -> None:
    zone = site.setup(setup_id).zone
    scene = Scene(centers=np.array([[zone.center[0] + 0.7, zone.center[1] - 0.4, zone.z + 1.3]]),
                  yaws=np.array([0.6]), size=np.array([6.0, 2.5, 2.6]), box_lo=np.zeros((0, 3)),
                  box_hi=np.zeros((0, 3)), box_kinds=())
    picture = render(site, setup_id, scene, 11, scale=0.5)
    assert picture.image.shape == (360, 640, 3) and picture.image.dtype == np.uint8
    assert picture.indices.tolist() == [0]
    # The pixels covered by the silhouette reach the box's edges to within one pixel.
    np.testing.assert_allclose(_silhouette_box(picture.depth, picture.camera, zone.z), picture.boxes[0], atol=1.0)


def test_jitter_within_bounds_and_reproducible(site: Site) -> None:
    scene = sample_scene(site, 3, np.random.default_rng(2))
    a = render(site, 3, scene, 5, scale=0.25)
    b = render(site, 3, scene, 5, scale=0.25)
    np.testing.assert_array_equal(a.image, b.image)
    np.testing.assert_array_equal(a.boxes, b.boxes)
    nominal = site.setup(3).camera
    shift = np.abs(a.camera.position - nominal.position)
    assert np.all(shift <= CAMERA_JITTER["shift_m"] + 1e-12)
    turn = np.degrees(np.arccos(np.clip((np.trace(a.camera.R @ nominal.R.T) - 1) / 2, -1, 1)))
    assert 0 < turn <= CAMERA_JITTER["angle_deg"] + 1e-9
    c = render(site, 3, scene, 6, scale=0.25)
    assert not np.array_equal(a.image, c.image)


def test_lighting_sets_do_not_overlap() -> None:
    for key in ("elevation_deg", "sun", "ambient"):
        train, test = LIGHTING["train"][key], LIGHTING["test"][key]
        assert train[1] < test[0] or test[1] < train[0], key
    rng = np.random.default_rng(0)
    for _ in range(50):
        look = draw_appearance(rng, "test")
        elevation = np.degrees(np.arcsin(-look.sun_direction[2]))
        assert 12.0 <= elevation <= 28.0 and 0.9 <= look.sun <= 1.1 and 0.1 <= look.ambient <= 0.2


def test_bad_arguments(site: Site) -> None:
    scene = sample_scene(site, 3, np.random.default_rng(0))
    with pytest.raises(InvalidInputError, match="lighting must be one of train, test"):
        render(site, 3, scene, 0, lighting="night", scale=0.25)
    with pytest.raises(InvalidInputError, match="scale must be"):
        render(site, 3, scene, 0, scale=2.0)
    with pytest.raises(InvalidInputError, match="seed must be"):
        render(site, 3, scene, -1)
    with pytest.raises(InvalidInputError, match="no setup position 42"):
        render(site, 42, scene, 0)
