"""Check any URDF file: strict XML, yourdfpy, the kinematic tree, the joint limits, and Pinocchio.

:func:`check_urdf` never raises for a broken file: every defect becomes a sentence in
:attr:`UrdfReport.problems`, so a caller can list them all at once. yourdfpy and Pinocchio are
imported on first use.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import tempfile
import xml.etree.ElementTree as ElementTree
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: Joint types with a position limit in URDF ([rad] for revolute, [m] for prismatic).
LIMITED_TYPES = ("revolute", "prismatic")


@dataclass(frozen=True)
class UrdfJoint:
    """One ``<joint>`` of a URDF file.

    Attributes:
        name: Joint name.
        type: URDF joint type ("revolute", "prismatic", "continuous", "fixed", ...).
        parent: Parent link name.
        child: Child link name.
        lower: Lower position limit [rad] or [m], None when the file gives none.
        upper: Upper position limit [rad] or [m], None when the file gives none.
    """

    name: str
    type: str
    parent: str
    child: str
    lower: float | None
    upper: float | None


@dataclass(frozen=True)
class UrdfReport:
    """What :func:`check_urdf` found.

    Attributes:
        path: The file checked.
        robot_name: The ``<robot name>``, or "" when it could not be read.
        links: Number of links.
        joints: Every joint, in file order.
        problems: One sentence per defect; empty when the file is sound.
        pinocchio_nq: Size of Pinocchio's configuration vector, None if Pinocchio could not build a model.
        pinocchio_nv: Size of Pinocchio's velocity vector, None if Pinocchio could not build a model.
    """

    path: Path
    robot_name: str
    links: int
    joints: tuple[UrdfJoint, ...]
    problems: tuple[str, ...]
    pinocchio_nq: int | None = None
    pinocchio_nv: int | None = None

    @property
    def ok(self) -> bool:
        """True when no problem was found."""
        return not self.problems


def check_urdf(path: str | Path) -> UrdfReport:
    """Load ``path`` with a strict XML parser, yourdfpy and Pinocchio, and list what is wrong with it.

    Checked: the file exists and is well-formed XML with a ``<robot>`` root; yourdfpy loads and
    validates it; link and joint names are unique; every joint connects declared links; the links form
    one tree (one root, one parent per link, no cycle); revolute and prismatic joints have finite
    limits with lower <= upper; Pinocchio builds a model from it.

    Args:
        path: The URDF file.

    Returns:
        A :class:`UrdfReport`; ``report.ok`` is False when any problem was found.
    """
    path = Path(path)
    if not path.is_file():
        reason = "is a directory" if path.is_dir() else "does not exist"
        return UrdfReport(path, "", 0, (), (f"{path} {reason}",))
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as exc:
        line, column = exc.position
        return UrdfReport(path, "", 0, (), (f"{path} is not well-formed XML: {_parse_message(exc)} "
                                            f"(line {line}, column {column + 1})",))
    except OSError as exc:
        return UrdfReport(path, "", 0, (), (f"cannot read {path}: {exc.strerror}",))
    if root.tag != "robot":
        return UrdfReport(path, "", 0, (), (f"{path} is XML but not URDF: the root element is <{root.tag}>, "
                                            "not <robot>",))
    robot, problems = _load_yourdfpy(path)
    if robot is None:
        return UrdfReport(path, str(root.get("name", "")), 0, (), tuple(problems))
    joints = tuple(_joint_of(j) for j in robot.joints)
    link_names = [link.name for link in robot.links]
    problems += _tree_problems(link_names, joints)
    problems += [p for joint in joints for p in _limit_problems(joint)]
    nq, nv, pin_problem = _load_pinocchio(path)
    if pin_problem:
        problems.append(pin_problem)
    return UrdfReport(path, str(robot.name or ""), len(link_names), joints, tuple(problems), nq, nv)


def _parse_message(exc: ElementTree.ParseError) -> str:
    # ElementTree appends ": line L, column C" to its message; the report states the position itself.
    return str(exc).split(": line ")[0]


def _load_yourdfpy(path: Path) -> tuple[Any, list[str]]:
    """yourdfpy's robot description (None when it cannot load the file) and its validation errors."""
    import yourdfpy

    records: list[logging.LogRecord] = []
    with _captured_log("yourdfpy", records):
        try:
            urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
        except Exception as exc:  # yourdfpy raises bare KeyError/AttributeError on bad structure
            logged = "; ".join(r.getMessage() for r in records if r.levelno >= logging.ERROR)
            detail = f"{type(exc).__name__}: {exc}" + (f" ({logged})" if logged else "")
            return None, [f"yourdfpy cannot load {path.name}: {detail}"]
        valid = urdf.validate()
    problems = [] if valid else [f"yourdfpy: {error}" for error in urdf._errors]
    return urdf.robot, problems


def _joint_of(joint: Any) -> UrdfJoint:
    limit = joint.limit
    lower = None if limit is None or limit.lower is None else float(limit.lower)
    upper = None if limit is None or limit.upper is None else float(limit.upper)
    return UrdfJoint(name=str(joint.name), type=str(joint.type), parent=str(joint.parent),
                     child=str(joint.child), lower=lower, upper=upper)


def _tree_problems(link_names: list[str], joints: tuple[UrdfJoint, ...]) -> list[str]:
    """Duplicate names, dangling references, and anything that keeps the links from being one tree."""
    problems = [f"link name {n!r} is used {link_names.count(n)} times" for n in sorted(set(link_names))
                if link_names.count(n) > 1]
    joint_names = [j.name for j in joints]
    problems += [f"joint name {n!r} is used {joint_names.count(n)} times" for n in sorted(set(joint_names))
                 if joint_names.count(n) > 1]
    declared = set(link_names)
    parent_of: dict[str, str] = {}
    for joint in joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in declared:
                problems.append(f"joint {joint.name!r} names the {role} link {link!r}, which is not declared")
        if joint.child in parent_of:
            problems.append(f"link {joint.child!r} has two parent joints ({parent_of[joint.child]!r} and "
                            f"{joint.name!r})")
        parent_of.setdefault(joint.child, joint.name)
    roots = sorted(declared - set(parent_of))
    if len(roots) != 1:
        problems.append(f"the links must form one tree with one root, found {len(roots)} roots"
                        + (f": {', '.join(roots)}" if roots else " (a cycle)"))
    elif not problems:
        children: dict[str, list[str]] = {}
        for joint in joints:
            children.setdefault(joint.parent, []).append(joint.child)
        seen, stack = set(), [roots[0]]
        while stack:
            link = stack.pop()
            seen.add(link)
            stack.extend(c for c in children.get(link, []) if c not in seen)
        unreached = sorted(declared - seen)
        if unreached:
            problems.append(f"links not connected to the root {roots[0]!r} (a cycle): {', '.join(unreached)}")
    return problems


def _limit_problems(joint: UrdfJoint) -> list[str]:
    if joint.type not in LIMITED_TYPES:
        return []
    if joint.lower is None or joint.upper is None:
        missing = [side for side, value in (("lower", joint.lower), ("upper", joint.upper)) if value is None]
        return [f"{joint.type} joint {joint.name!r} has no {' and '.join(missing)} limit"]
    unit = "rad" if joint.type == "revolute" else "m"
    if not (math.isfinite(joint.lower) and math.isfinite(joint.upper)):
        return [f"joint {joint.name!r} has a non-finite limit [{joint.lower}, {joint.upper}] {unit}"]
    if joint.lower > joint.upper:
        return [f"joint {joint.name!r} has lower limit {joint.lower:g} {unit} above its upper limit "
                f"{joint.upper:g} {unit}"]
    return []


def _load_pinocchio(path: Path) -> tuple[int | None, int | None, str]:
    """Pinocchio's (nq, nv), or (None, None, the problem) when it cannot build a model."""
    import pinocchio as pin

    with _captured_fd2() as captured:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except Exception as exc:  # Pinocchio raises ValueError/RuntimeError from C++
            error: Exception | None = exc
        else:
            error = None
    if error is None:
        return int(model.nq), int(model.nv), ""
    detail = " ".join(line.strip().removeprefix("Error:").strip() for line in captured
                      if line.strip() and not line.strip().startswith("at line "))
    return None, None, f"Pinocchio cannot build a model: {detail or error}"


@contextlib.contextmanager
def _captured_log(name: str, records: list[logging.LogRecord]) -> Iterator[None]:
    """Collect the records of logger ``name`` instead of printing them."""

    class _Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            records.append(record)

    logger = logging.getLogger(name)
    handler, propagate = _Collect(), logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


@contextlib.contextmanager
def _captured_fd2() -> Iterator[list[str]]:
    """Collect what C++ code writes to file descriptor 2 (urdfdom prints its errors there)."""
    lines: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as sink:
        saved = os.dup(2)
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            lines.extend(sink.read().decode(errors="replace").splitlines())
