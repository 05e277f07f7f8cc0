"""The rendered data set: COCO's format (read back by pycocotools), the image files, reproducibility."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyrender")

from click.testing import CliRunner  # noqa: E402
from PIL import Image  # noqa: E402

from robocrane.cli import cli  # noqa: E402
from robocrane.localization import Site  # noqa: E402
from robocrane.vision.dataset import render_dataset  # noqa: E402
from robocrane.vision.scene import container_boxes, sample_scene  # noqa: E402

SITE = Path(__file__).resolve().parents[2] / "examples" / "vision_site.toml"


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("coco")
    result = CliRunner().invoke(cli, ["render-dataset", "--site", str(SITE), "--n", "4", "--seed", "9", "--scale",
                                      "0.25", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert f"Wrote 4 images to {out / 'images'}" in result.output
    return out


def test_coco_format(dataset: Path) -> None:
    coco = json.loads((dataset / "annotations.json").read_text())
    assert set(coco) == {"info", "images", "annotations", "categories"}
    assert coco["categories"] == [{"id": 1, "name": "container", "supercategory": "object"}]
    assert [im["id"] for im in coco["images"]] == [1, 2, 3, 4]
    ids = set()
    for ann in coco["annotations"]:
        assert ann["category_id"] == 1 and ann["iscrowd"] == 0 and ann["image_id"] in (1, 2, 3, 4)
        x, y, w, h = ann["bbox"]
        assert w > 0 and h > 0 and ann["area"] == pytest.approx(w * h)
        ids.add(ann["id"])
    assert ids == set(range(1, len(coco["annotations"]) + 1))
    for im in coco["images"]:
        with Image.open(dataset / "images" / im["file_name"]) as picture:
            assert picture.size == (im["width"], im["height"]) == (320, 180)
        boxes = [a for a in coco["annotations"] if a["image_id"] == im["id"]]
        assert len(boxes) <= len(im["containers"])
        for ann in boxes:
            x, y, w, h = ann["bbox"]
            assert 0 <= x and 0 <= y and x + w <= 320 + 1e-9 and y + h <= 180 + 1e-9
    from pycocotools.coco import COCO

    api = COCO(str(dataset / "annotations.json"))
    assert len(api.getImgIds()) == 4 and api.getCatIds() == [1]


def test_boxes_match_the_scene_of_each_image(dataset: Path) -> None:
    """An annotation is the box of the image's container (and the image of its centre) as the site camera sees it,
    to within the camera jitter."""
    coco = json.loads((dataset / "annotations.json").read_text())
    site = Site.from_file(SITE)
    for ann in coco["annotations"]:
        im = coco["images"][ann["image_id"] - 1]
        c = im["containers"][ann["container"]]
        nominal = sample_scene(site, im["setup"], np.random.default_rng(0), n_containers=1)
        one = type(nominal)(centers=np.array([c["center"]]), yaws=np.array([c["yaw"]]), size=nominal.size,
                            box_lo=nominal.box_lo, box_hi=nominal.box_hi, box_kinds=nominal.box_kinds)
        box, _ = container_boxes(site.setup(im["setup"]).camera, one)
        x, y, w, h = ann["bbox"]
        # 0.3 deg of jitter moves a point by about 900 * 0.0052 = 4.7 px at full size, 1.2 px at a quarter.
        np.testing.assert_allclose([x, y, x + w, y + h], box[0] * 0.25, atol=2.5)
        # center_px is the image of the container's centre, not the box centre: the same within the jitter, and
        # inside the box.
        centre = site.setup(im["setup"]).camera.project(np.array(c["center"]))
        np.testing.assert_allclose(ann["center_px"], centre * 0.25, atol=2.5)
        assert x < ann["center_px"][0] < x + w and y < ann["center_px"][1] < y + h


def test_reproducible_for_a_seed(dataset: Path, tmp_path: Path) -> None:
    render_dataset(Site.from_file(SITE), 2, 9, tmp_path, scale=0.25)
    again = json.loads((tmp_path / "annotations.json").read_text())
    first = json.loads((dataset / "annotations.json").read_text())
    assert again["images"] == first["images"][:2]  # image i does not depend on n
    for name in ("000000.png", "000001.png"):
        assert (tmp_path / "images" / name).read_bytes() == (dataset / "images" / name).read_bytes()


def test_unwritable_output(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    result = CliRunner().invoke(cli, ["render-dataset", "--site", str(SITE), "--n", "1", "--scale", "0.25",
                                      "-o", str(blocker / "sub")])
    assert result.exit_code == 2
    assert result.output.startswith("Error: cannot write the image to ") and result.output.count("\n") == 1


def test_dataset_image_is_the_written_image(dataset: Path) -> None:
    from robocrane.vision.dataset import dataset_image

    coco = json.loads((dataset / "annotations.json").read_text())
    setup_id, scene, render_seed, picture = dataset_image(Site.from_file(SITE), 9, 2, scale=0.25)
    im = coco["images"][2]
    assert (setup_id, render_seed) == (im["setup"], im["seed"])
    np.testing.assert_allclose(scene.centers, [c["center"] for c in im["containers"]])
    written = np.asarray(Image.open(dataset / "images" / "000002.png").convert("RGB")).astype(int)
    # Mesa's rasterizer may differ in a few edge pixels from one run to the next.
    assert np.mean(np.abs(picture.image.astype(int) - written) > 2) < 1e-3
