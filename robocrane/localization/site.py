"""A construction site: the crane's setup positions, each with its pick-up zone and camera (section 4.1).

The paper defines 8 setup positions around the building; the crane stands still at one of them and
serves the container pick-up zone next to it, where a fixed camera and a lidar localize the
containers. Everything here is in site coordinates (the cameras' world frame is the site frame), and
each setup's :class:`~robocrane.localization.frames.BasePose` converts to the crane's base frame.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, check_vector, is_real
from robocrane.errors import InvalidInputError
from robocrane.localization._validate import crane_or_none
from robocrane.localization.camera import Camera
from robocrane.localization.frames import BasePose

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["PickupZone", "SetupPosition", "Site"]


@dataclass(frozen=True)
class PickupZone:
    """A container pick-up zone: an axis-aligned rectangle in site coordinates at a ground height.

    Attributes:
        x_min: Lower x bound [m].
        x_max: Upper x bound [m].
        y_min: Lower y bound [m].
        y_max: Upper y bound [m].
        z: Height of the zone's ground [m] (containers stand on it).
    """

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    z: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x_min", "x_max", "y_min", "y_max", "z"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
                    or not math.isfinite(float(value)):
                raise InvalidInputError(f"PickupZone.{name} must be a finite number of metres, got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.x_min >= self.x_max or self.y_min >= self.y_max:
            raise InvalidInputError(
                f"PickupZone needs x_min < x_max and y_min < y_max, got x [{self.x_min}, {self.x_max}], "
                f"y [{self.y_min}, {self.y_max}]")

    @property
    def center(self) -> FloatArray:
        """The centre of the zone's ground rectangle (x, y, z) [m]."""
        return np.array([0.5 * (self.x_min + self.x_max), 0.5 * (self.y_min + self.y_max), self.z])

    def corners(self) -> FloatArray:
        """The four ground corners, counter-clockwise from (x_min, y_min), shape ``(4, 3)`` [m]."""
        return np.array([[self.x_min, self.y_min, self.z], [self.x_max, self.y_min, self.z],
                         [self.x_max, self.y_max, self.z], [self.x_min, self.y_max, self.z]])

    def contains(self, points_site: Any) -> np.ndarray:
        """``(..., 3) -> (...,)``: whether each point lies above (or on) the rectangle (z is not tested)."""
        pts = check_vector(points_site, 3, "points_site", hint="x, y, z in metres in site coordinates")
        inside: np.ndarray = (pts[..., 0] >= self.x_min) & (pts[..., 0] <= self.x_max) & \
            (pts[..., 1] >= self.y_min) & (pts[..., 1] <= self.y_max)
        return inside


@dataclass(frozen=True)
class SetupPosition:
    """One crane setup position: where the crane stands, the zone it serves and that zone's camera.

    Attributes:
        id: The setup number (1..8 in the paper).
        base: The crane's base pose in site coordinates.
        zone: The pick-up zone next to it.
        camera: The fixed camera watching the zone (its world frame is the site frame).
        name: Optional label.
    """

    id: int
    base: BasePose
    zone: PickupZone
    camera: Camera
    name: str = ""

    def __post_init__(self) -> None:
        if isinstance(self.id, bool) or not isinstance(self.id, (int, np.integer)):
            raise InvalidInputError(f"SetupPosition.id must be a whole number, got {self.id!r}")
        for attr, kind, hint in (("base", BasePose, "BasePose(x, y, heading)"),
                                 ("zone", PickupZone, "PickupZone(x_min, x_max, y_min, y_max, z)"),
                                 ("camera", Camera, "a Camera")):
            value = getattr(self, attr)
            if not isinstance(value, kind):
                raise InvalidInputError(f"SetupPosition.{attr} must be {hint}, got {value!r}")
        if not isinstance(self.name, str):
            raise InvalidInputError(f"SetupPosition.name must be a string, got {self.name!r}")

    def crane_from_site(self, points_site: Any) -> FloatArray:
        """Site points to this setup's crane-base coordinates, ``(..., 3) -> (..., 3)`` [m]."""
        return self.base.crane_from_site(points_site)

    def site_from_crane(self, points_crane: Any) -> FloatArray:
        """Crane-base points at this setup to site coordinates, ``(..., 3) -> (..., 3)`` [m]."""
        return self.base.site_from_crane(points_crane)


class Site:
    """A site with its setup positions and the crane that works there.

    Build one directly or with :meth:`Site.from_file`.

    Args:
        setups: The setup positions; ids must be unique.
        crane: The crane (the COPMA 510 model when None).
        name: Site name.
        container_mass: Mass [kg] of the container (module) lifted at the site, None when not given
            (the site file's ``[container] mass_kg``).
    """

    def __init__(self, setups: Any, crane: Crane | None = None, name: str = "site",
                 container_mass: float | None = None) -> None:
        if isinstance(setups, (str, bytes)) or not isinstance(setups, Iterable):
            raise InvalidInputError(f"setups must be a list of SetupPosition, got {setups!r}")
        setups = tuple(setups)
        if not setups:
            raise InvalidInputError("a site needs at least one setup position")
        for i, s in enumerate(setups):
            if not isinstance(s, SetupPosition):
                raise InvalidInputError(f"setups must be a list of SetupPosition, got {s!r} at index {i}")
        if not isinstance(name, str):
            raise InvalidInputError(f"site name must be a string, got {name!r}")
        if container_mass is not None and (not is_real(container_mass) or not math.isfinite(container_mass)
                                           or container_mass < 0):
            raise InvalidInputError(f"container_mass must be None or a finite non-negative number of kilograms, "
                                    f"got {container_mass!r}")
        crane = crane_or_none(crane)
        ids = [s.id for s in setups]
        if len(set(ids)) != len(ids):
            raise InvalidInputError(f"setup ids must be unique, got {ids}")
        if crane is None:
            from robocrane.kinematics.crane import copma510

            crane = copma510()
        self.setups: tuple[SetupPosition, ...] = setups
        self.crane = crane
        self.name = name
        self.container_mass: float | None = None if container_mass is None else float(container_mass)

    @classmethod
    def from_file(cls, path: str | Path) -> Site:
        """Load a site TOML file (layout in docs/localization.md and ``examples/site.toml``).

        Raises:
            ModelFileError: If the file is missing, not TOML, or an entry is malformed.
            InvalidInputError: If ``path`` is not a str or os.PathLike.
        """
        from robocrane.localization.files import read_site

        return read_site(path)

    def __repr__(self) -> str:
        return f"Site({self.name!r}, setups={list(self.ids)}, crane={self.crane.name!r})"

    @property
    def ids(self) -> tuple[int, ...]:
        """The setup ids, in file order."""
        return tuple(s.id for s in self.setups)

    def setup(self, setup_id: int) -> SetupPosition:
        """The setup position with id ``setup_id``.

        Raises:
            InvalidInputError: Naming the known ids.
        """
        if isinstance(setup_id, (bool, np.bool_)):
            raise InvalidInputError(f"setup_id must be a setup number, got {setup_id!r}")
        for s in self.setups:
            if s.id == setup_id:
                return s
        raise InvalidInputError(f"site {self.name!r} has no setup position {setup_id!r}; "
                                f"its setups are {', '.join(str(i) for i in self.ids)}")

    def reachable_setups(self, point_site: Any, crane: Crane | None = None) -> tuple[int, ...]:
        """Ids of the setup positions from which the crane's boom tip can reach ``point_site`` [m]."""
        crane = crane_or_none(crane) or self.crane
        point = check_vector(point_site, 3, "point_site", hint="x, y, z in metres in site coordinates")
        if point.ndim != 1:
            raise InvalidInputError(f"point_site must be one point, got shape {point.shape}")
        return tuple(s.id for s in self.setups if bool(crane.reachable(s.crane_from_site(point))))
