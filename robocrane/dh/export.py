"""Export a DH chain as URDF (written through yourdfpy) and as a ``pinocchio.Model``.

Each Craig link becomes one URDF joint whose origin is the link transform at q = 0 and whose axis is
z: since ``RotZ(theta0 + q)`` and ``TransZ(d0 + q)`` commute with the fixed ``RotZ(theta0) TransZ(d0)``,
``T_i(q) = T_i(0) RotZ(q)`` (revolute) or ``T_i(0) TransZ(q)`` (prismatic). The base and tool transforms
become fixed joints ``world -> link0`` and ``link_n -> <end_frame>``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import check_path
from robocrane._files import output_file
from robocrane.dh.chain import DHChain
from robocrane.dh.transforms import craig_transform
from robocrane.errors import BackendUnavailableError

#: Placeholder effort [N or N m] and velocity [rad/s or m/s] limits: URDF requires them, kinematics ignores them.
URDF_EFFORT = 1.0e6
URDF_VELOCITY = 10.0
#: Stand-in for an infinite joint limit, since URDF revolute and prismatic joints need finite bounds.
UNBOUNDED_LIMIT = 1.0e4


def _finite(value: float) -> float:
    return value if math.isfinite(value) else math.copysign(UNBOUNDED_LIMIT, value)


def to_urdf_string(chain: DHChain) -> str:
    """The URDF text of ``chain``: one joint per DH row, base and tool as fixed joints.

    Raises:
        BackendUnavailableError: If yourdfpy is not installed.
    """
    try:
        import yourdfpy
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise BackendUnavailableError("URDF export needs yourdfpy: pip install yourdfpy") from exc
    links = [yourdfpy.Link(name="world"), yourdfpy.Link(name="link0")]
    joints = [yourdfpy.Joint(name="base_fixed", type="fixed", parent="world", child="link0",
                             origin=np.array(chain.base))]
    for i, link in enumerate(chain.links, start=1):
        links.append(yourdfpy.Link(name=f"link{i}"))
        origin = np.asarray(craig_transform(link.alpha, link.a, link.theta, link.d))
        limit = None
        if link.is_movable:
            limit = yourdfpy.Limit(effort=URDF_EFFORT, velocity=URDF_VELOCITY,
                                   lower=_finite(link.lower), upper=_finite(link.upper))
        joints.append(yourdfpy.Joint(name=link.name, type=link.joint, parent=f"link{i - 1}",
                                     child=f"link{i}", origin=origin,
                                     axis=np.array([0.0, 0.0, 1.0]) if link.is_movable else None, limit=limit))
    links.append(yourdfpy.Link(name=chain.end_frame))
    joints.append(yourdfpy.Joint(name=f"{chain.end_frame}_fixed", type="fixed",
                                 parent=f"link{len(chain.links)}", child=chain.end_frame,
                                 origin=np.array(chain.tool)))
    robot = yourdfpy.Robot(name=chain.name, links=links, joints=joints)
    urdf = yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    from xml.dom import minidom

    text = urdf.write_xml_string()  # one line: yourdfpy drops the pretty_print it is given
    return str(minidom.parseString(text).toprettyxml(indent="  "))


def to_urdf(chain: DHChain, path: str | Path) -> Path:
    """Write the URDF of ``chain`` to ``path`` and return the path.

    Raises:
        InvalidInputError: When ``path`` is not a str or path-like object.
        ModelFileError: When the file cannot be written.
    """
    path = check_path(path, "URDF path")
    text = to_urdf_string(chain)
    with output_file(path, "URDF") as temporary:
        temporary.write_text(text)
    return Path(path)


def to_pinocchio(chain: DHChain) -> Any:
    """A ``pinocchio.Model`` of ``chain`` built from its URDF; the tool frame is named ``chain.end_frame``.

    Pinocchio's configuration vector equals ``q`` (one revolute or prismatic joint per movable row,
    in table order), and its position limits are the chain's limits (unbounded ones as +-1e4).

    Raises:
        BackendUnavailableError: If Pinocchio (package ``pin``) is not installed.
    """
    try:
        import pinocchio as pin
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise BackendUnavailableError("the Pinocchio export needs Pinocchio: pip install pin") from exc
    model = pin.buildModelFromXML(to_urdf_string(chain))
    model.name = chain.name
    return model
