"""Reading camera and site TOML files; every problem becomes one :class:`ModelFileError` naming the entry.

Layouts (see docs/localization.md and ``examples/site.toml``)::

    [camera]                       # a camera file; in a site file: [setups.camera]
    fx = 900.0                     # [px]; or K = [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]
    fy = 900.0
    cx = 640.0
    cy = 360.0
    skew = 0.0                     # optional
    width = 1280                   # optional, with height: pixels outside are rejected
    height = 720
    position = [x, y, z]           # camera centre [m], with look_at (and optional up) or rotation
    look_at = [x, y, z]            # (camera-to-world), or instead R and t (world-to-camera, P_ex)

    name = "my site"               # a site file
    crane = "copma510"             # optional: a built-in crane or a crane TOML path relative to this file
    [[setups]]
    id = 1
    base = { x = 0.0, y = 0.0, heading_deg = 0.0 }
    zone = { x_min = 4.0, x_max = 12.0, y_min = -4.0, y_max = 4.0, z = 0.0 }
    [setups.camera]
    ...
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from robocrane._checks import check_path
from robocrane._files import check_known_keys
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.localization.camera import Camera, intrinsic_matrix
from robocrane.localization.frames import BasePose
from robocrane.localization.site import PickupZone, SetupPosition, Site

__all__ = ["camera_from_dict", "read_camera", "read_site", "site_from_dict"]


#: The keys of a [camera] table: intrinsics (K, or fx, fy, cx, cy, skew), image size, and the pose (R and t, or
#: position with look_at or rotation, and up).
_CAMERA_KEYS = ("K", "fx", "fy", "cx", "cy", "skew", "width", "height", "R", "t", "position", "look_at", "rotation",
                "up")


def _load_toml(path: Path, what: str) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError as exc:
        raise ModelFileError(f"{what} file not found: {path}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"cannot read {what} file {path}: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"{what} file {path} is not valid TOML: {exc}") from exc


def _number(table: dict[str, Any], key: str, where: str, default: float | None = None) -> float:
    if key not in table:
        if default is not None:
            return default
        raise ModelFileError(f"{where}: missing key {key!r}")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ModelFileError(f"{where}: {key} must be a finite number, got {value!r}")
    return float(value)


def _table(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    value = data.get(key)
    if not isinstance(value, dict):
        raise ModelFileError(f"{where}: missing table [{key}]")
    return value


def _image_size(data: dict[str, Any], where: str) -> tuple[int, int] | None:
    if "width" not in data and "height" not in data:
        return None
    size = (data.get("width"), data.get("height"))
    if not all(isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in size):
        raise ModelFileError(f"{where}: width and height must both be given as positive whole pixels, got {size}")
    return (int(size[0]), int(size[1]))  # type: ignore[arg-type]


def camera_from_dict(data: dict[str, Any], where: str = "<camera>") -> Camera:
    """A :class:`Camera` from a parsed ``[camera]`` table.

    Raises:
        ModelFileError: Naming ``where`` and the offending key (a non-rotation matrix included).
        InvalidInputError: If ``data`` is not a dict.
    """
    if not isinstance(data, dict):
        raise InvalidInputError(f"data must be a dict (a parsed [camera] table), got {data!r}")
    check_known_keys(data, _CAMERA_KEYS, where)
    try:
        if "K" in data:
            K = data["K"]
        else:
            fx, fy, cx, cy = (_number(data, k, where) for k in ("fx", "fy", "cx", "cy"))
            K = intrinsic_matrix(fx, fy, cx, cy, _number(data, "skew", where, 0.0))
        size = _image_size(data, where)
        if "R" in data or "t" in data:
            if "R" not in data or "t" not in data or "position" in data:
                raise ModelFileError(f"{where}: give R and t together (world-to-camera), without position")
            return Camera(K, data["R"], data["t"], size)
        if "position" not in data:
            raise ModelFileError(f"{where}: missing the pose: position with look_at or rotation, or R and t")
        return Camera.from_pose(K, data["position"], rotation=data.get("rotation"), look_at=data.get("look_at"),
                                up=data.get("up", (0.0, 0.0, 1.0)), image_size=size)
    except InvalidInputError as exc:
        raise ModelFileError(f"{where}: {exc}") from exc


def read_camera(path: str | Path) -> Camera:
    """Read a camera TOML file with a ``[camera]`` table.

    Raises:
        ModelFileError: When the file is missing, not TOML, or its camera is malformed.
        InvalidInputError: If ``path`` is not a str or os.PathLike.
    """
    path = check_path(path, "camera file path")
    data = _load_toml(path, "camera")
    table = _table(data, "camera", str(path))
    check_known_keys(data, ("camera",), str(path))
    return camera_from_dict(table, f"{path} [camera]")


def _setup_from_dict(entry: Any, where: str) -> SetupPosition:
    if not isinstance(entry, dict):
        raise ModelFileError(f"{where}: must be a table")
    setup_id = entry.get("id")
    if not isinstance(setup_id, int) or isinstance(setup_id, bool):
        raise ModelFileError(f"{where}: id must be a whole number, got {setup_id!r}")
    where = f"{where} (id {setup_id})"
    base = _table(entry, "base", where)
    zone = _table(entry, "zone", where)
    _table(entry, "camera", where)  # (required: missing before unknown)
    check_known_keys(entry, ("id", "name", "base", "zone", "camera"), where)
    check_known_keys(base, ("x", "y", "heading_deg"), f"{where} base")
    check_known_keys(zone, ("x_min", "x_max", "y_min", "y_max", "z"), f"{where} zone")
    try:
        pose = BasePose(_number(base, "x", f"{where} base"), _number(base, "y", f"{where} base"),
                        math.radians(_number(base, "heading_deg", f"{where} base")))
        x_min, x_max, y_min, y_max = (_number(zone, k, f"{where} zone") for k in ("x_min", "x_max", "y_min", "y_max"))
        pickup = PickupZone(x_min, x_max, y_min, y_max, _number(zone, "z", f"{where} zone", 0.0))
    except InvalidInputError as exc:
        raise ModelFileError(f"{where}: {exc}") from exc
    camera = camera_from_dict(_table(entry, "camera", where), f"{where} camera")
    name = entry.get("name", "")
    if not isinstance(name, str):
        raise ModelFileError(f"{where}: name must be a string, got {name!r}")
    return SetupPosition(setup_id, pose, pickup, camera, name)


def _crane_from_reference(reference: Any, base_dir: Path, where: str) -> Any:
    from robocrane.kinematics.crane import Crane
    from robocrane.kinematics.crane_file import builtin_path

    if not isinstance(reference, str) or not reference:
        raise ModelFileError(f"{where}: crane must be a built-in crane name or a file path, got {reference!r}")
    builtin = builtin_path(reference)
    path = builtin if "/" not in reference and builtin.is_file() else base_dir / reference
    if not path.is_file():
        raise ModelFileError(f"{where}: crane {reference!r} is neither a built-in crane nor a file ({path})")
    return Crane.from_file(path)


def site_from_dict(data: dict[str, Any], source: str = "<site>", base_dir: Path | None = None) -> Site:
    """A :class:`Site` from a parsed site file.

    Raises:
        ModelFileError: Naming ``source``, the setup and the offending key.
        InvalidInputError: If ``data`` is not a dict.
    """
    if not isinstance(data, dict):
        raise InvalidInputError(f"data must be a dict (a parsed site file), got {data!r}")
    setups = data.get("setups")
    if not isinstance(setups, list) or not setups:
        raise ModelFileError(f"{source}: missing [[setups]] entries (one per crane setup position)")
    check_known_keys(data, ("name", "crane", "setups", "container"), source)
    positions = [_setup_from_dict(entry, f"{source} setup #{i + 1}") for i, entry in enumerate(setups)]
    ids = [p.id for p in positions]
    if len(set(ids)) != len(ids):
        raise ModelFileError(f"{source}: setup ids must be unique, got {ids}")
    crane = None
    if "crane" in data:
        crane = _crane_from_reference(data["crane"], base_dir or Path("."), source)
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str):
        raise ModelFileError(f"{source}: name must be a string, got {name!r}")
    return Site(positions, crane, name, _container_mass(data, source))


def _container_mass(data: dict[str, Any], source: str) -> float | None:
    """The optional ``[container] mass_kg`` [kg]: finite and non-negative."""
    if "container" not in data:
        return None
    table = data["container"]
    where = f"{source} [container]"
    if not isinstance(table, dict):
        raise ModelFileError(f"{source}: container must be a table with mass_kg")
    check_known_keys(table, ("mass_kg",), where)
    mass = table.get("mass_kg")
    if isinstance(mass, bool) or not isinstance(mass, (int, float)) or not math.isfinite(mass) or mass < 0:
        raise ModelFileError(f"{where}: mass_kg must be a finite non-negative number of kilograms, got {mass!r}")
    return float(mass)


def read_site(path: str | Path) -> Site:
    """Read and validate a site TOML file.

    Raises:
        ModelFileError: When the file is missing, not TOML, or an entry is malformed.
        InvalidInputError: If ``path`` is not a str or os.PathLike.
    """
    path = check_path(path, "site file path")
    return site_from_dict(_load_toml(path, "site"), str(path), path.parent)
