"""A container's place on the ground from its bounding box: the pose whose projected box fits the detection.

Equation 7 with one pixel and a known height gives a point (docs/localization.md), but the box centre
is not the image of the container's centre: back-projected at mid-height it misses it by 0.27-0.36 m
(median, up to 0.49 m; ``tests/localization/test_bbox_bias.py``). A container of known size standing
on a known ground has three unknowns, x, y and yaw, and its box gives four numbers, so
:func:`locate_container` solves for the pose whose box (the 8 corners projected by the same
:class:`~robocrane.localization.Camera`, clipped to the image as the detector's boxes are) best fits
the detected one, by least squares from several yaws, starting at the back-projected box centre.

The box alone leaves the pose ill-conditioned: a shift of its edges by a pixel or two is as well
explained by another yaw at another place (measured with exact boxes plus 2 px of noise: 92 % of the
containers within 0.3 m, the yaw wrong by up to 87 deg). The detector therefore also gives the image
of the container's own centre (``center_px``): with it the fit adds that point's two residuals, weighted
``POINT_WEIGHT``, and the centre follows the point, equation 7 at mid-height (docs/vision.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from robocrane._checks import FloatArray, check_vector
from robocrane.errors import InvalidInputError
from robocrane.localization import Camera, PickupZone, bbox_center
from robocrane.vision.scene import CONTAINER_SIZE

__all__ = ["Located", "locate_container"]

#: Yaws the fit starts from [rad] (a box is the same under yaw + pi).
START_YAWS = tuple(np.linspace(0.0, math.pi, 8, endpoint=False))
#: Cost of a centre outside the zone, as a fraction of the box size per metre.
ZONE_WEIGHT = 0.05
#: Weight of the centre point's residuals against the box edges' (docs/vision.md).
POINT_WEIGHT = 1.0


@dataclass(frozen=True)
class Located:
    """A container placed from its box.

    Attributes:
        center: The container's centre (x, y, ground + height / 2) [m, site frame].
        yaw: Its yaw in [0, pi) [rad].
        residual: The largest difference between the fitted box and the detected one [px].
        naive: The box centre back-projected at mid-height (equation 7 alone) [m], for comparison.
    """

    center: FloatArray
    yaw: float
    residual: float
    naive: FloatArray


def _box_of(camera: Camera, x: float, y: float, yaw: float, z: float, size: FloatArray) -> FloatArray:
    half = size / 2
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[sx * half[0], sy * half[1], sz * half[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners = np.column_stack([x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1],
                               z + local[:, 2]])
    cam = corners @ camera.R.T + camera.t
    depth = np.maximum(cam[:, 2], 1e-6)
    K = camera.K
    u = K[0, 0] * cam[:, 0] / depth + K[0, 1] * cam[:, 1] / depth + K[0, 2]
    v = K[1, 1] * cam[:, 1] / depth + K[1, 2]
    box = np.array([u.min(), v.min(), u.max(), v.max()])
    if camera.image_size is not None:
        width, height = camera.image_size
        box = np.clip(box, 0.0, [width, height, width, height])
    return box


def locate_container(camera: Camera, bbox: Any, ground_z: float, size: Any = CONTAINER_SIZE,
                     zone: PickupZone | None = None, center_px: Any = None, point_weight: float = POINT_WEIGHT
                     ) -> Located:
    """The pose of a container of ``size`` standing at ``ground_z`` whose box in ``camera`` best fits ``bbox``.

    Args:
        camera: The camera that took the picture.
        bbox: The detected box ``(x1, y1, x2, y2)`` [px].
        ground_z: Height of the ground the container stands on [m, site frame].
        size: Container length, width, height [m].
        zone: The pick-up zone the container's centre lies in, when known: a centre outside it costs
            ``ZONE_WEIGHT`` of the box size per metre. It settles boxes cut by the image border, whose
            remaining edges leave the pose undetermined.
        center_px: The image ``(u, v)`` [px] of the container's centre, when known (the detector's
            :attr:`~robocrane.vision.detector.Detection.center_px`): the fit also matches it.
        point_weight: Weight of ``center_px``'s residuals against the box edges'.

    Raises:
        InvalidInputError: On a malformed box or size, or a box centre the camera cannot back-project.
    """
    box = check_vector(bbox, 4, "bbox", hint="x1, y1, x2, y2 in pixels")
    dims = check_vector(size, 3, "container size", hint="length, width, height in metres")
    if box.ndim != 1 or dims.ndim != 1 or np.any(dims <= 0):
        raise InvalidInputError(f"locate_container takes one box and one positive size, got {bbox!r}, {size!r}")
    z = float(ground_z) + dims[2] / 2
    point = None if center_px is None else check_vector(center_px, 2, "center_px", hint="u, v in pixels")
    if point is not None and point.ndim != 1:
        raise InvalidInputError(f"center_px is one pixel (u, v), got {center_px!r}")
    naive = camera.back_project(bbox_center(*box), z)
    start = naive if point is None else camera.back_project(point, z)
    scale = max(float(box[2] - box[0]), float(box[3] - box[1]), 1.0)

    def residual(p: FloatArray) -> FloatArray:
        parts = [(_box_of(camera, p[0], p[1], p[2], z, dims) - box) / scale]
        if point is not None:
            parts.append(point_weight * (camera.project(np.array([p[0], p[1], z])) - point) / scale)
        if zone is not None:
            outside = np.array([zone.x_min - p[0], p[0] - zone.x_max, zone.y_min - p[1], p[1] - zone.y_max])
            parts.append(ZONE_WEIGHT * np.maximum(outside, 0.0))
        return np.concatenate(parts)

    best = None
    for yaw in START_YAWS:
        fit = least_squares(residual, np.array([start[0], start[1], yaw]), x_scale=np.array([1.0, 1.0, 0.3]),
                            diff_step=1e-4, max_nfev=200)
        if best is None or fit.cost < best.cost:
            best = fit
    assert best is not None  # START_YAWS is not empty
    x, y, yaw = best.x
    worst = float(np.max(np.abs(residual(best.x)[:4]))) * scale
    return Located(center=np.array([x, y, z]), yaw=float(yaw % math.pi), residual=worst, naive=naive)
