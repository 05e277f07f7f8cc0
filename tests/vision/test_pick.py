"""pick --image: detect, place, pick the nearest container, plan the hook's approach; and its bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("pyrender")

from click.testing import CliRunner  # noqa: E402
from PIL import Image  # noqa: E402

from robocrane.cli import cli  # noqa: E402
from robocrane.errors import InvalidInputError, NoContainerFoundError  # noqa: E402
from robocrane.localization import Site  # noqa: E402
from robocrane.vision.detector import load_detector  # noqa: E402
from robocrane.vision.pick import pick_from_image  # noqa: E402
from robocrane.vision.render import render  # noqa: E402
from robocrane.vision.scene import sample_scene  # noqa: E402

SITE = Path(__file__).resolve().parents[2] / "examples" / "vision_site.toml"


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, np.ndarray, Site]:
    """A picture of setup 3 (test lighting, a seed no training image has), saved, and the centre of the container
    nearest to the crane's slew axis."""
    site = Site.from_file(SITE)
    scene = sample_scene(site, 3, np.random.default_rng(31337))
    picture = render(site, 3, scene, 31337, lighting="test")
    path = tmp_path_factory.mktemp("pick") / "view.png"
    Image.fromarray(picture.image).save(path)
    base = site.setup(3).base
    nearest = scene.centers[int(np.argmin(np.hypot(scene.centers[:, 0] - base.x, scene.centers[:, 1] - base.y)))]
    return path, nearest, site


def test_pick_from_image_finds_the_nearest_container(case: tuple[Path, np.ndarray, Site]) -> None:
    path, nearest, site = case
    picture = np.asarray(Image.open(path).convert("RGB"))
    found = pick_from_image(site, 3, picture, load_detector())
    chosen = found.located[found.chosen].center
    assert np.hypot(*(chosen - nearest)[:2]) <= 0.3
    assert found.plan.success and found.plan.in_zone
    # The hook approaches 2 m above the container's top: its centre + 1.3 m + 2 m.
    np.testing.assert_allclose(found.plan.approach_site, chosen + [0.0, 0.0, 3.3], atol=1e-9)
    np.testing.assert_allclose(found.plan.point_site, chosen, atol=1e-9)
    assert found.radial[found.chosen] == pytest.approx(found.radial.min())
    assert "nearest to the crane's slew axis" in found.why


def test_cli_pick_image(case: tuple[Path, np.ndarray, Site]) -> None:
    path, nearest, _ = case
    result = CliRunner().invoke(cli, ["pick", "--site", str(SITE), "--setup", "3", "--image", str(path)])
    assert result.exit_code == 0, result.output
    assert result.output.startswith("picked container ") and "Joint command" in result.output
    result = CliRunner().invoke(cli, ["pick", "--site", str(SITE), "--setup", "3", "--image", str(path), "--json"])
    data = json.loads(result.output)
    assert data["success"] and len(data["detections"]) == 3
    chosen = data["detections"][data["chosen"]]["center_site"]
    assert all(len(d["center_px"]) == 2 for d in data["detections"])
    assert np.hypot(*(np.array(chosen) - nearest)[:2]) <= 0.3
    assert "nearest" in data["why"]
    assert all(len(d["bbox"]) == 4 for d in data["dropped"])


def test_cli_pick_no_container(tmp_path: Path) -> None:
    site = Site.from_file(SITE)
    path = tmp_path / "empty.png"
    scene = sample_scene(site, 3, np.random.default_rng(8), n_containers=0)
    Image.fromarray(render(site, 3, scene, 8).image).save(path)
    with pytest.raises(NoContainerFoundError, match="no container found"):
        pick_from_image(site, 3, np.asarray(Image.open(path).convert("RGB")))
    result = CliRunner().invoke(cli, ["pick", "--site", str(SITE), "--setup", "3", "--image", str(path)])
    assert result.exit_code == 1
    assert result.output == "Error: no container found in the picture of setup 3's camera\n"


def test_cli_pick_argument_errors(case: tuple[Path, np.ndarray, Site], tmp_path: Path) -> None:
    path = case[0]
    for extra in (["--image", str(path), "--bbox", "1", "2", "3", "4", "--z", "0"], []):
        result = CliRunner().invoke(cli, ["pick", "--site", str(SITE), "--setup", "3", *extra])
        assert result.exit_code == 2 and result.output.count("\n") == 1, result.output
    result = CliRunner().invoke(cli, ["pick", "--site", str(SITE), "--setup", "3", "--image", str(tmp_path / "no.png")])
    assert result.exit_code == 2 and "does not exist" in result.output and result.output.count("\n") == 1
    with pytest.raises(InvalidInputError, match="clearance"):
        pick_from_image(case[2], 3, np.zeros((64, 64, 3), dtype=np.uint8), clearance=-1.0)


def _validation_pick(index: int) -> tuple[float, object]:
    """The pick of image ``index`` of the validation renders (seed 2, test lighting; docs/vision.md), and its error
    [m] to the true centre of the container nearest to the slew axis."""
    from robocrane.vision.dataset import dataset_image

    site = Site.from_file(SITE)
    setup_id, scene, _, picture = dataset_image(site, 2, index, lighting="test")
    base = site.setup(setup_id).base
    nearest = scene.centers[int(np.argmin(np.hypot(scene.centers[:, 0] - base.x, scene.centers[:, 1] - base.y)))]
    found = pick_from_image(site, setup_id, picture.image, load_detector())
    return float(np.hypot(*(found.located[found.chosen].center - nearest)[:2])), found


def test_pick_finds_a_partly_hidden_container() -> None:
    # The container nearest to the crane stands behind another, seen from the camera: its box scores 0.19, below
    # the detector's threshold (0.4), so the pick must consider lower scores (PICK_MIN_SCORE) or it picks the
    # next container, 7.2 m away.
    error, found = _validation_pick(353)
    assert error <= 0.3


def test_pick_takes_the_container_not_its_side_face() -> None:
    # One container: the detector boxes it (0.24) and, better scored (0.59), its sunlit side face as a container
    # of its own, lower in the picture, so placed farther from the crane. Considering both, the pick takes the
    # nearer, the container; with the side face alone it was 2.5 m off.
    error, found = _validation_pick(382)
    assert error <= 0.3 and len(found.detections) == 2


def test_pick_drops_boxes_that_no_container_fits() -> None:
    # A false box at 0.17, between two containers, nearer to the crane than either: the best fitting container's
    # box misses it by 8 % of its size (a true container's box, by at most 5.5 % on the validation renders), so it
    # is dropped; taken for a container, it was picked, 2.5 m from the one to pick.
    error, found = _validation_pick(496)
    assert error <= 0.3 and len(found.dropped) >= 1
    assert "dropped: no container of the known size fits" in found.why


def test_pick_says_when_two_containers_are_about_as_near() -> None:
    # Two containers 0.07 m apart in distance to the slew axis (8.15 m and 8.22 m): the picture cannot rank them
    # (the camera's jitter alone moves a placement by up to 0.2 m); the pick says so.
    _, found = _validation_pick(480)
    assert "either may be the nearer" in found.why
    order = np.sort(found.radial)
    assert order[1] - order[0] < 0.2
