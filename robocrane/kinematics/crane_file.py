"""Reading a crane description (TOML) into validated SI-unit arrays."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_path
from robocrane._files import check_known_keys
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.kinematics.load_chart import LoadChart, chart_violation

#: The joint structure of Table 2 that the closed-form kinematics relies on.
TABLE2_KINDS = ("revolute", "revolute", "revolute", "prismatic", "prismatic", "prismatic", "prismatic")
#: Largest magnitude [m] accepted for the lengths l1, l3 and the telescopes' limits. The closed form
#: squares lengths and sums of lengths (law of cosines, reach spheres); 1e6 m (1000 km, far beyond any
#: crane) keeps those squares near 1e12 m^2, far from float64 overflow, and keeps the rounding of the
#: positions (about 1e-10 m at 1e6 m) well below the IK tolerance of 1e-6 m. Larger values made the
#: solvers overflow.
MAX_LENGTH_M = 1.0e6


@dataclass(frozen=True)
class CraneSpec:
    """The contents of a crane file in SI units ([m], [rad]).

    ``outer_boom_window`` is the optional ``[outer_boom]`` table: the least and greatest angle
    ``theta2 + theta3`` [rad] of the outer boom from the vertical (None: no such limit). Derive a variant
    with :meth:`robocrane.Crane.with_outer_boom_window` or ``dataclasses.replace(spec,
    outer_boom_window=...)``; :class:`~robocrane.Crane` checks the window against the limits
    (:func:`check_outer_window`).

    ``velocity`` and ``acceleration`` are the joints' speed and acceleration limits ([rad/s], [rad/s^2]
    for the revolute joints, [m/s], [m/s^2] for the telescopes), ``load_chart`` the rated capacity
    against radius. ``defaulted`` names the entries the file left out, which took the values of the
    package's COPMA 510 (``velocity``, ``acceleration``, ``load_chart``): see :func:`spec_from_dict`.
    """

    name: str
    description: str
    representative: bool
    l1: float
    l3: float
    joint_names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    home: FloatArray
    outer_boom_window: tuple[float, float] | None = None
    velocity: FloatArray = field(default_factory=lambda: copma510_spec().velocity)
    acceleration: FloatArray = field(default_factory=lambda: copma510_spec().acceleration)
    load_chart: LoadChart = field(default_factory=lambda: copma510_spec().load_chart)
    defaulted: tuple[str, ...] = ()


def check_outer_window(lower: FloatArray, upper: FloatArray, lo: float, hi: float, where: str) -> tuple[float, float]:
    """Validate an outer-boom window ``[lo, hi]`` [rad] against the luff and fold limits ``lower``, ``upper``.

    The solver works with the outer boom's direction, an angle modulo 360 deg; the window must not meet
    a copy of itself shifted by 360 deg within the range ``[lower[1] + lower[2], upper[1] + upper[2]]``
    that theta2 + theta3 can take, so that the direction test and ``lo <= theta2 + theta3 <= hi`` agree.
    It must meet that range: a window outside it leaves the crane no configuration at all.

    Raises:
        ModelFileError: Naming ``where`` and the bad value.
    """
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ModelFileError(f"{where}: the outer-boom window must be finite, got [{lo!r}, {hi!r}] rad")
    lo_deg, hi_deg = math.degrees(lo), math.degrees(hi)
    if not lo < hi:
        raise ModelFileError(f"{where}: min_angle_deg {lo_deg:.6g} must be below max_angle_deg {hi_deg:.6g}")
    phi_lo, phi_hi = float(lower[1] + lower[2]), float(upper[1] + upper[2])
    if hi - 2.0 * math.pi >= phi_lo or lo + 2.0 * math.pi <= phi_hi:
        raise ModelFileError(
            f"{where}: the window [{lo_deg:.6g}, {hi_deg:.6g}] deg is ambiguous modulo 360 deg for the outer-boom "
            f"angles theta2 + theta3 in [{math.degrees(phi_lo):.6g}, {math.degrees(phi_hi):.6g}] deg allowed by the "
            f"luff and fold limits; give a window within ({math.degrees(phi_hi) - 360:.6g}, "
            f"{math.degrees(phi_lo) + 360:.6g}) deg")
    if hi < phi_lo or lo > phi_hi:
        raise ModelFileError(
            f"{where}: the window [{lo_deg:.6g}, {hi_deg:.6g}] deg leaves the crane no configuration: the luff and "
            f"fold limits allow outer-boom angles theta2 + theta3 in [{math.degrees(phi_lo):.6g}, "
            f"{math.degrees(phi_hi):.6g}] deg only")
    return float(lo), float(hi)


def _outer_window(data: dict[str, Any], lower: FloatArray, upper: FloatArray,
                  source: str) -> tuple[float, float] | None:
    """The ``[outer_boom]`` table: min_angle_deg and/or max_angle_deg (the other end: the joints' own range)."""
    if "outer_boom" not in data:
        return None
    table = data["outer_boom"]
    where = f"{source} [outer_boom]"
    if not isinstance(table, dict):
        raise ModelFileError(f"{source}: outer_boom must be a table with min_angle_deg and/or max_angle_deg")
    check_known_keys(table, ("min_angle_deg", "max_angle_deg"), where)
    if not table:
        raise ModelFileError(f"{where}: give min_angle_deg and/or max_angle_deg (or drop the table)")
    scale = math.pi / 180.0
    lo = _number(table, "min_angle_deg", where) * scale if "min_angle_deg" in table else float(lower[1] + lower[2])
    hi = _number(table, "max_angle_deg", where) * scale if "max_angle_deg" in table else float(upper[1] + upper[2])
    return check_outer_window(lower, upper, lo, hi, where)


#: The keys of a crane file: top level, [lengths], each [[joints]] entry (outer_boom's are in _outer_window).
_TOP_KEYS = ("name", "description", "representative", "lengths", "joints", "outer_boom", "load_chart")
_LENGTH_KEYS = ("l1", "l3")
_JOINT_KEYS = ("name", "kind", "lower", "upper", "home", "velocity", "acceleration")
_CHART_KEYS = ("radius_m", "capacity_kg")
#: The optional entries of a crane file; one left out takes the package's COPMA 510 value (copma510.toml).
OPTIONAL_ENTRIES = ("velocity", "acceleration", "load_chart")


def _number(table: dict[str, Any], key: str, where: str) -> float:
    if key not in table:
        raise ModelFileError(f"{where}: missing key {key!r}")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ModelFileError(f"{where}: {key} must be a finite number, got {value!r}")
    return float(value)


def length_bound_violation(spec: CraneSpec) -> str:
    """The sentence for the first length or telescope limit of ``spec`` beyond :data:`MAX_LENGTH_M`; empty if none."""
    values = [("lengths l1", spec.l1, "m"), ("lengths l3", spec.l3, "m")]
    for i in range(3, len(TABLE2_KINDS)):
        name = spec.joint_names[i] if i < len(spec.joint_names) else f"joint {i + 1}"
        values += [(f"joint {i + 1} ({name}) lower", float(spec.lower[i]), "m"),
                   (f"joint {i + 1} ({name}) upper", float(spec.upper[i]), "m")]
    for what, value, unit in values:
        if not abs(value) <= MAX_LENGTH_M:
            return (f"{what} = {value:g} {unit} exceeds the bound of {MAX_LENGTH_M:g} m in magnitude that robocrane "
                    "accepts for lengths and telescope limits (beyond it the closed form's squares lose their "
                    "precision and overflow)")
    return ""


def spec_from_dict(data: dict[str, Any], source: str = "<dict>") -> CraneSpec:
    """Validate a parsed crane description and convert degrees to radians.

    Raises:
        ModelFileError: Naming the file, the entry and what is wrong with it.
    """
    for key, expected in (("name", str), ("description", str), ("representative", bool)):
        if key in data and not isinstance(data[key], expected):
            raise ModelFileError(f"{source}: {key} must be a "
                                 f"{'string' if expected is str else 'boolean (true or false)'}, got {data[key]!r}")
    lengths = data.get("lengths")
    if not isinstance(lengths, dict):
        raise ModelFileError(f"{source}: missing [lengths] table with l1 and l3")
    l1 = _number(lengths, "l1", f"{source} [lengths]")
    l3 = _number(lengths, "l3", f"{source} [lengths]")
    check_known_keys(lengths, _LENGTH_KEYS, f"{source} [lengths]")
    if l3 <= 0:
        raise ModelFileError(f"{source} [lengths]: l3 (inner boom) must be positive, got {l3}")
    joints = data.get("joints")
    if not isinstance(joints, list) or len(joints) != len(TABLE2_KINDS):
        count = len(joints) if isinstance(joints, list) else 0
        raise ModelFileError(f"{source}: expected {len(TABLE2_KINDS)} [[joints]] entries (theta1, theta2, theta3, "
                             f"d4, d5, d6, d7 of Table 2), found {count}")
    check_known_keys(data, _TOP_KEYS, source)
    names, lower, upper, home = [], [], [], []
    rates: dict[str, list[float | None]] = {"velocity": [], "acceleration": []}
    for i, (joint, kind) in enumerate(zip(joints, TABLE2_KINDS, strict=True)):
        where = f"{source} joint {i + 1}"
        if not isinstance(joint, dict):
            raise ModelFileError(f"{where}: must be a table")
        if joint.get("kind") != kind:
            raise ModelFileError(f"{where}: kind must be {kind!r} (Table 2), got {joint.get('kind')!r}")
        name = joint.get("name")
        if not isinstance(name, str) or not name:
            raise ModelFileError(f"{where}: missing name")
        check_known_keys(joint, _JOINT_KEYS, f"{where} ({name})")
        scale = math.pi / 180.0 if kind == "revolute" else 1.0
        lo, hi = _number(joint, "lower", where) * scale, _number(joint, "upper", where) * scale
        h = _number(joint, "home", where) * scale
        if lo > hi:
            raise ModelFileError(f"{where} ({name}): lower limit {joint['lower']} exceeds upper {joint['upper']}")
        if not lo <= h <= hi:
            raise ModelFileError(
                f"{where} ({name}): home {joint['home']} is outside [{joint['lower']}, {joint['upper']}]")
        for key in rates:
            rates[key].append(_rate(joint, key, scale, f"{where} ({name})") if key in joint else None)
        names.append(name)
        lower.append(lo)
        upper.append(hi)
        home.append(h)
    if len(set(names)) != len(names):
        raise ModelFileError(f"{source}: joint names must be unique, got {names}")
    if lower[3] < 0 or min(lower[4:]) < 0:
        raise ModelFileError(f"{source}: telescope extensions d4..d7 must have non-negative lower limits")
    lower_arr, upper_arr = np.array(lower), np.array(upper)
    defaulted = [key for key, values in rates.items() if any(v is None for v in values)]
    chart = _load_chart(data["load_chart"], source) if "load_chart" in data else None
    if chart is None:
        defaulted.append("load_chart")
    fallback = copma510_spec() if defaulted else None
    velocity, acceleration = (
        _read_only([getattr(fallback, key)[i] if v is None else v for i, v in enumerate(rates[key])])
        for key in ("velocity", "acceleration"))
    spec = CraneSpec(
        name=str(data.get("name", Path(source).stem)),
        description=str(data.get("description", "")),
        representative=bool(data.get("representative", False)),
        l1=l1, l3=l3, joint_names=tuple(names),
        lower=lower_arr, upper=upper_arr, home=np.array(home),
        outer_boom_window=_outer_window(data, lower_arr, upper_arr, source),
        velocity=velocity, acceleration=acceleration,
        load_chart=chart if chart is not None else fallback.load_chart,  # type: ignore[union-attr]
        defaulted=tuple(defaulted),
    )
    too_big = length_bound_violation(spec)
    if too_big:
        raise ModelFileError(f"{source}: {too_big}")
    return spec


def _rate(joint: dict[str, Any], key: str, scale: float, where: str) -> float:
    """A joint's ``velocity`` or ``acceleration`` limit in SI units: positive and finite."""
    value = _number(joint, key, where)
    if value <= 0:
        unit = ("deg/s" if key == "velocity" else "deg/s^2") if scale != 1.0 else ("m/s" if key == "velocity"
                                                                                   else "m/s^2")
        raise ModelFileError(f"{where}: {key} must be a positive number of {unit}, got {value!r}")
    return value * scale


def _read_only(values: list[Any]) -> FloatArray:
    arr = np.array(values, dtype=np.float64)
    arr.setflags(write=False)
    return arr


def _load_chart(table: Any, source: str) -> LoadChart:
    """The ``[load_chart]`` table: ``radius_m`` [m] and ``capacity_kg`` [kg], lists of the same length."""
    where = f"{source} [load_chart]"
    if not isinstance(table, dict):
        raise ModelFileError(f"{source}: load_chart must be a table with radius_m and capacity_kg")
    check_known_keys(table, _CHART_KEYS, where)
    columns = []
    for key in _CHART_KEYS:
        values = table.get(key)
        if not isinstance(values, list) or not values:
            raise ModelFileError(f"{where}: {key} must be a non-empty list of numbers, got {values!r}")
        for i, v in enumerate(values):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ModelFileError(f"{where}: {key} must hold finite numbers, got {v!r} at index {i}")
        columns.append(np.array(values, dtype=np.float64))
    problem = chart_violation(columns[0], columns[1])
    if problem:
        raise ModelFileError(f"{where}: {problem}")
    try:
        return LoadChart(columns[0], columns[1])
    except InvalidInputError as exc:  # pragma: no cover - chart_violation has said it already
        raise ModelFileError(f"{where}: {exc}") from None


def copma510_spec() -> CraneSpec:
    """The package's COPMA 510 crane file, read once: the values a crane file's optional entries default to."""
    if "copma510" not in _READ_ONCE:
        spec = read_spec(builtin_path("copma510"))
        if spec.defaulted:
            raise ModelFileError(f"{builtin_path('copma510')}: the package's crane file must give "
                                 f"{', '.join(spec.defaulted)} (other crane files default to it)")
        _READ_ONCE["copma510"] = spec
    return _READ_ONCE["copma510"]


_READ_ONCE: dict[str, CraneSpec] = {}


def read_spec(path: str | Path) -> CraneSpec:
    """Read and validate a crane TOML file.

    Raises:
        ModelFileError: When the file is missing, not TOML, or inconsistent.
        InvalidInputError: When ``path`` is not a path (a str or os.PathLike).
    """
    path = check_path(path, "crane file path")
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
