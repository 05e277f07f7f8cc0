"""The evaluation's figures: why a pick failed (pick_cause) and the report of a small rendered data set."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robocrane.vision.evaluate import pick_cause

SITE = Path(__file__).resolve().parents[2] / "examples" / "vision_site.toml"

# The true boxes of a test render (seed 1, image 295, test lighting; x1, y1, x2, y2 px): the container to pick (0)
# behind container 2, container 1 beside them.
TRUTH = np.array([[348.6, 170.2, 621.1, 330.0], [644.0, 207.2, 924.7, 482.5], [326.3, 325.5, 666.6, 548.3]])


def test_a_box_spanning_two_containers_is_a_miss() -> None:
    # The detector's boxes there: containers 1 and 2, and a box from the side face of container 0 down into
    # container 2 (IoU 0.38 with container 0, 0.23 with container 2), placed 2.4 m from container 0's centre,
    # nearer to it than to any other container's. Its box is no container's: the container to pick was missed
    # (the evaluation called it "placed" when it judged by the nearest true centre).
    boxes = [[642.4, 209.1, 918.9, 478.3], [335.8, 322.0, 667.3, 544.9], [353.1, 237.0, 629.1, 409.9]]
    assert pick_cause(TRUTH, 0, boxes, 2) == "missed"


def test_placed_ranked_missed() -> None:
    exact = TRUTH + 2.0
    assert pick_cause(TRUTH, 0, exact, 0) == "placed"
    assert pick_cause(TRUTH, 0, exact, 1) == "ranked"
    assert pick_cause(TRUTH, 0, exact[1:], 0) == "missed"
    # A box overlapping the target by IoU >= 0.5 but another true box more is that other container's.
    both = np.array([[0.0, 0.0, 100.0, 100.0], [10.0, 0.0, 110.0, 100.0]])
    assert pick_cause(both, 0, [[12.0, 0.0, 110.0, 100.0]], 0) == "missed"
    assert pick_cause(both, 1, [[12.0, 0.0, 110.0, 100.0]], 0) == "placed"


def test_report_of_a_rendered_data_set(tmp_path: Path) -> None:
    pytest.importorskip("torch")
    pytest.importorskip("pyrender")
    pytest.importorskip("pycocotools")
    from robocrane.localization import Site
    from robocrane.vision.dataset import render_dataset
    from robocrane.vision.detector import load_detector
    from robocrane.vision.evaluate import evaluate

    site = Site.from_file(SITE)
    render_dataset(site, 3, 2, tmp_path, lighting="test")
    with_containers = sum(1 for im in json.loads((tmp_path / "annotations.json").read_text())["images"]
                          if im["containers"])
    report = evaluate(tmp_path, load_detector(), site)
    assert report["images"] == 3 and 0.0 <= report["map"] <= report["map50"] <= 1.0
    assert report["pick_error_m"]["count"] + report["not_found"] == with_containers
    assert {f["cause"] for f in report["pick_failures"]} <= {"placed", "ranked", "missed"}
    assert 0 <= report["wrong_container"] <= with_containers
