"""Input validators shared by every layer: cast to float64, check shape and finiteness once."""

from __future__ import annotations

import math
import os
from pathlib import Path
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
        InvalidInputError: On a non-numeric input (text, complex numbers, dates), a wrong last axis or a
            NaN/inf entry.
    """
    arr = as_real_array(value, size, what, hint=hint)
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InvalidInputError(
            f"{what} contains a non-finite value ({arr[tuple(bad)]}) at index {tuple(int(i) for i in bad)}"
        )
    return arr


def as_real_array(value: Any, size: int, what: str, *, hint: str = "") -> FloatArray:
    """:func:`check_vector` without the finiteness test: float64 ``(..., size)``, NaN and inf passed through.

    Raises:
        InvalidInputError: On a non-numeric input (text, complex numbers, dates) or a wrong last axis.
    """
    if holds_text(value):
        raise InvalidInputError(f"{what} must be numeric, got text {value!r}")
    if isinstance(value, np.ndarray) and value.dtype.kind in "cmMV":
        raise InvalidInputError(f"{what} must hold real numbers, got an array of dtype {value.dtype}")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what} must be numeric, got {value!r}") from exc
    if arr.ndim == 0 or arr.shape[-1] != size:
        got = "a scalar" if arr.ndim == 0 else f"{arr.shape[-1]} values"
        extra = f": {hint}" if hint else ""
        raise InvalidInputError(f"{what} has {got} but {size} are expected{extra}")
    return arr


def holds_text(value: Any) -> bool:
    """True for strings, bytes and nested lists or arrays holding them (numpy would parse "1.5" silently)."""
    if isinstance(value, (str, bytes)):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "USO" and any(isinstance(v, (str, bytes)) for v in value.ravel().tolist())
    if isinstance(value, (list, tuple)):
        return any(holds_text(v) for v in value)
    return False


def holds_bool(value: Any) -> bool:
    """True for booleans and nested lists, tuples or arrays holding them (numpy reads True as 1.0)."""
    if isinstance(value, (bool, np.bool_)):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype.kind == "b" or (value.dtype.kind == "O" and holds_bool(value.ravel().tolist()))
    if isinstance(value, (list, tuple)):
        return any(holds_bool(v) for v in value)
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


def check_path(path: Any, what: str) -> Path:
    """``path`` as a Path, or :class:`InvalidInputError` when it is not a str or ``os.PathLike`` of text."""
    if isinstance(path, str) or (isinstance(path, os.PathLike) and isinstance(os.fspath(path), str)):
        return Path(path)
    raise InvalidInputError(f"{what} must be a str or path-like object, got {path!r}")


def is_real(value: Any) -> bool:
    """True for a real number, Python or numpy (ints and floats; not bools, whose arithmetic is 0 and 1)."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def check_real(value: Any, what: str) -> float:
    """``value`` as a float when it is a finite real number (Python or numpy, not bool), else InvalidInputError."""
    if not is_real(value) or not math.isfinite(value):
        raise InvalidInputError(f"{what} must be finite, a real number (Python or numpy), got {value!r}")
    return float(value)


def check_tol(tol: Any, what: str = "tol", *, positive: bool = False, unit: str = "") -> float:
    """``tol`` as a finite float that is ``>= 0`` (``> 0`` when ``positive``), or :class:`InvalidInputError`."""
    if not is_real(tol) or not math.isfinite(tol) or tol < 0 or (positive and tol == 0):
        need = "a positive" if positive else "a non-negative"
        raise InvalidInputError(f"{what} must be {need} finite number{unit}, got {tol!r}")
    return float(tol)


def check_count(n: Any, what: str = "n") -> int:
    """``n`` as a non-negative Python int (numpy integers accepted; bools, floats and text refused)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise InvalidInputError(f"{what} must be a non-negative integer, got {n!r}")
    return int(n)


def check_rng(rng: Any) -> np.random.Generator:
    """``rng`` itself when a numpy Generator; None or an int seed: a new ``np.random.default_rng(rng)``."""
    if isinstance(rng, np.random.Generator):
        return rng
    try:
        return np.random.default_rng(check_seed(rng, "rng"))
    except InvalidInputError:
        raise InvalidInputError(f"rng must be a numpy Generator, a non-negative int seed or None, got {rng!r}") \
            from None


_KIND_NAMES = {"U": "text", "S": "bytes", "c": "complex", "M": "datetime64", "m": "timedelta64"}


def check_seed(seed: object, what: str) -> int | None:
    """``seed`` as a Python int, or None: a seed of a generator must be None or a non-negative integer.

    Raises:
        InvalidInputError: For anything else (bools, floats, text, negative numbers).
    """
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidInputError(f"{what} must be None or a non-negative integer, got {seed!r}")
    return int(seed)


def non_real_type(values: object) -> str | None:
    """The type of ``values`` when they are not real numbers (text, complex, dates), else None (numbers, bools)."""
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError):
        return None  # ragged or not array-like: the conversion says so
    if arr.dtype.kind in "fiub":
        return None
    if arr.dtype.kind == "O":
        odd = [v for v in arr.ravel().tolist() if isinstance(v, (str, bytes, complex))]
        return ("text" if isinstance(odd[0], str) else type(odd[0]).__name__) if odd else None
    return _KIND_NAMES.get(arr.dtype.kind, str(arr.dtype))
