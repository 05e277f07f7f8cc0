"""``show(crane, q)``: one configuration of the crane, with its rope and hook, on the ground."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from robocrane._checks import check_real
from robocrane.errors import InvalidInputError
from robocrane.viewer.recorder import offline_visualizer
from robocrane.viewer.scene import Camera, box, draw_crane, motion, pose, set_camera, view_from

__all__ = ["GROUND_COLOR", "frame_camera", "show"]

GROUND_COLOR = 0x8A9A7B


def show(crane: Any, q: Any, *, rope_length: float | None = 5.0, vis: Any = None,
         camera: Camera | None = None) -> Any:
    """Draw the crane in configuration ``q``, the rope and the hook ``rope_length`` under the boom tip.

    Args:
        crane: The crane (:func:`robocrane.copma510`, :meth:`robocrane.Crane.from_file`).
        q: Joint configuration ``(7,)`` [rad, m], within the crane's limits.
        rope_length: Boom tip to hook [m]; None draws no rope and no hook.
        vis: A meshcat visualizer to draw into (``meshcat.Visualizer()`` for a live server); by default a
            server-less one (:func:`~robocrane.viewer.recorder.offline_visualizer`).
        camera: Where the view starts; by default one that frames the crane (:func:`frame_camera`).

    Returns:
        The meshcat visualizer: ``vis.static_html()`` is the page, ``vis.render_static()`` shows it in a notebook.

    Raises:
        InvalidInputError: For a malformed ``q`` or a negative rope length;
            :class:`~robocrane.errors.JointLimitError` for a joint outside its limits.
    """
    q = crane.check_limits(crane.check_q(q))
    if q.ndim != 1:
        raise InvalidInputError(f"show draws one configuration: q must have shape (7,), got {q.shape}")
    rope = 0.0 if rope_length is None else check_real(rope_length, "rope_length")
    if not rope >= 0.0:
        raise InvalidInputError(f"rope_length must be >= 0 m, got {rope_length!r}")
    vis = offline_visualizer(f"robocrane view: {crane.name}") if vis is None else vis
    reach = crane.l3 + crane.extension_range[1]
    box(vis, "ground", (-reach, -reach, -0.1), (reach, reach, 0.0), GROUND_COLOR)
    draw_crane(vis, None)
    m = motion(crane, q, np.eye(4), rope, None)
    pose(vis, m)
    if rope_length is None:
        for name in ("rope", "hook"):
            vis["robocrane/rigging"][name].set_property("visible", False)
    points = np.vstack([m.poses[0, :, :3, 3], [[0.0, 0.0, 0.0]]])
    set_camera(vis, camera if camera is not None else frame_camera(points))
    return vis


def frame_camera(points: Any, fov_deg: float = 45.0, azimuth_deg: float = -55.0) -> Camera:
    """A camera that sees every point of ``points`` ``(N, 3)`` [m]: aimed at their bounding box's centre."""
    pts = np.asarray(points, dtype=float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 1.0)
    distance = 1.15 * radius / math.sin(math.radians(fov_deg) / 2)
    return view_from((lo + hi) / 2, distance, azimuth_deg=azimuth_deg, fov_deg=fov_deg)
