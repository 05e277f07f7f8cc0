"""The exception hierarchy of robocrane: one root, every error a subclass of it."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.result import IKResult

__all__ = [
    "RobocraneError",
    "InvalidInputError",
    "JointLimitError",
    "UnknownBackendError",
    "BackendUnavailableError",
    "IKFailedError",
    "ModelFileError",
    "NoContainerFoundError",
]


class RobocraneError(Exception):
    """Root of every error raised by robocrane."""


class InvalidInputError(RobocraneError, ValueError):
    """An argument has the wrong shape, a non-finite value or an impossible range."""


class JointLimitError(InvalidInputError):
    """A joint value lies outside its limits.

    Attributes:
        joint: Name of the first offending joint.
        value: Its value in SI units ([rad] or [m]).
        lower: Its lower limit in SI units.
        upper: Its upper limit in SI units.
    """

    def __init__(self, message: str, *, joint: str, value: float, lower: float, upper: float):
        super().__init__(message)
        self.joint = joint
        self.value = value
        self.lower = lower
        self.upper = upper


class UnknownBackendError(RobocraneError, LookupError):
    """An IK method name that is not registered."""


class BackendUnavailableError(RobocraneError, ImportError):
    """An optional dependency needed by a backend or feature is not installed."""


class ModelFileError(RobocraneError, ValueError):
    """A crane, site, camera or URDF file is missing, malformed or inconsistent."""


class NoContainerFoundError(RobocraneError):
    """The detector found no container in an image (``robocrane pick --image`` exits 1 with it)."""


class IKFailedError(RobocraneError):
    """Raised by ``Crane.ik(..., strict=True)`` when no solution is found.

    Attributes:
        result: The failed :class:`~robocrane.kinematics.result.IKResult`.
    """

    def __init__(self, result: IKResult):
        super().__init__(result.reason or "inverse kinematics failed")
        self.result = result
