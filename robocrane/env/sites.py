"""Lifting sites: the building under construction, obstacles, crane setups, pick-up zones and target slots.

A site is a data file (``robocrane/env/sites/case1.toml`` .. ``case4.toml``; the layout is documented in
docs/env.md and in the files' comments). Everything is in site coordinates: x east, y north, z up, the
ground at z = 0, lengths in metres, headings in degrees in the file and radians in memory. Every box is
aligned with the site axes. :func:`load_site` reads and validates a file; :func:`builtin_site` loads the
site of one of the paper's cases.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import check_path
from robocrane._files import check_known_keys
from robocrane.env.distances import FloatArray, merge_boxes
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.localization.frames import BasePose

__all__ = ["Setup", "LiftSite", "load_site", "builtin_site", "CASES"]

#: The cases of section 5.1 with a site file in the package.
CASES = (1, 2, 3, 4)


@dataclass(frozen=True, eq=False)
class Setup:
    """One crane setup position with the zone it serves.

    Attributes:
        id: Setup number (1..8, Figure 6b).
        name: Label ("south-west").
        base: The crane's base pose in site coordinates.
        carrier_lo: Lower corners of the crane's carrier and column boxes, ``(k, 3)`` [m].
        carrier_hi: Upper corners, ``(k, 3)`` [m].
        pickup_lo: Lower (x, y) corner of the container pick-up zone on the ground [m].
        pickup_hi: Upper (x, y) corner [m].
        slots: Target slots, one row (x, y, z_floor) per slot: the centre of the empty module cell at
            the height of its floor [m].
    """

    id: int
    name: str
    base: BasePose
    carrier_lo: FloatArray
    carrier_hi: FloatArray
    pickup_lo: FloatArray
    pickup_hi: FloatArray
    slots: FloatArray


@dataclass(frozen=True, eq=False)
class LiftSite:
    """A lifting site (one case of section 5.1).

    Attributes:
        name: Site name.
        case: Case number of the paper (0 for a user site).
        description: One paragraph on what the site models.
        setups: Every setup position of the site.
        case_setups: Ids of the setups the case uses.
        container_size: Container (module) size along x, y, z [m]; its yaw is the site's x axis.
        container_mass: The container's mass [kg] (``[container] mass_kg``), what the crane lifts.
        box_lo: Lower corners of the static obstacles as drawn (modules, walls, guardrails, stacks), ``(m, 3)``.
        box_hi: Upper corners, ``(m, 3)`` [m].
        box_kinds: Kind of each drawn box ("module", "wall", "guardrail", "timber", ...).
        merged_lo: The same obstacles merged into fewer boxes with the same union (for distances).
        merged_hi: Upper corners of the merged boxes.
        workspace_lo: Lower corner of the box the hook must stay in [m] (leaving it is DR6).
        workspace_hi: Upper corner [m].
        obs_center: Site point mapped to 0 in the observation [m].
        obs_scale: Per-axis scale of positions in the observation [m]: ``(p - obs_center) / obs_scale``.
        start_clearance: Height of the container's bottom above the ground when the episode starts [m].
        target_clearance: Range of the container bottom's height above the slot floor at the target [m].
        target_jitter: Largest horizontal offset of the target from the slot centre, per axis [m].
        min_target_clearance: Smallest clearance of the container at the target to any object [m].
        obstacle_distance: Range of the clearance from the lifted container at pick-up to the
            other two containers and to the nearest static obstacle [m] (1.2 to 27 m in section 5.1).
    """

    name: str
    case: int
    description: str
    setups: tuple[Setup, ...]
    case_setups: tuple[int, ...]
    container_size: FloatArray
    container_mass: float
    box_lo: FloatArray
    box_hi: FloatArray
    box_kinds: tuple[str, ...]
    merged_lo: FloatArray
    merged_hi: FloatArray
    workspace_lo: FloatArray
    workspace_hi: FloatArray
    obs_center: FloatArray
    obs_scale: FloatArray
    start_clearance: float
    target_clearance: tuple[float, float]
    target_jitter: float
    min_target_clearance: float
    obstacle_distance: tuple[float, float]

    def setup(self, setup_id: int) -> Setup:
        """The setup with id ``setup_id``.

        Raises:
            InvalidInputError: Naming the known ids.
        """
        for s in self.setups:
            if s.id == setup_id:
                return s
        ids = ", ".join(str(s.id) for s in self.setups)
        raise InvalidInputError(f"site {self.name!r} has no setup {setup_id!r}; its setups are {ids}")

    def __repr__(self) -> str:
        return f"LiftSite({self.name!r}, case={self.case}, setups={list(self.case_setups)}, boxes={len(self.box_lo)})"


def builtin_site(case: int) -> LiftSite:
    """The site of case ``case`` (1-4) of section 5.1, shipped in the package.

    Raises:
        InvalidInputError: If ``case`` is not 1, 2, 3 or 4.
    """
    if isinstance(case, bool) or case not in CASES:
        raise InvalidInputError(f"case must be one of 1, 2, 3, 4 (section 5.1), got {case!r}")
    path = resources.files("robocrane.env").joinpath("sites").joinpath(f"case{case}.toml")
    with resources.as_file(path) as real:
        return load_site(real)


def load_site(path: str | Path) -> LiftSite:
    """Read and validate a site file.

    Raises:
        ModelFileError: If the file is missing, not TOML, or an entry is malformed (naming the entry).
        InvalidInputError: If ``path`` is not a str or path-like object.
    """
    path = check_path(path, "site file path")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise ModelFileError(f"site file {str(path)!r} does not exist") from exc
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ModelFileError(f"site file {str(path)!r} is not readable TOML: {exc}") from exc
    return site_from_dict(data, source=path.name)


#: The keys of a site file: the top level, and each of its tables (setups and boxes are checked where read).
_SITE_KEYS = ("name", "case", "description", "case_setups", "container", "workspace", "observation", "scenarios",
              "building", "obstacles", "setups")
_TABLE_KEYS = {
    "container": ("size", "mass_kg"),
    "workspace": ("lower", "upper"),
    "observation": ("center", "scale"),
    "scenarios": ("start_clearance", "target_clearance", "target_jitter", "min_target_clearance", "obstacle_distance"),
    "building": ("origin", "module", "storeys"),
}


def site_from_dict(data: dict[str, Any], source: str = "<dict>") -> LiftSite:
    """Validate a parsed site description (the layout of the package's site files).

    Raises:
        ModelFileError: Naming the entry and what is wrong with it.
    """
    name = _text(data, "name", source)
    container = _vec(_table(data, "container", source), "size", 3, f"{source} [container]", positive=True)
    container_mass = _number(data["container"], "mass_kg", f"{source} [container]", nonnegative=True)
    workspace = _table(data, "workspace", source)
    ws_lo = _vec(workspace, "lower", 3, f"{source} [workspace]")
    ws_hi = _vec(workspace, "upper", 3, f"{source} [workspace]")
    if np.any(ws_lo >= ws_hi):
        raise ModelFileError(f"{source} [workspace]: lower {ws_lo.tolist()} must be below upper {ws_hi.tolist()}")
    obs = _table(data, "observation", source)
    obs_center = _vec(obs, "center", 3, f"{source} [observation]")
    obs_scale = _vec(obs, "scale", 3, f"{source} [observation]", positive=True)
    sc = _table(data, "scenarios", source)
    where = f"{source} [scenarios]"
    target_clearance = _pair(sc, "target_clearance", where)
    obstacle_distance = _pair(sc, "obstacle_distance", where)
    lo_list, hi_list, kinds, slot_map = _building(_table(data, "building", source), f"{source} [building]")
    for i, entry in enumerate(_list(data, "obstacles", source, required=False)):
        lo, hi = _box(entry, f"{source} obstacle {i + 1}", ("center", "size", "kind", "name"))
        lo_list.append(lo)
        hi_list.append(hi)
        kinds.append(str(entry.get("kind", "obstacle")))
    box_lo = np.array(lo_list).reshape(-1, 3)
    box_hi = np.array(hi_list).reshape(-1, 3)
    merged_lo, merged_hi = merge_boxes(box_lo, box_hi)
    setups = tuple(_setup(entry, f"{source} setup {i + 1}", slot_map)
                   for i, entry in enumerate(_list(data, "setups", source)))
    ids = [s.id for s in setups]
    if len(set(ids)) != len(ids):
        raise ModelFileError(f"{source}: setup ids must be unique, got {ids}")
    unknown = sorted(set(slot_map) - set(ids))
    if unknown:
        raise ModelFileError(f"{source} [building]: slots marked for setups {unknown} that the file does not define")
    case_setups = tuple(int(v) for v in data.get("case_setups", ids))
    for sid in case_setups:
        if sid not in ids:
            raise ModelFileError(f"{source}: case_setups names setup {sid}, which the file does not define")
        if sid not in slot_map:
            raise ModelFileError(f"{source}: setup {sid} has no target slot in the [building] map")
    case = data.get("case", 0)
    if isinstance(case, bool) or not isinstance(case, int):
        raise ModelFileError(f"{source}: case must be an integer, got {case!r}")
    check_known_keys(data, _SITE_KEYS, source)
    for key, keys in _TABLE_KEYS.items():
        check_known_keys(data[key], keys, f"{source} [{key}]")
    return LiftSite(
        name=name, case=case, description=str(data.get("description", "")), setups=setups,
        case_setups=case_setups, container_size=container, container_mass=container_mass,
        box_lo=box_lo, box_hi=box_hi, box_kinds=tuple(kinds),
        merged_lo=merged_lo, merged_hi=merged_hi, workspace_lo=ws_lo, workspace_hi=ws_hi,
        obs_center=obs_center, obs_scale=obs_scale,
        start_clearance=_number(sc, "start_clearance", where, positive=True),
        target_clearance=target_clearance,
        target_jitter=_number(sc, "target_jitter", where, nonnegative=True),
        min_target_clearance=_number(sc, "min_target_clearance", where, positive=True),
        obstacle_distance=obstacle_distance,
    )


def _building(table: dict[str, Any], where: str) -> tuple[list[Any], list[Any], list[str], dict[int, list[Any]]]:
    """Modules from the storey maps: ``X`` placed, ``.`` empty, a digit ``k`` an empty target slot of setup k."""
    origin = _vec(table, "origin", 3, where)
    module = _vec(table, "module", 3, where, positive=True)
    storeys = table.get("storeys")
    if not isinstance(storeys, list) or not storeys:
        raise ModelFileError(f"{where}: storeys must be a list of storey maps (lists of row strings)")
    lo_list: list[Any] = []
    hi_list: list[Any] = []
    kinds: list[str] = []
    slots: dict[int, list[Any]] = {}
    for level, rows in enumerate(storeys):
        if not isinstance(rows, list) or not rows or not all(isinstance(r, str) for r in rows):
            raise ModelFileError(f"{where}: storey {level + 1} must be a non-empty list of strings")
        if len({len(r) for r in rows}) != 1:
            raise ModelFileError(f"{where}: the rows of storey {level + 1} differ in length")
        for row_index, row in enumerate(rows):
            y0 = origin[1] + (len(rows) - 1 - row_index) * module[1]  # the first row is the northmost
            for col, cell in enumerate(row):
                lo = np.array([origin[0] + col * module[0], y0, origin[2] + level * module[2]])
                if cell == "X":
                    lo_list.append(lo)
                    hi_list.append(lo + module)
                    kinds.append("module")
                elif cell.isdigit():
                    slots.setdefault(int(cell), []).append(lo + np.array([module[0] / 2, module[1] / 2, 0.0]))
                elif cell != ".":
                    raise ModelFileError(f"{where}: storey {level + 1} row {row_index + 1} has {cell!r}; "
                                         "use X (module), . (empty) or a setup digit (target slot)")
    return lo_list, hi_list, kinds, slots


def _setup(entry: Any, where: str, slot_map: dict[int, list[Any]]) -> Setup:
    if not isinstance(entry, dict):
        raise ModelFileError(f"{where}: must be a table")
    sid = entry.get("id")
    if isinstance(sid, bool) or not isinstance(sid, int) or not 1 <= sid <= 9:
        raise ModelFileError(f"{where}: id must be an integer 1..9 (one digit in the building map), got {sid!r}")
    base = _table(entry, "base", where)
    pose = BasePose(_number(base, "x", where), _number(base, "y", where),
                    math.radians(_number(base, "heading_deg", where)))
    pickup = _table(entry, "pickup", where)
    p_lo = np.array([_number(pickup, "x_min", where), _number(pickup, "y_min", where)])
    p_hi = np.array([_number(pickup, "x_max", where), _number(pickup, "y_max", where)])
    if np.any(p_lo >= p_hi):
        raise ModelFileError(f"{where}: the pick-up zone needs x_min < x_max and y_min < y_max")
    carriers = [_box(c, f"{where} carrier {k + 1}", ("center", "size", "name"))
                for k, c in enumerate(_list(entry, "carrier", where))]
    check_known_keys(entry, ("id", "name", "base", "pickup", "carrier"), where)
    check_known_keys(base, ("x", "y", "heading_deg"), f"{where} base")
    check_known_keys(pickup, ("x_min", "x_max", "y_min", "y_max"), f"{where} pickup")
    c_lo = np.array([c[0] for c in carriers]).reshape(-1, 3)
    c_hi = np.array([c[1] for c in carriers]).reshape(-1, 3)
    slots = np.array(slot_map.get(sid, []), dtype=np.float64).reshape(-1, 3)
    return Setup(id=sid, name=str(entry.get("name", "")), base=pose, carrier_lo=c_lo, carrier_hi=c_hi,
                 pickup_lo=p_lo, pickup_hi=p_hi, slots=slots)


def _box(entry: Any, where: str, keys: tuple[str, ...]) -> tuple[FloatArray, FloatArray]:
    if not isinstance(entry, dict):
        raise ModelFileError(f"{where}: must be a table with center and size")
    center = _vec(entry, "center", 3, where)
    size = _vec(entry, "size", 3, where, positive=True)
    check_known_keys(entry, keys, where)
    return center - size / 2, center + size / 2


def _table(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    value = data.get(key)
    if not isinstance(value, dict):
        raise ModelFileError(f"{where}: missing [{key}] table")
    return value


def _list(data: dict[str, Any], key: str, where: str, *, required: bool = True) -> list[Any]:
    value = data.get(key, None if required else [])
    if not isinstance(value, list) or (required and not value):
        raise ModelFileError(f"{where}: missing [[{key}]] entries")
    return value


def _text(data: dict[str, Any], key: str, where: str) -> str:
    value = data.get(key)
    if not isinstance(value, str) or not value:
        raise ModelFileError(f"{where}: missing {key} (a string)")
    return value


def _number(table: dict[str, Any], key: str, where: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    value = table.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ModelFileError(f"{where}: {key} must be a finite number, got {value!r}")
    if positive and value <= 0 or nonnegative and value < 0:
        raise ModelFileError(f"{where}: {key} must be {'positive' if positive else 'non-negative'}, got {value}")
    return float(value)


def _vec(table: dict[str, Any], key: str, size: int, where: str, *, positive: bool = False) -> FloatArray:
    value = table.get(key)
    if not isinstance(value, list) or len(value) != size:
        raise ModelFileError(f"{where}: {key} must be a list of {size} numbers, got {value!r}")
    arr = np.array([_number({key: v}, key, where) for v in value])
    if positive and np.any(arr <= 0):
        raise ModelFileError(f"{where}: {key} must be positive, got {arr.tolist()}")
    return arr


def _pair(table: dict[str, Any], key: str, where: str) -> tuple[float, float]:
    lo, hi = _vec(table, key, 2, where).tolist()
    if not 0 <= lo <= hi:
        raise ModelFileError(f"{where}: {key} must be [low, high] with 0 <= low <= high, got [{lo}, {hi}]")
    return float(lo), float(hi)
