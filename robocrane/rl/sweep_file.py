"""Sweep files: a grid of training runs written in TOML, read into :class:`SweepTask` values (no torch, no Ray).

A sweep file holds a ``[grid]`` table whose keys ``case``, ``seed``, ``preset``, ``steps`` and ``set`` each
hold one value or a list of values; the tasks are their product (every combination). ``set`` holds
``FIELD=VALUE`` overrides of :class:`~robocrane.rl.config.PPOConfig` as ``robocrane train --set`` takes
them: one text, a list of texts (applied together: one grid value), or a list of such lists (one grid value
each). Several ``[[grid]]`` tables make one sweep of their union (a task named twice runs once). An optional
``[run]`` table sets what every task's run does besides training, as ``robocrane train``'s options:
``eval_every``, ``eval_episodes``, ``checkpoint_every``, ``stop_at``, and ``test_episodes`` (the final policy's
evaluation on the test pool, 0 for none). docs/sweeps.md has the format.

>>> sweep = parse_sweep('[grid]\\ncase = [1, 2]\\nseed = 0\\nsteps = 40000\\nset = [[], ["hidden=32"]]', "s.toml")
>>> [task.id for task in sweep.tasks]
['case1/default/steps40000/seed0', 'case1/default+hidden=32/steps40000/seed0', \
'case2/default/steps40000/seed0', 'case2/default+hidden=32/steps40000/seed0']
"""

from __future__ import annotations

import itertools
import math
import os
import re
import tomllib
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robocrane._files import check_known_keys
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.rl.config import PRESETS
from robocrane.rl.overrides import format_overrides, parse_overrides
from robocrane.rl.pools import POOL_SCENARIOS

__all__ = ["GRID_KEYS", "RUN_KEYS", "Sweep", "SweepTask", "load_sweep", "parse_sweep"]

#: The keys of a ``[grid]`` table, in the order of a task's id.
GRID_KEYS = ("case", "seed", "preset", "steps", "set")
#: The keys of the ``[run]`` table and their defaults (``robocrane train``'s).
RUN_KEYS = {"eval_every": 20_000, "eval_episodes": 100, "checkpoint_every": 100_000, "stop_at": None,
            "test_episodes": 1000}
#: Case studies of section 5.1.
CASES = (1, 2, 3, 4)
#: What an override's value may hold: a task's id names a folder, so no separators or spaces.
_SAFE_VALUE = re.compile(r"[A-Za-z0-9_.+-]+")


@dataclass(frozen=True)
class SweepTask:
    """One training run of a sweep: a point of the grid and the run settings of the file."""

    case: int
    """Case study 1-4."""
    seed: int
    """Training seed."""
    preset: str
    """Preset name (:data:`~robocrane.rl.config.PRESETS`, or the names the sweep was read with)."""
    steps: int
    """Environment steps."""
    overrides: tuple[str, ...] = ()
    """Canonical ``FIELD=VALUE`` overrides of the preset, sorted by field."""
    eval_every: int = 20_000
    """Steps between validation evaluations (0: only at the end)."""
    eval_episodes: int = 100
    """Validation scenarios per evaluation."""
    checkpoint_every: int = 100_000
    """Steps between checkpoints."""
    stop_at: float | None = None
    """Stop once an evaluation reaches this success ratio (None: never)."""
    test_episodes: int = 1000
    """Test-pool scenarios the final policy is evaluated on (0: none)."""

    @property
    def variant(self) -> str:
        """The preset with its overrides, ``default+hidden=32+obs_norm=true``."""
        return "+".join((self.preset, *self.overrides))

    @property
    def id(self) -> str:
        """The task's name and its run folder inside the sweep's folder: ``case1/default/steps40000/seed0``."""
        return f"case{self.case}/{self.variant}/steps{self.steps}/seed{self.seed}"

    def settings(self) -> dict[str, Any]:
        """Everything the task was asked, as plain JSON values (what ``summary.json`` records)."""
        return {"case": self.case, "seed": self.seed, "preset": self.preset, "steps": self.steps,
                "set": list(self.overrides), "eval_every": self.eval_every, "eval_episodes": self.eval_episodes,
                "checkpoint_every": self.checkpoint_every, "stop_at": self.stop_at,
                "test_episodes": self.test_episodes}


@dataclass(frozen=True)
class Sweep:
    """The tasks of a sweep file, in grid order (the first grid's product, then the next one's)."""

    tasks: tuple[SweepTask, ...]
    source: str
    """Where the sweep was read from (a path, for messages and the summary)."""


def load_sweep(path: str | os.PathLike[str], presets: Collection[str] = tuple(PRESETS)) -> Sweep:
    """Read a sweep file.

    Args:
        path: The TOML file.
        presets: Preset names a task may ask for (default the PPOConfig presets).

    Raises:
        ModelFileError: For a missing or unreadable file, malformed TOML, unknown keys or presets, values of
            the wrong type, overrides that name no PPOConfig field, or a grid without tasks (one message
            naming the file and the key).
    """
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise ModelFileError(f"sweep file not found: {file}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"cannot read sweep file {file}: {getattr(exc, 'strerror', None) or exc}") from exc
    return parse_sweep(text, str(file), presets)


def parse_sweep(text: str, where: str, presets: Collection[str] = tuple(PRESETS)) -> Sweep:
    """Read a sweep from TOML text (see :func:`load_sweep`); ``where`` names it in messages."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"sweep file {where} is not valid TOML: {exc}") from exc
    check_known_keys(data, ("grid", "run"), where)
    if "grid" not in data:
        raise ModelFileError(f"{where}: missing table [grid] (keys {', '.join(GRID_KEYS)})")
    grids = data["grid"] if isinstance(data["grid"], list) else [data["grid"]]
    run = _run_settings(data.get("run", {}), f"{where} [run]")
    tasks: dict[str, SweepTask] = {}
    for number, grid in enumerate(grids, start=1):
        label = f"{where} [grid]" if len(grids) == 1 else f"{where} [[grid]] number {number}"
        for task in _grid_tasks(grid, label, presets, run):
            tasks.setdefault(task.id, task)
    return Sweep(tuple(tasks.values()), where)


def _grid_tasks(grid: Any, where: str, presets: Collection[str], run: dict[str, Any]) -> list[SweepTask]:
    if not isinstance(grid, dict):
        raise ModelFileError(f"{where}: must be a table of {', '.join(GRID_KEYS)}")
    check_known_keys(grid, GRID_KEYS, where)
    cases = _values(grid, "case", where, [1], lambda v: _is_int(v) and v in CASES, "a case number 1-4")
    seeds = _values(grid, "seed", where, [0], lambda v: _is_int(v) and v >= 0, "a seed (a whole number >= 0)")
    steps = _values(grid, "steps", where, [300_000], lambda v: _is_int(v) and v >= 1, "a step count (>= 1)")
    names = _values(grid, "preset", where, ["default"], lambda v: isinstance(v, str), "a preset name")
    for name in names:
        if name not in presets:
            raise ModelFileError(f"{where}: unknown preset {name!r}; choose one of {', '.join(presets)}")
    combos = [_overrides(combo, f"{where} set") for combo in _set_values(grid, where)]
    return [SweepTask(case=c, seed=s, preset=p, steps=n, overrides=o, **run)
            for c, p, o, n, s in itertools.product(cases, names, combos, steps, seeds)]


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _values(grid: dict[str, Any], key: str, where: str, default: list[Any], ok: Any, what: str) -> list[Any]:
    """A grid key's values: one value or a non-empty list, each checked by ``ok``."""
    value = grid.get(key, default)
    values = value if isinstance(value, list) else [value]
    if not values:
        raise ModelFileError(f"{where}: {key} is an empty list, so the grid has no tasks; give a value or a list")
    for item in values:
        if not ok(item):
            raise ModelFileError(f"{where}: {key} takes {what} or a list of them, got {item!r}")
    return list(dict.fromkeys(values))


def _set_values(grid: dict[str, Any], where: str) -> list[list[Any]]:
    """``set``: a text (one override), a list of texts (one combination), or a list of lists (one each)."""
    value = grid.get("set", [])
    if isinstance(value, str):
        return [[value]]
    if not isinstance(value, list):
        raise ModelFileError(f"{where}: set takes FIELD=VALUE texts, a list of them or a list of lists, got {value!r}")
    if value and all(isinstance(item, list) for item in value):
        return value
    if all(isinstance(item, str) for item in value):
        return [value]
    raise ModelFileError(f"{where}: set mixes texts and lists ({value!r}): give a list of FIELD=VALUE texts "
                         "(applied together) or a list of such lists (one grid value each)")


def _overrides(combo: list[Any], where: str) -> tuple[str, ...]:
    if not all(isinstance(item, str) for item in combo):
        raise ModelFileError(f"{where}: each override is a FIELD=VALUE text, got {combo!r}")
    try:
        canonical = format_overrides(parse_overrides(combo))
    except InvalidInputError as exc:
        raise ModelFileError(f"{where}: {exc}") from exc
    for item in canonical:
        if not _SAFE_VALUE.fullmatch(item.partition("=")[2]):
            raise ModelFileError(f"{where}: {item!r}: a value is a name or a number (letters, digits, _ . + -)")
    return canonical


def _run_settings(table: Any, where: str) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise ModelFileError(f"{where}: must be a table of {', '.join(RUN_KEYS)}")
    check_known_keys(table, tuple(RUN_KEYS), where)
    run = {**RUN_KEYS, **table}
    for key in ("eval_every", "eval_episodes", "checkpoint_every", "test_episodes"):
        low = 0 if key in ("eval_every", "test_episodes") else 1
        if not (_is_int(run[key]) and run[key] >= low):
            raise ModelFileError(f"{where}: {key} takes a whole number >= {low}, got {run[key]!r}")
    for key in ("eval_episodes", "test_episodes"):
        if run[key] > POOL_SCENARIOS:
            raise ModelFileError(f"{where}: {key} takes at most {POOL_SCENARIOS} (the pool's scenarios), "
                                 f"got {run[key]!r}")
    stop = run["stop_at"]
    if stop is not None and not (isinstance(stop, int | float) and not isinstance(stop, bool)
                                 and math.isfinite(stop) and 0 <= stop <= 1):
        raise ModelFileError(f"{where}: stop_at takes a success ratio in [0, 1], got {stop!r}")
    return {**run, "stop_at": None if stop is None else float(stop)}
