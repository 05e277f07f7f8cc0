"""Reading training runs back (no torch): ``read_run``, ``steps_to_success`` and its summaries.

A run folder (written by :func:`robocrane.rl.runs.run_training`) holds ``run.json`` (settings and
config) and ``history.json`` (per-update records and the periodic validation evaluations).
"""

from __future__ import annotations

import json
import math
import os
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from robocrane._files import output_file
from robocrane.errors import ModelFileError

__all__ = ["format_steps", "median_steps", "read_run", "steps_to_success", "write_json"]


def write_json(path: Path, data: Any) -> None:
    """Write ``data`` as JSON atomically (:func:`robocrane._files.output_file`: a temporary file renamed)."""
    with output_file(path, "the run record") as temporary:
        temporary.write_text(json.dumps(data, indent=1, allow_nan=True))


def steps_to_success(evals: list[dict[str, Any]], threshold: float = 0.97) -> int | None:
    """Environment steps at the first validation evaluation with ``success >= threshold`` (None if never)."""
    for entry in evals:
        if entry["success"] >= threshold:
            return int(entry["global_step"])
    return None


def median_steps(values: Sequence[float | None]) -> float | None:
    """Median of :func:`steps_to_success` values, where ``None`` (never reached) counts as infinitely late.

    The median is ``None`` when it falls on a never-reached value (for an even count: when either
    middle value is ``None``); an empty sequence has no median (``None``).
    """
    ranked = sorted(values, key=lambda v: math.inf if v is None else v)
    if not ranked:
        return None
    half = len(ranked) // 2
    if len(ranked) % 2:
        return ranked[half]
    low, high = ranked[half - 1], ranked[half]
    return None if low is None or high is None else statistics.mean([low, high])


def format_steps(steps: float | None) -> str:
    """Steps in thousands for the summary tables (``"140k"``), ``"not reached"`` for ``None``."""
    return "not reached" if steps is None else f"{steps / 1000:.0f}k"


def read_run(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A run folder's ``run.json`` and ``history.json`` merged: ``{"settings", "config", "updates", "evals"}``.

    Raises:
        ModelFileError: If the folder holds no readable run.
    """
    folder = Path(path)
    try:
        request = json.loads((folder / "run.json").read_text())
        history = json.loads((folder / "history.json").read_text())
    except FileNotFoundError as exc:
        raise ModelFileError(f"{str(folder)!r} is not a training run folder (no {Path(exc.filename).name})") from exc
    except json.JSONDecodeError as exc:
        raise ModelFileError(f"{str(folder)!r} holds a malformed run file: {exc}") from exc
    return {**request, **history, "path": str(folder)}
