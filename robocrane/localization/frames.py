"""Site and crane-base frames: where a crane stands on the site (its base pose).

The site frame is a fixed, right-handed, z-up frame of the construction site (for example a survey
grid). A crane standing on the site has its base frame (DH frame 0 of Table 2) at ``(x, y)`` in site
coordinates, rotated by ``heading`` about the vertical; both frames share the z axis direction and
its origin (heights are heights above the same datum). So::

    p_site = Rz(heading) @ p_crane + (x, y, 0)
    p_crane = Rz(heading)^T @ (p_site - (x, y, 0))
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_vector
from robocrane.errors import InvalidInputError

__all__ = ["BasePose"]


@dataclass(frozen=True)
class BasePose:
    """The pose of a crane's base frame in site coordinates.

    Attributes:
        x: Position of the crane's slew axis along site x [m].
        y: Position of the crane's slew axis along site y [m].
        heading: Rotation of the crane's x axis from site x, counter-clockwise about z [rad].

    >>> pose = BasePose(10.0, 5.0, math.pi / 2)
    >>> [round(float(v), 12) + 0.0 for v in pose.site_from_crane([1.0, 0.0, 2.0])]
    [10.0, 6.0, 2.0]
    """

    x: float
    y: float
    heading: float

    def __post_init__(self) -> None:
        for name in ("x", "y", "heading"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise InvalidInputError(f"BasePose.{name} must be a number, got {value!r}")
            if not math.isfinite(float(value)):
                raise InvalidInputError(f"BasePose.{name} must be finite, got {value!r}")
            object.__setattr__(self, name, float(value))

    def _rotation(self) -> FloatArray:
        c, s = math.cos(self.heading), math.sin(self.heading)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def crane2site(self) -> FloatArray:
        """The 4x4 homogeneous transform taking crane-base coordinates to site coordinates."""
        out = np.eye(4)
        out[:3, :3] = self._rotation()
        out[0, 3] = self.x
        out[1, 3] = self.y
        return out

    def site2crane(self) -> FloatArray:
        """The 4x4 homogeneous transform taking site coordinates to crane-base coordinates."""
        out = np.eye(4)
        rot_t = self._rotation().T
        out[:3, :3] = rot_t
        out[:3, 3] = -rot_t @ np.array([self.x, self.y, 0.0])
        return out

    def site_from_crane(self, points: Any) -> FloatArray:
        """Crane-base points to site coordinates: ``(..., 3) -> (..., 3)`` [m].

        Raises:
            InvalidInputError: If ``points`` does not end in 3 finite values.
        """
        arr = check_vector(points, 3, "points", hint="x, y, z in metres in the crane's base frame")
        out: FloatArray = arr @ self._rotation().T
        out[..., 0] += self.x
        out[..., 1] += self.y
        return out

    def crane_from_site(self, points: Any) -> FloatArray:
        """Site points to crane-base coordinates: ``(..., 3) -> (..., 3)`` [m].

        Raises:
            InvalidInputError: If ``points`` does not end in 3 finite values.
        """
        arr = check_vector(points, 3, "points", hint="x, y, z in metres in site coordinates")
        shifted = arr.copy()
        shifted[..., 0] -= self.x
        shifted[..., 1] -= self.y
        out: FloatArray = shifted @ self._rotation()
        return out
