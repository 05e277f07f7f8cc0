"""The network's shapes, the decoding of its maps, and non-maximum suppression, against hand-made maps."""

from __future__ import annotations

import math

import pytest

torch = pytest.importorskip("torch")

from robocrane.vision.model import DIST_UNIT, STRIDE, ContainerNet, decode, nms  # noqa: E402


def test_output_shapes() -> None:
    heat, dist, point = ContainerNet(8)(torch.zeros(2, 3, 64, 96))
    assert heat.shape == (2, 1, 16, 24) and dist.shape == (2, 4, 16, 24) and point.shape == (2, 2, 16, 24)


def test_decode_one_peak_by_hand() -> None:
    heat = torch.full((1, 10, 12), -10.0)
    heat[0, 4, 5] = 3.0  # sigmoid(3) = 0.9526
    dist = torch.zeros(4, 10, 12)
    # Every cell predicts the same box: 10 px left, 8 up, 20 right, 12 down of its own centre.
    for k, d in enumerate((10.0, 8.0, 20.0, 12.0)):
        dist[k] = math.log(d / DIST_UNIT)
    point = torch.zeros(2, 10, 12)
    point[0], point[1] = 6.0 / DIST_UNIT, -3.0 / DIST_UNIT  # every cell: the centre point 6 px right, 3 px up
    boxes, scores, points = decode(heat, dist, point, threshold=0.5)
    assert boxes.shape == (1, 4) and points.shape == (1, 2)
    # The neighbours weigh sigmoid(-10) each against 0.9526: the box is the peak cell's, to 1e-3 px.
    cx, cy = (5 + 0.5) * STRIDE, (4 + 0.5) * STRIDE
    assert boxes[0].tolist() == pytest.approx([cx - 10, cy - 8, cx + 20, cy + 12], abs=1e-3)
    assert points[0].tolist() == pytest.approx([cx + 6, cy - 3], abs=1e-3)
    assert float(scores[0]) == pytest.approx(1 / (1 + math.exp(-3.0)), abs=1e-6)


def test_decode_averages_the_neighbourhood() -> None:
    heat = torch.full((1, 5, 5), -20.0)
    heat[0, 2, 2] = 0.0  # score 0.5
    heat[0, 2, 3] = -0.5  # score 0.3775, not a peak
    dist = torch.full((4, 5, 5), math.log(4.0 / DIST_UNIT))  # every cell: a box of +-4 px around its centre
    boxes, _, points = decode(heat, dist, torch.zeros(2, 5, 5), threshold=0.4)
    w1, w2 = 0.5, 1 / (1 + math.exp(0.5))
    centre_x = ((2.5 * STRIDE) * w1 + (3.5 * STRIDE) * w2) / (w1 + w2)  # the weighted mean of the two cell centres
    assert boxes[0].tolist() == pytest.approx([centre_x - 4, 2.5 * STRIDE - 4, centre_x + 4, 2.5 * STRIDE + 4],
                                              abs=1e-4)
    assert points[0].tolist() == pytest.approx([centre_x, 2.5 * STRIDE], abs=1e-4)  # zero offsets: the same mean


def test_decode_nothing_above_the_threshold() -> None:
    boxes, scores, points = decode(torch.full((1, 4, 4), -5.0), torch.zeros(4, 4, 4), torch.zeros(2, 4, 4),
                                   threshold=0.3)
    assert boxes.shape == (0, 4) and scores.shape == (0,) and points.shape == (0, 2)


def test_nms_drops_the_overlapping_lower_score() -> None:
    boxes = torch.tensor([[0.0, 0.0, 10.0, 10.0], [1.0, 0.0, 11.0, 10.0], [20.0, 20.0, 30.0, 30.0]])
    keep = nms(boxes, torch.tensor([0.6, 0.9, 0.5]), iou=0.5)  # boxes 0 and 1 overlap by 9/11
    assert keep.tolist() == [1, 2]
