"""The benchmark's scenarios, published as data files so that any planner can be run on the same lifts.

``robocrane/planning/data/case{1..4}.json`` hold 100 lifts per case: the first rows of the benchmark's scenario
pool (``CraneLiftEnv(case=c, pool_seed=1)``, 2,048 scenarios, which shares none with the training, validation
and test pools of :mod:`robocrane.rl.pools`), written by ``python tools/benchmark_scenarios.py``. The format
(docs/planning.md, "The scenario files"):

.. code-block:: json

    {"format": "robocrane-lift-scenarios", "version": 1, "case": 1, "env": "robocrane/CraneLift-v2",
     "frame": "...", "source": "...", "rope_length_m": 5.0, "goal_tolerance_m": 0.5,
     "container_size_m": [6.0, 2.5, 3.0], "container_mass_kg": 2700.0,
     "scenarios": [{"id": 0, "setup": 3, "start": [x, y, z], "target": [x, y, z],
                    "others": [[x, y, z], [x, y, z]], "q_start": [7 joint values]}, ...]}

``start`` and ``target`` are hook positions, ``others`` the centres of the two containers left on the ground,
all in the site frame [m]; ``q_start`` is the crane's start configuration [rad, m] (the env's start pose).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import check_path
from robocrane._files import output_file
from robocrane.env.distances import FloatArray
from robocrane.env.scenarios import Scenario
from robocrane.errors import InvalidInputError, ModelFileError

__all__ = ["BENCHMARK_POOL_SEED", "FORMAT", "BenchmarkScenarios", "benchmark_scenarios", "read_scenarios",
           "scenario_file", "write_scenarios"]

#: The pool seed of the benchmark's lifts (``CraneLiftEnv(case=c, pool_seed=BENCHMARK_POOL_SEED)``, 2,048
#: scenarios).
BENCHMARK_POOL_SEED = 1

#: The ``format`` field of a scenario file (and its ``version``: 1).
FORMAT = "robocrane-lift-scenarios"
_VERSION = 1
_CASES = (1, 2, 3, 4)
_FRAME = "site frame: x east, y north, z up, ground at z = 0; positions in m; q_start in rad (slew, luff, fold) " \
         "and m (telescopes d4..d7)"


@dataclass(frozen=True, eq=False)
class BenchmarkScenarios:
    """The lifts of one case of the benchmark.

    Attributes:
        case: The case study (1-4).
        scenarios: The lifts, in file order (``Scenario.variant`` -1: the scripted planner searches anew).
        q_start: The start configurations ``(K, 7)`` [rad, m].
    """

    case: int
    scenarios: tuple[Scenario, ...]
    q_start: FloatArray

    def __len__(self) -> int:
        return len(self.scenarios)


def scenario_file(case: int) -> Path:
    """The packaged scenario file of ``case``."""
    return Path(str(resources.files("robocrane.planning") / "data" / f"case{case}.json"))


def benchmark_scenarios(case: int) -> BenchmarkScenarios:
    """The benchmark's lifts of ``case`` (the packaged file).

    Raises:
        InvalidInputError: For a case other than 1-4.
        ModelFileError: If the file is missing or malformed.
    """
    if isinstance(case, bool) or case not in _CASES:
        raise InvalidInputError(f"case must be one of 1, 2, 3, 4, got {case!r}")
    return read_scenarios(scenario_file(case))


def read_scenarios(path: str | os.PathLike[str]) -> BenchmarkScenarios:
    """Read a scenario file (format in the module docstring).

    Raises:
        ModelFileError: If it is missing, not JSON, or an entry is malformed (the message names it).
    """
    path = check_path(path, "path")
    try:
        data = json.loads(path.read_text())
    except OSError as exc:
        raise ModelFileError(f"cannot read the scenario file {path}: {exc.strerror or exc}") from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"the scenario file {path} is not JSON: {exc}") from exc
    if not isinstance(data, dict) or data.get("format") != FORMAT or data.get("version") != _VERSION:
        raise ModelFileError(f"{path} is not a scenario file: expected \"format\": \"{FORMAT}\" and "
                             f"\"version\": {_VERSION}")
    case = data.get("case")
    if case not in _CASES or isinstance(case, bool):
        raise ModelFileError(f"{path}: \"case\" must be 1, 2, 3 or 4, got {case!r}")
    rows = data.get("scenarios")
    if not isinstance(rows, list) or not rows:
        raise ModelFileError(f"{path}: \"scenarios\" must be a non-empty list")
    scenarios, q_start = [], []
    for i, row in enumerate(rows):
        where = f"{path}: scenarios[{i}]"
        if not isinstance(row, dict):
            raise ModelFileError(f"{where} must be an object")
        setup = row.get("setup")
        if isinstance(setup, bool) or not isinstance(setup, int):
            raise ModelFileError(f"{where}.setup must be a setup id (an integer), got {setup!r}")
        start, target = _numbers(row, "start", (3,), where), _numbers(row, "target", (3,), where)
        others = _numbers(row, "others", (2, 3), where)
        q_start.append(_numbers(row, "q_start", (7,), where))
        scenarios.append(Scenario(setup=setup, start=_triple(start), target=_triple(target),
                                  others=(_triple(others[0]), _triple(others[1]))))
    return BenchmarkScenarios(case=int(case), scenarios=tuple(scenarios), q_start=np.array(q_start))


def write_scenarios(path: str | os.PathLike[str], case: int, env: Any, rows: np.ndarray, source: str) -> None:
    """Write pool rows ``rows`` of ``env`` (a ``CraneLiftEnv`` of ``case``) as a scenario file (atomically).

    Raises:
        ModelFileError: If the file cannot be written.
    """
    world, pool = env.world, env.pool
    entries = []
    for n, i in enumerate(rows):
        s = pool.scenario(int(i), world)
        entries.append({"id": n, "setup": s.setup, "start": list(s.start), "target": list(s.target),
                        "others": [list(c) for c in s.others], "q_start": pool.q_start[int(i)].tolist()})
    data = {"format": FORMAT, "version": _VERSION, "case": case, "env": "robocrane/CraneLift-v2", "frame": _FRAME,
            "source": source, "rope_length_m": world.rope_length, "goal_tolerance_m": env.dynamics.goal_tolerance,
            "container_size_m": world.size.tolist(), "container_mass_kg": world.load_mass}
    head = json.dumps(data, indent=1)[:-2]  # without the closing brace: the scenarios follow, one per line
    body = ",\n  ".join(json.dumps(e) for e in entries)
    with output_file(path, "the scenario file") as tmp:
        tmp.write_text(f'{head},\n "scenarios": [\n  {body}\n ]\n}}\n')


def _numbers(row: dict[str, Any], key: str, shape: tuple[int, ...], where: str) -> FloatArray:
    value = row.get(key)
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        arr = np.empty(0)
    if arr.shape != shape or not np.all(np.isfinite(arr)) or isinstance(value, str):
        raise ModelFileError(f"{where}.{key} must be {'x'.join(map(str, shape))} finite numbers, got {value!r}")
    return arr


def _triple(row: FloatArray) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in row)
    return x, y, z
