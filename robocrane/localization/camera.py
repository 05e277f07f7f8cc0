"""The pinhole camera of equation 7: projection, and back-projection onto a known height.

Equation 7 of the paper, ``s [u, v, 1]^T = P_in P_ex [X, Y, Z, 1]^T``, is the pinhole model with
``P_in = K`` (3x3 intrinsics) and ``P_ex = [R | t]`` (3x4 world-to-camera extrinsics), so that a world
point ``x_world`` has camera coordinates ``x_cam = R x_world + t`` and the scale factor ``s`` is its
depth ``z_cam``. The camera frame is the usual computer-vision one: x to the right of the image, y
down, z along the optical axis. Pixel ``(u, v)`` has u to the right and v down (see docs/localization.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_vector, holds_bool, holds_text
from robocrane.errors import InvalidInputError
from robocrane.localization._validate import (
    distances,
    pixel_pair,
    real_matrix,
    rotation_matrix,
    unit_vector,
)

__all__ = ["Camera", "bbox_center", "intrinsic_matrix", "look_at_rotation"]

#: A pixel ray whose world direction has |d_z| / |d| below this is treated as parallel to the plane.
PARALLEL_TOL = 1e-12
#: A plane whose height is within this times max(|t|, 1 m) of the camera centre passes through the centre.
CENTRE_TOL = 1e-14


def intrinsic_matrix(fx: float, fy: float, cx: float, cy: float, skew: float = 0.0) -> FloatArray:
    """The intrinsic matrix ``K = [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]`` [px].

    Raises:
        InvalidInputError: If a value is not finite or a focal length is not positive.
    """
    if any(isinstance(v, (bool, np.bool_)) for v in (fx, fy, cx, cy, skew)):
        raise InvalidInputError(f"intrinsics (fx, fy, cx, cy, skew) must be numbers of pixels, not booleans, got "
                                f"{(fx, fy, cx, cy, skew)!r}")
    values = check_vector([fx, fy, cx, cy, skew], 5, "intrinsics (fx, fy, cx, cy, skew)")
    if values[0] <= 0 or values[1] <= 0:
        raise InvalidInputError(f"focal lengths fx and fy must be positive pixels, got fx={fx}, fy={fy}")
    return np.array([[values[0], values[4], values[2]], [0.0, values[1], values[3]], [0.0, 0.0, 1.0]])


def _check_intrinsics(value: Any) -> FloatArray:
    arr = real_matrix(value, "K", "a 3x3 intrinsic matrix")
    if arr.shape != (3, 3) or not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"K must be a finite 3x3 intrinsic matrix, got shape {arr.shape}")
    if arr[1, 0] != 0 or arr[2, 0] != 0 or arr[2, 1] != 0 or arr[2, 2] != 1:
        raise InvalidInputError(f"K must be [[fx, skew, cx], [0, fy, cy], [0, 0, 1]], got {arr.tolist()}")
    return intrinsic_matrix(arr[0, 0], arr[1, 1], arr[0, 2], arr[1, 2], arr[0, 1])


def look_at_rotation(position: Any, target: Any, up: Any = (0.0, 0.0, 1.0)) -> FloatArray:
    """The camera-to-world rotation of a camera at ``position`` looking at ``target`` (world, [m]).

    The optical axis z_cam points at the target, x_cam is horizontal-ish (``z_cam x up``) and y_cam
    points down the image (``z_cam x x_cam``), so world "up" appears at the top of the image.

    Raises:
        InvalidInputError: If the target is the position, or the view direction is parallel to ``up``
            (a camera looking straight down needs another ``up``, for example the site's y axis).
    """
    origin = check_vector(position, 3, "camera position", hint="x, y, z in metres")
    with np.errstate(over="ignore"):  # an overflow is reported below
        forward = check_vector(target, 3, "look_at", hint="x, y, z in metres") - origin
    up_vec = check_vector(up, 3, "up", hint="a direction (x, y, z)")
    if origin.ndim != 1 or forward.ndim != 1 or up_vec.ndim != 1:
        raise InvalidInputError("position, look_at and up must each be one 3-vector")
    if not np.all(np.isfinite(forward)):
        raise InvalidInputError(
            f"the view direction look_at - position overflows (look_at {np.asarray(target, dtype=float).tolist()}, "
            f"position {origin.tolist()}): it is not finite in float64; bring both points closer to the origin")
    z_cam = unit_vector(forward)
    if z_cam is None:
        raise InvalidInputError(f"look_at equals the camera position {origin.tolist()}; the view direction is "
                                "undefined")
    with np.errstate(over="ignore", under="ignore"):  # out of range: rescaled below
        up_norm = float(np.linalg.norm(up_vec))
    if not 1e-150 < up_norm < 1e150:  # rescaled so that the cross product neither overflows nor underflows
        up_unit = unit_vector(up_vec)
        up_vec, up_norm = (up_vec, 0.0) if up_unit is None else (up_unit, 1.0)
    x_cam = np.cross(z_cam, up_vec)
    x_norm = float(np.linalg.norm(x_cam))
    if x_norm <= 1e-9 * max(up_norm, 1e-300):
        raise InvalidInputError(
            f"the view direction {np.round(z_cam, 6).tolist()} is parallel to up = {up_vec.tolist()}; "
            "pass another up vector, e.g. up = [0, 1, 0] for a camera looking straight down")
    x_cam /= x_norm
    y_cam = np.cross(z_cam, x_cam)
    return np.column_stack([x_cam, y_cam, z_cam])


def bbox_center(x1: Any, y1: Any, x2: Any, y2: Any) -> FloatArray:
    """The centre ``(u, v)`` [px] of a bounding box with corners ``(x1, y1)`` and ``(x2, y2)``.

    Scalars give shape ``(2,)``; arrays broadcast to ``(..., 2)``.

    Raises:
        InvalidInputError: On a non-finite value or a box with ``x2 < x1`` or ``y2 < y1``.
    """
    corners = (x1, y1, x2, y2)
    if holds_text(corners) or holds_bool(corners):
        raise InvalidInputError(f"bounding box corners must be numbers of pixels, got {corners!r}")
    try:
        box = np.stack(np.broadcast_arrays(*(np.asarray(c, dtype=np.float64) for c in (x1, y1, x2, y2))), axis=-1)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"bounding box corners must be numbers, got {(x1, y1, x2, y2)!r}") from exc
    box = check_vector(box, 4, "bbox", hint="x1, y1, x2, y2 in pixels")
    if np.any(box[..., 2] < box[..., 0]) or np.any(box[..., 3] < box[..., 1]):
        raise InvalidInputError(
            f"bounding box must have x1 <= x2 and y1 <= y2 (top-left then bottom-right corner), got {box.tolist()}")
    out: FloatArray = 0.5 * (box[..., :2] + box[..., 2:])
    return out


@dataclass(frozen=True, eq=False)
class Camera:
    """A pinhole camera: ``s [u, v, 1]^T = K [R | t] [x_world, 1]^T`` (equation 7).

    Attributes:
        K: 3x3 intrinsic matrix ``[[fx, skew, cx], [0, fy, cy], [0, 0, 1]]`` [px] (``P_in``).
        R: 3x3 world-to-camera rotation (the left block of ``P_ex``).
        t: World-to-camera translation [m], ``x_cam = R x_world + t`` (the right column of ``P_ex``).
        image_size: ``(width, height)`` [px] when known; pixels outside ``[0, width] x [0, height]``
            are then rejected by the back-projections.
    """

    K: FloatArray
    R: FloatArray
    t: FloatArray
    image_size: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        fields = {"K": _check_intrinsics(self.K), "R": rotation_matrix(self.R, "camera R").copy()}
        t = check_vector(self.t, 3, "camera t", hint="the world-to-camera translation in metres")
        if t.ndim != 1:
            raise InvalidInputError(f"camera t must be one 3-vector, got shape {t.shape}")
        fields["t"] = t.copy()
        for name, value in fields.items():
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if self.image_size is not None:
            size = pixel_pair(self.image_size)
            if size is None or len(size) != 2 or not all(
                    isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n > 0 for n in size):
                raise InvalidInputError("image_size must be (width, height) in positive whole pixels, got "
                                        f"{self.image_size!r}")
            object.__setattr__(self, "image_size", (int(size[0]), int(size[1])))

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_pose(cls, K: Any, position: Any, *, rotation: Any = None, look_at: Any = None,
                  up: Any = (0.0, 0.0, 1.0), image_size: tuple[int, int] | None = None) -> Camera:
        """A camera from its pose in the world: its centre and either its orientation or a point it looks at.

        Args:
            K: 3x3 intrinsic matrix (see :func:`intrinsic_matrix`).
            position: Camera centre in world coordinates [m].
            rotation: Camera-to-world rotation (columns: the camera's x, y, z axes in the world).
            look_at: A world point [m] on the optical axis (instead of ``rotation``).
            up: World direction that appears upward in the image (with ``look_at``).
            image_size: ``(width, height)`` [px], optional.

        Raises:
            InvalidInputError: Unless exactly one of ``rotation`` and ``look_at`` is given, or on bad values.
        """
        if (rotation is None) == (look_at is None):
            raise InvalidInputError("give exactly one of rotation (camera-to-world) and look_at (a world point)")
        centre = check_vector(position, 3, "camera position", hint="x, y, z in metres")
        if centre.ndim != 1:
            raise InvalidInputError(f"camera position must be one 3-vector, got shape {centre.shape}")
        if rotation is not None:
            camera2world = rotation_matrix(rotation, "camera rotation (camera-to-world)")
        else:
            camera2world = look_at_rotation(centre, look_at, up)
        R = camera2world.T
        return cls(K, R, -R @ centre, image_size)

    @classmethod
    def from_file(cls, path: str | Path) -> Camera:
        """Load a camera from a TOML file (layout in docs/localization.md and ``examples/site.toml``).

        Raises:
            ModelFileError: If the file is missing, not TOML, or its camera is malformed.
            InvalidInputError: If ``path`` is not a str or os.PathLike.
        """
        from robocrane.localization.files import read_camera

        return read_camera(path)

    # -- geometry ----------------------------------------------------------------------------
    @property
    def position(self) -> FloatArray:
        """The camera centre in world coordinates [m], ``-R^T t``."""
        out: FloatArray = -self.R.T @ self.t
        return out

    def camera2world(self) -> FloatArray:
        """The 4x4 transform from camera to world coordinates."""
        out = np.eye(4)
        out[:3, :3] = self.R.T
        out[:3, 3] = self.position
        return out

    def projection_matrix(self) -> FloatArray:
        """``P_in P_ex = K [R | t]``, the 3x4 matrix of equation 7."""
        out: FloatArray = self.K @ np.column_stack([self.R, self.t])
        return out

    def project(self, points_world: Any) -> FloatArray:
        """World points to pixels by equation 7: ``(..., 3) -> (..., 2)`` [px].

        Pixels outside the image are returned as they are (see :meth:`in_image`).

        Raises:
            InvalidInputError: If a point is on or behind the camera's image plane (depth <= 0).
        """
        pts = check_vector(points_world, 3, "points_world", hint="x, y, z in metres")
        cam = pts @ self.R.T + self.t
        depth = cam[..., 2]
        if np.any(depth <= 0.0):
            i = _first(depth <= 0.0)
            raise InvalidInputError(
                f"point {pts[i].tolist()} is behind the camera (depth {float(depth[i]):.6g} m along the optical "
                "axis); it has no image")
        x, y = cam[..., 0] / depth, cam[..., 1] / depth
        K = self.K
        return np.stack([K[0, 0] * x + K[0, 1] * y + K[0, 2], K[1, 1] * y + K[1, 2]], axis=-1)

    def in_image(self, uv: Any) -> np.ndarray:
        """``(..., 2) -> (...,)`` booleans: inside ``[0, width] x [0, height]`` (all True without image_size)."""
        pix = check_vector(uv, 2, "uv", hint="u, v in pixels")
        if self.image_size is None:
            return np.ones(pix.shape[:-1], dtype=bool)
        width, height = self.image_size
        inside: np.ndarray = (pix[..., 0] >= 0) & (pix[..., 0] <= width) & (pix[..., 1] >= 0) & (pix[..., 1] <= height)
        return inside

    def ray_directions(self, uv: Any) -> FloatArray:
        """World directions of the pixel rays, scaled so one unit moves one metre of depth: ``(..., 2) -> (..., 3)``.

        ``position + s * ray`` is the world point of depth ``s`` (equation 7's scale factor).

        Raises:
            InvalidInputError: On non-finite pixels, or pixels outside the image when its size is known.
        """
        pix = check_vector(uv, 2, "uv", hint="u, v in pixels")
        inside = self.in_image(pix)
        if not np.all(inside):
            bad = pix[_first(~inside)]
            width, height = self.image_size or (0, 0)
            raise InvalidInputError(
                f"pixel {bad.tolist()} is outside the {width}x{height} image (u in [0, {width}], v in [0, {height}])")
        K = self.K
        y = (pix[..., 1] - K[1, 2]) / K[1, 1]
        x = (pix[..., 0] - K[0, 2] - K[0, 1] * y) / K[0, 0]
        rays_cam = np.stack([x, y, np.ones_like(x)], axis=-1)
        out: FloatArray = rays_cam @ self.R  # R^T applied to row vectors
        return out

    def back_project(self, uv: Any, z_world: Any) -> FloatArray:
        """Pixels to the world points where their rays meet the plane ``z = z_world`` [m].

        This solves equation 7 for X, Y and s with Z known (the lidar height of section 4.1).

        Args:
            uv: Pixel coordinates ``(..., 2)`` [px].
            z_world: Height of the plane [m], a scalar or broadcastable to ``uv.shape[:-1]``.

        Returns:
            ``(..., 3)`` world points [m].

        Raises:
            InvalidInputError: On a pixel outside the image, a ray parallel to the plane, or a plane
                crossed behind the camera.
        """
        pix = check_vector(uv, 2, "uv", hint="u, v in pixels")
        rays = self.ray_directions(pix)
        height = distances(z_world, rays.shape[:-1], "z_world")
        centre = self.position
        dz = rays[..., 2]
        # The camera centre's height is known to the rounding of -R^T t: a plane closer than that passes through it.
        through_centre = np.abs(height - centre[2]) <= CENTRE_TOL * max(float(np.abs(self.t).max()), 1.0)
        parallel = np.abs(dz) <= PARALLEL_TOL * np.linalg.norm(rays, axis=-1)
        if np.any(parallel):
            i = _first(parallel)
            fate = ("lies in it (the plane passes through the camera centre): no single point" if through_centre[i]
                    else "never meets it")
            raise InvalidInputError(
                f"the ray of pixel {pix[i].tolist()} is parallel to the plane z = {float(height[i]):.6g} m; {fate}")
        if np.any(through_centre):
            i = _first(through_centre)
            raise InvalidInputError(
                f"the plane z = {float(height[i]):.6g} m passes through the camera centre (camera at z = "
                f"{centre[2]:.6g} m): every pixel's ray meets it at the camera itself (depth 0), which has no image; "
                "check the height and the camera pose")
        depth = (height - centre[2]) / dz
        if np.any(depth <= 0.0):
            i = _first(depth <= 0.0)
            raise InvalidInputError(
                f"the ray of pixel {pix[i].tolist()} meets the plane z = {float(height[i]):.6g} m behind the "
                f"camera (camera at z = {centre[2]:.6g} m); check the height and the camera pose")
        out: FloatArray = centre + depth[..., None] * rays
        out[..., 2] = height  # exactly on the plane, not rounded through the ray
        return out

    def back_project_depth(self, uv: Any, depth: Any, *, kind: str = "z") -> FloatArray:
        """Pixels to world points at a known distance along their rays: ``(..., 2) -> (..., 3)`` [m].

        Args:
            uv: Pixel coordinates ``(..., 2)`` [px].
            depth: Distance [m], scalar or broadcastable; ``kind="z"``: along the optical axis (equation
                7's ``s``, what depth cameras report); ``kind="range"``: along the ray (a range finder).
            kind: "z" or "range".

        Raises:
            InvalidInputError: On a pixel outside the image, a non-positive depth or an unknown kind.
        """
        if kind not in ("z", "range"):
            raise InvalidInputError(f"kind must be 'z' (optical-axis depth) or 'range' (along the ray), got {kind!r}")
        rays = self.ray_directions(uv)
        dist = distances(depth, rays.shape[:-1], "depth")
        if np.any(dist <= 0.0):
            raise InvalidInputError(f"depth must be positive (in front of the camera) [m], got {depth!r}")
        if kind == "range":
            dist = dist / np.linalg.norm(rays, axis=-1)
        out: FloatArray = self.position + dist[..., None] * rays
        return out

    def __repr__(self) -> str:
        K = self.K
        pos = ", ".join(f"{v:.3f}" for v in self.position)
        size = f", image_size={self.image_size}" if self.image_size else ""
        return (f"Camera(fx={K[0, 0]:g}, fy={K[1, 1]:g}, cx={K[0, 2]:g}, cy={K[1, 2]:g}, skew={K[0, 1]:g}, "
                f"position=({pos}) m{size})")



def _first(mask: np.ndarray) -> tuple[int, ...]:
    """Index of the first True entry of a boolean array (``()`` for a 0-d array)."""
    if mask.ndim == 0:
        return ()
    return tuple(int(i) for i in np.argwhere(mask)[0])
