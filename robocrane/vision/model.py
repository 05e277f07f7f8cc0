"""The container detector's network: a compact CenterNet-style model in plain torch, trained from scratch.

One class (a container), so the model is a centre heatmap, four edge distances and a point per cell of
a stride-4 grid (``ContainerNet``). The backbone is five stages of 3x3 convolutions (strides 2 to 32),
the neck adds each coarser stage, upsampled, to the next finer one (a small feature pyramid) down to
stride 4, and the head predicts per cell:

- ``heat``: the logit of "a container's box centre is in this cell" (a Gaussian target, focal loss);
- ``dist``: the log of the distances from the cell centre to the box's left, top, right and bottom
  edges, in input pixels divided by ``DIST_UNIT`` (L1 loss at the cells near a centre);
- ``point``: the offset from the cell centre to the image of the container's own centre (its 3D centre,
  which the box centre is not: docs/localization.md item 4), in input pixels divided by ``DIST_UNIT``
  (L1 loss at the same cells). Equation 7 places a container from that point far better than from its
  box (docs/vision.md, "Locating a container").

:func:`decode` turns the two maps into boxes: heatmap peaks (3x3 local maxima above a threshold),
each box and point the heat-weighted mean of the ones its 3x3 neighbourhood predicts (sub-cell
precision), then non-maximum suppression. Why not torchvision's detectors: PyPI's torchvision does not load
beside the project's torch 2.13.0 CPU build ("operator torchvision::nms does not exist", docs/vision.md).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

__all__ = ["DIST_UNIT", "STRIDE", "ContainerNet", "decode", "nms"]

#: Output stride of the maps [input px per cell].
STRIDE = 4
#: Scale of the predicted distances [input px]: ``distance = DIST_UNIT * exp(dist)``.
DIST_UNIT = 16.0


def _conv(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class ContainerNet(nn.Module):
    """Image ``(B, 3, H, W)`` (H, W multiples of 32, values in [-0.5, 0.5]) to ``heat (B, 1, H/4, W/4)``,
    ``dist (B, 4, H/4, W/4)`` and ``point (B, 2, H/4, W/4)``."""

    def __init__(self, width: int = 32) -> None:
        super().__init__()
        w = width
        self.s2 = _conv(3, w // 2, 2)
        self.s4 = nn.Sequential(_conv(w // 2, w, 2), _conv(w, w))
        self.s8 = nn.Sequential(_conv(w, 2 * w, 2), _conv(2 * w, 2 * w))
        self.s16 = nn.Sequential(_conv(2 * w, 3 * w, 2), _conv(3 * w, 3 * w))
        self.s32 = nn.Sequential(_conv(3 * w, 4 * w, 2), _conv(4 * w, 4 * w))
        self.lat32 = nn.Conv2d(4 * w, 2 * w, 1)
        self.lat16 = nn.Conv2d(3 * w, 2 * w, 1)
        self.lat8 = nn.Conv2d(2 * w, 2 * w, 1)
        self.lat4 = nn.Conv2d(w, w, 1)
        self.smooth16 = _conv(2 * w, 2 * w)
        self.smooth8 = _conv(2 * w, 2 * w)
        self.down8 = nn.Conv2d(2 * w, w, 1)
        self.smooth4 = _conv(w, w)
        self.head = _conv(w, w)
        self.heat = nn.Conv2d(w, 1, 1)
        self.dist = nn.Conv2d(w, 4, 1)
        self.point = nn.Conv2d(w, 2, 1)
        with torch.no_grad():  # sigmoid(-4.6) = 0.01: the focal loss starts from "nothing here"
            self.heat.bias.fill_(-4.6)  # type: ignore[union-attr]
            self.dist.bias.fill_(1.5)  # type: ignore[union-attr]

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """The heat logits, the log distances and the point offsets."""
        c4 = self.s4(self.s2(x))
        c8 = self.s8(c4)
        c16 = self.s16(c8)
        c32 = self.s32(c16)
        p16 = self.smooth16(self.lat16(c16) + F.interpolate(self.lat32(c32), size=c16.shape[-2:], mode="nearest"))
        p8 = self.smooth8(self.lat8(c8) + F.interpolate(p16, size=c8.shape[-2:], mode="nearest"))
        p4 = self.smooth4(self.lat4(c4) + F.interpolate(self.down8(p8), size=c4.shape[-2:], mode="nearest"))
        h = self.head(p4)
        return self.heat(h), self.dist(h), self.point(h)


def nms(boxes: torch.Tensor, scores: torch.Tensor, iou: float) -> torch.Tensor:
    """Indices of the boxes kept by greedy non-maximum suppression, best first (boxes ``(n, 4)`` x1 y1 x2 y2)."""
    order = torch.argsort(scores, descending=True)
    keep: list[int] = []
    area = (boxes[:, 2] - boxes[:, 0]).clamp(min=0) * (boxes[:, 3] - boxes[:, 1]).clamp(min=0)
    suppressed = torch.zeros(len(boxes), dtype=torch.bool)
    for i in order.tolist():
        if suppressed[i]:
            continue
        keep.append(i)
        lt = torch.maximum(boxes[i, :2], boxes[:, :2])
        rb = torch.minimum(boxes[i, 2:], boxes[:, 2:])
        inter = (rb - lt).clamp(min=0).prod(dim=1)
        overlap = inter / (area[i] + area - inter + 1e-9)
        suppressed |= overlap > iou
    return torch.tensor(keep, dtype=torch.long)


def decode(heat: torch.Tensor, dist: torch.Tensor, point: torch.Tensor, threshold: float, max_boxes: int = 20,
           nms_iou: float = 0.6, radius: int = 1) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Boxes ``(k, 4)`` [input px], scores ``(k,)`` and points ``(k, 2)`` [input px] of one image's maps
    ``heat (1, h, w)``, ``dist (4, h, w)``, ``point (2, h, w)``.

    Args:
        heat: Heat logits of one image.
        dist: Log distances of one image.
        point: Point offsets of one image.
        threshold: Smallest peak score kept.
        max_boxes: Most peaks considered.
        nms_iou: Boxes overlapping a better one by more than this IoU are dropped.
        radius: A box (a point) is the heat-weighted mean of the boxes (points) of the ``(2 radius + 1)^2``
            cells around its peak.
    """
    score = torch.sigmoid(heat[0])
    h, w = score.shape
    peaks = (score == F.max_pool2d(score[None, None], 3, 1, 1)[0, 0]) & (score >= threshold)
    ys, xs = torch.nonzero(peaks, as_tuple=True)
    if len(ys) == 0:
        return torch.zeros((0, 4)), torch.zeros(0), torch.zeros((0, 2))
    order = torch.argsort(score[ys, xs], descending=True)[:max_boxes]
    ys, xs = ys[order], xs[order]
    gy, gx = torch.meshgrid(torch.arange(h, dtype=torch.float32), torch.arange(w, dtype=torch.float32), indexing="ij")
    cx, cy = (gx + 0.5) * STRIDE, (gy + 0.5) * STRIDE
    d = DIST_UNIT * torch.exp(dist.clamp(max=8.0))
    cell_boxes = torch.stack([cx - d[0], cy - d[1], cx + d[2], cy + d[3]])  # (4, h, w)
    cell_points = torch.stack([cx + DIST_UNIT * point[0], cy + DIST_UNIT * point[1]])  # (2, h, w)
    boxes, scores, points = [], [], []
    for y, x in zip(ys.tolist(), xs.tolist(), strict=True):
        y0, y1, x0, x1 = max(y - radius, 0), min(y + radius + 1, h), max(x - radius, 0), min(x + radius + 1, w)
        weight = score[y0:y1, x0:x1]
        boxes.append((cell_boxes[:, y0:y1, x0:x1] * weight).sum(dim=(1, 2)) / weight.sum())
        points.append((cell_points[:, y0:y1, x0:x1] * weight).sum(dim=(1, 2)) / weight.sum())
        scores.append(score[y, x])
    box_t, score_t, point_t = torch.stack(boxes), torch.stack(scores), torch.stack(points)
    keep = nms(box_t, score_t, nms_iou)
    return box_t[keep], score_t[keep], point_t[keep]
