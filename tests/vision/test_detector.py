"""The detector: the shipped weights find the containers of a fresh render; bad images and weights are one line each."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("pyrender")

from click.testing import CliRunner  # noqa: E402
from PIL import Image  # noqa: E402

from robocrane.cli import cli  # noqa: E402
from robocrane.errors import InvalidInputError, ModelFileError  # noqa: E402
from robocrane.localization import Site  # noqa: E402
from robocrane.vision.detector import load_detector, read_image, shipped_weights_path, weights_record  # noqa: E402
from robocrane.vision.model import ContainerNet  # noqa: E402
from robocrane.vision.render import render  # noqa: E402
from robocrane.vision.scene import sample_scene  # noqa: E402

SITE = Path(__file__).resolve().parents[2] / "examples" / "vision_site.toml"


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    w = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    h = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = w * h
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


@pytest.fixture(scope="module")
def view(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, np.ndarray]:
    """A full-size picture of setup 3 under the test lighting (a seed no training image has) and its true boxes,
    each with the image of its container's centre (columns 4 and 5)."""
    site = Site.from_file(SITE)
    scene = sample_scene(site, 3, np.random.default_rng(424242))
    picture = render(site, 3, scene, 424242, lighting="test")
    path = tmp_path_factory.mktemp("view") / "view.png"
    Image.fromarray(picture.image).save(path)
    return path, np.hstack([picture.boxes, picture.camera.project(scene.centers[picture.indices])])


@pytest.fixture(scope="module")
def empty_view(tmp_path_factory: pytest.TempPathFactory) -> Path:
    site = Site.from_file(SITE)
    scene = sample_scene(site, 4, np.random.default_rng(5), n_containers=0)
    path = tmp_path_factory.mktemp("empty") / "empty.png"
    Image.fromarray(render(site, 4, scene, 77, lighting="test").image).save(path)
    return path


def test_shipped_weights_are_small_and_load() -> None:
    path = shipped_weights_path()
    assert path.is_file() and path.stat().st_size <= 20 * 1024 * 1024
    detector = load_detector()
    assert detector.input_width == 640 and 0 < detector.threshold < 1 and detector.flip


def test_detects_the_containers_of_a_fresh_render(view: tuple[Path, np.ndarray]) -> None:
    path, truth = view
    found = load_detector().detect(read_image(path))
    # A smoke test of the shipped weights (the figures of docs/vision.md are measured on 300 renders): every box
    # found is a true one, and at least two of the three containers are found.
    assert len(truth) == 3 and 2 <= len(found) <= 3
    for d in found:
        match = max(truth, key=lambda row: _iou(row[:4], d.bbox))
        assert _iou(match[:4], d.bbox) >= 0.85
        # The image of the container's centre (not the box centre) within 10 px.
        assert np.hypot(*(d.center_px - match[4:])) <= 10.0


def test_cli_detect_json(view: tuple[Path, np.ndarray]) -> None:
    path, truth = view
    result = CliRunner().invoke(cli, ["detect", str(path), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    found = load_detector().detect(read_image(path))
    assert set(data) == {"boxes"} and len(data["boxes"]) == len(found) >= 2
    for item, d in zip(data["boxes"], found, strict=True):
        assert set(item) == {"bbox", "score"} and 0 <= item["score"] <= 1
        np.testing.assert_allclose(item["bbox"], d.bbox, atol=0.01)
        assert max(_iou(np.array(item["bbox"]), box[:4]) for box in truth) >= 0.85
    result = CliRunner().invoke(cli, ["detect", str(path)])
    assert result.exit_code == 0 and "Containers in" in result.output


def test_no_container_found(empty_view: Path) -> None:
    assert load_detector().detect(read_image(empty_view)) == []
    result = CliRunner().invoke(cli, ["detect", str(empty_view)])
    assert result.exit_code == 1
    assert result.output.strip().splitlines()[-1] == f"Error: no container found in {empty_view}"


@pytest.mark.parametrize("kind, message", [
    ("text", "is not an image that can be read"),
    ("empty", "is empty (0 bytes)"),
    ("pixel", "is 1x1 px; the detector needs at least 32x32 px"),
    ("missing", "does not exist"),
    ("truncated", "is not an image that can be read"),
])
def test_bad_images(tmp_path: Path, kind: str, message: str) -> None:
    path = tmp_path / "bad.png"
    if kind == "text":
        path.write_text("not a picture\n")
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "pixel":
        Image.fromarray(np.zeros((1, 1, 3), dtype=np.uint8)).save(path)
    elif kind == "truncated":
        Image.fromarray(np.full((64, 64, 3), 100, dtype=np.uint8)).save(path)
        path.write_bytes(path.read_bytes()[:60])
    with pytest.raises(InvalidInputError) as info:
        read_image(path)
    assert message in str(info.value)
    result = CliRunner().invoke(cli, ["detect", str(path)])
    assert result.exit_code == 2
    assert result.output.startswith("Error: ") and message in result.output and result.output.count("\n") == 1


@pytest.mark.parametrize("kind, message", [
    ("garbage", "is not readable torch weights"),
    ("other", "is not a robocrane container detector"),
    ("shape", "does not fit the detector network"),
    ("missing", "does not exist"),
])
def test_bad_weights(tmp_path: Path, view: tuple[Path, np.ndarray], kind: str, message: str) -> None:
    path = tmp_path / "w.pt"
    if kind == "garbage":
        path.write_bytes(np.random.default_rng(0).bytes(3000))
    elif kind == "other":
        torch.save({"state_dict": {}}, path)
    elif kind == "shape":
        record = weights_record(ContainerNet(8), 8, 384, 0.3, {})
        record["width"] = 16  # tensors of a width-8 net under a width-16 tag
        torch.save(record, path)
    with pytest.raises(ModelFileError, match=message):
        load_detector(path)
    result = CliRunner().invoke(cli, ["detect", str(view[0]), "--weights", str(path)])
    assert result.exit_code == 2
    assert result.output.startswith("Error: weights file ") and message in result.output
    assert result.output.count("\n") == 1
