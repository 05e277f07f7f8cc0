"""Timed joint trajectories from CSV files: ``t, q1..q7`` and optionally ``qd1..qd7`` per row.

The header names the columns exactly (``t,q1,q2,q3,q4,q5,q6,q7`` or the same followed by
``qd1,...,qd7``); times are in seconds and strictly increasing, joint values in rad and m (as ``q``
everywhere in robocrane), velocities in rad/s and m/s. Every value must be a finite number and every
configuration within the crane's limits. A file that breaks a rule is refused with one
:class:`~robocrane.errors.ModelFileError` naming the file, the line and the value.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_path
from robocrane.errors import JointLimitError, ModelFileError

__all__ = ["COLUMNS", "COLUMNS_WITH_VELOCITIES", "JointTrajectory", "read_trajectory"]

COLUMNS = ("t", "q1", "q2", "q3", "q4", "q5", "q6", "q7")
COLUMNS_WITH_VELOCITIES = COLUMNS + tuple(f"qd{i}" for i in range(1, 8))


@dataclass(frozen=True)
class JointTrajectory:
    """A timed joint trajectory.

    Attributes:
        t: Times ``(N,)`` [s], strictly increasing.
        q: Configurations ``(N, 7)`` [rad, m].
        qd: Joint velocities ``(N, 7)`` [rad/s, m/s], or None when the file has none.
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray | None = None


def read_trajectory(path: str | os.PathLike[str], crane: Any) -> JointTrajectory:
    """Read and check a trajectory CSV file for ``crane``.

    Raises:
        ModelFileError: An unreadable or empty file, a wrong header, a row of the wrong length, a value
            that is not a finite number, a time that does not increase, or a configuration outside the
            crane's limits (one line naming the file and the line).
    """
    source = check_path(path, "the trajectory path")
    try:
        with open(source, newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ModelFileError(f"cannot read the trajectory {source}: {reason}") from None
    except csv.Error as exc:
        raise ModelFileError(f"trajectory {source}: not a CSV file ({exc})") from None
    numbered = [(line, row) for line, row in enumerate(rows, start=1) if any(cell.strip() for cell in row)]
    if not numbered:
        raise ModelFileError(f"trajectory {source} is empty: expected the header {','.join(COLUMNS)} and rows")
    header = tuple(cell.strip() for cell in numbered[0][1])
    if header not in (COLUMNS, COLUMNS_WITH_VELOCITIES):
        raise ModelFileError(f"trajectory {source}: the header must be {','.join(COLUMNS)} (then optionally "
                             f"qd1,...,qd7), got {','.join(header)}")
    if len(numbered) < 2:
        raise ModelFileError(f"trajectory {source} has a header and no rows")
    lines = [line for line, _ in numbered[1:]]
    data = np.array([_row(row, len(header), source, line) for line, row in numbered[1:]])
    t, q = data[:, 0], data[:, 1:8]
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise ModelFileError(f"trajectory {source}, line {lines[i + 1]}: the time must increase, got "
                             f"t = {t[i + 1]:g} s after t = {t[i]:g} s")
    for i, config in enumerate(q):
        try:
            crane.check_limits(config)
        except JointLimitError as exc:
            raise ModelFileError(f"trajectory {source}, line {lines[i]}: {exc}") from None
    qd = data[:, 8:15] if len(header) == len(COLUMNS_WITH_VELOCITIES) else None
    return JointTrajectory(t, q, qd)


def _row(row: list[str], width: int, source: Path, line: int) -> list[float]:
    if len(row) != width:
        raise ModelFileError(f"trajectory {source}, line {line}: {len(row)} values, expected {width}")
    values = []
    for name, cell in zip(COLUMNS_WITH_VELOCITIES, row, strict=False):
        try:
            value = float(cell)
        except ValueError:
            raise ModelFileError(
                f"trajectory {source}, line {line}: {name} = {cell.strip()!r} is not a number") from None
        if not math.isfinite(value):
            raise ModelFileError(f"trajectory {source}, line {line}: {name} = {cell.strip()} is not finite")
        values.append(value)
    return values
