"""Input validators shared by every layer: cast to float64, check shape and finiteness once."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from robocrane.errors import InvalidInputError

FloatArray = npt.NDArray[np.float64]


def check_vector(value: Any, size: int, what: str, *, hint: str = "") -> FloatArray:
    """Return ``value`` as a float64 array of shape ``(..., size)`` with finite entries.

    Args:
        value: Array-like input.
        size: Required length of the last axis.
        what: Name used in error messages ("q", "target").
        hint: Extra sentence appended to shape errors (for example the joint names).

    Raises:
        InvalidInputError: On a non-numeric input, a wrong last axis or a NaN/inf entry.
    """
    if _holds_text(value):
        raise InvalidInputError(f"{what} must be numeric, got text {value!r}")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what} must be numeric, got {value!r}") from exc
    if arr.ndim == 0 or arr.shape[-1] != size:
        got = "a scalar" if arr.ndim == 0 else f"{arr.shape[-1]} values"
        extra = f": {hint}" if hint else ""
        raise InvalidInputError(f"{what} has {got} but {size} are expected{extra}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InvalidInputError(
            f"{what} contains a non-finite value ({arr[tuple(bad)]}) at index {tuple(int(i) for i in bad)}"
        )
    return arr


def _holds_text(value: Any) -> bool:
    """True for strings, bytes and nested lists or arrays holding them (numpy would parse "1.5" silently)."""
    if isinstance(value, (str, bytes)):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "USO" and any(isinstance(v, (str, bytes)) for v in value.ravel().tolist())
    if isinstance(value, (list, tuple)):
        return any(_holds_text(v) for v in value)
    return False


def check_transform(value: Any, what: str, *, tol: float = 1e-9) -> FloatArray:
    """Return ``value`` as a 4x4 rigid homogeneous transform, or raise.

    Raises:
        InvalidInputError: If the matrix is not 4x4, not finite, or its rotation block is not a rotation.
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what} must be a numeric 4x4 matrix, got {value!r}") from exc
    if arr.shape != (4, 4):
        raise InvalidInputError(f"{what} must be a 4x4 homogeneous transform, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{what} contains a non-finite value")
    check_rotation(arr[:3, :3], what, tol=tol)
    if not np.allclose(arr[3], [0.0, 0.0, 0.0, 1.0], atol=tol):
        raise InvalidInputError(f"{what} must have a last row of [0, 0, 0, 1], got {arr[3].tolist()}")
    return arr


def check_rotation(value: Any, what: str, *, tol: float = 1e-9) -> FloatArray:
    """Return ``value`` as a 3x3 rotation matrix (orthonormal, determinant +1), or raise."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3, 3) or not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{what} must be a finite 3x3 rotation matrix, got shape {arr.shape}")
    err = float(np.abs(arr @ arr.T - np.eye(3)).max())
    if err > tol or np.linalg.det(arr) < 0.0:
        raise InvalidInputError(
            f"{what} is not a rotation matrix (|R R^T - I| = {err:.3g}, det = {np.linalg.det(arr):.6g})"
        )
    return arr
