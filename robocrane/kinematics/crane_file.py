"""Reading a crane description (TOML) into validated SI-unit arrays."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import ModelFileError

#: The joint structure of Table 2 that the closed-form kinematics relies on.
TABLE2_KINDS = ("revolute", "revolute", "revolute", "prismatic", "prismatic", "prismatic", "prismatic")


@dataclass(frozen=True)
class CraneSpec:
    """The contents of a crane file in SI units ([m], [rad])."""

    name: str
    description: str
    representative: bool
    l1: float
    l3: float
    joint_names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    home: FloatArray


def _number(table: dict[str, Any], key: str, where: str) -> float:
    if key not in table:
        raise ModelFileError(f"{where}: missing key {key!r}")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ModelFileError(f"{where}: {key} must be a finite number, got {value!r}")
    return float(value)


def spec_from_dict(data: dict[str, Any], source: str = "<dict>") -> CraneSpec:
    """Validate a parsed crane description and convert degrees to radians.

    Raises:
        ModelFileError: Naming the file, the entry and what is wrong with it.
    """
    lengths = data.get("lengths")
    if not isinstance(lengths, dict):
        raise ModelFileError(f"{source}: missing [lengths] table with l1 and l3")
    l1 = _number(lengths, "l1", f"{source} [lengths]")
    l3 = _number(lengths, "l3", f"{source} [lengths]")
    if l3 <= 0:
        raise ModelFileError(f"{source} [lengths]: l3 (inner boom) must be positive, got {l3}")
    joints = data.get("joints")
    if not isinstance(joints, list) or len(joints) != len(TABLE2_KINDS):
        count = len(joints) if isinstance(joints, list) else 0
        raise ModelFileError(f"{source}: expected {len(TABLE2_KINDS)} [[joints]] entries (theta1, theta2, theta3, "
                             f"d4, d5, d6, d7 of Table 2), found {count}")
    names, lower, upper, home = [], [], [], []
    for i, (joint, kind) in enumerate(zip(joints, TABLE2_KINDS, strict=True)):
        where = f"{source} joint {i + 1}"
        if not isinstance(joint, dict):
            raise ModelFileError(f"{where}: must be a table")
        if joint.get("kind") != kind:
            raise ModelFileError(f"{where}: kind must be {kind!r} (Table 2), got {joint.get('kind')!r}")
        name = joint.get("name")
        if not isinstance(name, str) or not name:
            raise ModelFileError(f"{where}: missing name")
        scale = math.pi / 180.0 if kind == "revolute" else 1.0
        lo, hi = _number(joint, "lower", where) * scale, _number(joint, "upper", where) * scale
        h = _number(joint, "home", where) * scale
        if lo > hi:
            raise ModelFileError(f"{where} ({name}): lower limit {joint['lower']} exceeds upper {joint['upper']}")
        if not lo <= h <= hi:
            raise ModelFileError(
                f"{where} ({name}): home {joint['home']} is outside [{joint['lower']}, {joint['upper']}]")
        names.append(name)
        lower.append(lo)
        upper.append(hi)
        home.append(h)
    if len(set(names)) != len(names):
        raise ModelFileError(f"{source}: joint names must be unique, got {names}")
    if lower[3] < 0 or min(lower[4:]) < 0:
        raise ModelFileError(f"{source}: telescope extensions d4..d7 must have non-negative lower limits")
    return CraneSpec(
        name=str(data.get("name", Path(source).stem)),
        description=str(data.get("description", "")),
        representative=bool(data.get("representative", False)),
        l1=l1, l3=l3, joint_names=tuple(names),
        lower=np.array(lower), upper=np.array(upper), home=np.array(home),
    )


def read_spec(path: str | Path) -> CraneSpec:
    """Read and validate a crane TOML file.

    Raises:
        ModelFileError: When the file is missing, not TOML, or inconsistent.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError as exc:
        raise ModelFileError(f"crane file not found: {path}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"cannot read crane file {path}: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"crane file {path} is not valid TOML: {exc}") from exc
    return spec_from_dict(data, str(path))


def builtin_path(name: str = "copma510") -> Path:
    """Path of a crane file shipped in the package."""
    return Path(str(resources.files("robocrane.kinematics") / "data" / f"{name}.toml"))
