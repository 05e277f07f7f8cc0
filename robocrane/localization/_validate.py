"""Argument checks of the localization layer: every bad argument is one :class:`InvalidInputError`."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, check_rotation, holds_bool, holds_text
from robocrane.errors import InvalidInputError

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane


def real_matrix(value: Any, what: str, expected: str) -> FloatArray:
    """``value`` as a float64 array, or :class:`InvalidInputError` for text, ragged or complex input.

    Args:
        value: Array-like input.
        what: Its name in the message ("camera R").
        expected: What it should be ("a 3x3 rotation matrix").
    """
    if holds_text(value):
        raise InvalidInputError(f"{what} must be {expected} of numbers, got text {value!r}")
    try:
        raw = np.asarray(value)
        if raw.dtype.kind != "c":
            return raw.astype(np.float64)
    except (TypeError, ValueError) as exc:  # ragged rows, None and other objects
        raise InvalidInputError(f"{what} must be {expected} of numbers, got {value!r}") from exc
    raise InvalidInputError(f"{what} must be {expected} of real numbers, got complex {value!r}")


def rotation_matrix(value: Any, what: str) -> FloatArray:
    """``value`` as a 3x3 rotation matrix; text, ragged rows and non-rotations are InvalidInputError."""
    return check_rotation(real_matrix(value, what, "a 3x3 rotation matrix"), what)


def crane_or_none(crane: Any, what: str = "crane") -> Crane | None:
    """``crane`` when it is a :class:`~robocrane.kinematics.crane.Crane` or None, else InvalidInputError."""
    from robocrane.kinematics.crane import Crane

    if crane is None or isinstance(crane, Crane):
        return crane
    hint = " (a crane name: use robocrane.copma510() or Crane.from_file(path))" if isinstance(crane, str) else ""
    raise InvalidInputError(f"{what} must be a robocrane.Crane or None, got {crane!r}{hint}")


def unit_vector(vector: FloatArray) -> FloatArray | None:
    """``vector / |vector|`` without overflow or underflow of the norm; None for the zero vector."""
    with np.errstate(over="ignore", under="ignore"):  # out of range: rescaled below
        norm = float(np.linalg.norm(vector))
    if 1e-150 < norm < 1e150:
        out: FloatArray = vector / norm
        return out
    scale = float(np.max(np.abs(vector)))
    if scale == 0.0:
        return None
    scaled = vector / scale
    out = scaled / float(np.linalg.norm(scaled))
    return out


def pixel_pair(value: Any) -> tuple[Any, ...] | None:
    """``tuple(value)`` for a list, tuple or 1-d array (not a string); None otherwise."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple, np.ndarray)):
        return None
    if isinstance(value, np.ndarray) and value.ndim != 1:
        return None
    return tuple(value)


def distances(value: Any, shape: tuple[int, ...], what: str) -> FloatArray:
    """``value`` as finite float64 of ``shape`` [m], or :class:`InvalidInputError`."""
    if holds_text(value) or holds_bool(value):
        raise InvalidInputError(f"{what} must be a number of metres, got {value!r}")
    try:
        arr = np.asarray(value, dtype=np.float64)
        out = np.broadcast_to(arr, shape)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what} must be a number of metres or an array matching {shape} pixels, "
                                f"got {value!r}") from exc
    if not np.all(np.isfinite(out)):
        raise InvalidInputError(f"{what} must be finite [m], got {value!r}")
    return out
