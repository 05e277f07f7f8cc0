"""dh/export.py on generic chains: URDF joints, limits and placeholders, Pinocchio poses against a hand pose.

The crane's own export is tested in tests/kinematics/test_export.py; these use chains the crane lacks
(a fixed row, a twisted slide with an angle offset, unbounded joints, a base and a tool).
"""

from __future__ import annotations

import math
import sys
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from robocrane.dh import DHChain, DHLink
from robocrane.dh.export import UNBOUNDED_LIMIT, URDF_EFFORT, URDF_VELOCITY, to_pinocchio, to_urdf, to_urdf_string
from robocrane.dh.transforms import rot_z, translation
from robocrane.errors import BackendUnavailableError, InvalidInputError, ModelFileError

pin = pytest.importorskip("pinocchio")

LIFT0, OFFSET = 0.9, 0.3


def cylindrical() -> DHChain:
    """Slew (unbounded), lift along z, a fixed bracket, and a radial slide along the slewed y axis."""
    return DHChain([DHLink(0.0, 0.0, 0.0, 0.0, "revolute", name="slew"),
                    DHLink(0.0, 0.0, 0.0, LIFT0, "prismatic", 0.0, 2.0, name="lift"),
                    DHLink(0.0, 0.0, 0.0, 0.0, "fixed", name="bracket"),
                    DHLink(-math.pi / 2, 0.0, OFFSET, 0.0, "prismatic", 0.1, math.inf, name="reach")],
                   base=translation(1.0, 2.0, 0.0), tool=translation(0.0, 0.0, 0.25), name="cyl", end_frame="gripper")


def by_hand(q: np.ndarray) -> np.ndarray:
    """The gripper pose from the geometry: base, slew about z, lift, slide along (-sin, cos, 0), tool along it."""
    slew, lift, reach = q
    c, s = math.cos(slew), math.sin(slew)
    pose = np.eye(4)
    rot_slew = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    twist = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # RotX(-90 deg)
    co, so = math.cos(OFFSET), math.sin(OFFSET)
    pose[:3, :3] = rot_slew @ twist @ np.array([[co, -so, 0.0], [so, co, 0.0], [0.0, 0.0, 1.0]])
    pose[:3, 3] = [1.0 - (reach + 0.25) * s, 2.0 + (reach + 0.25) * c, LIFT0 + lift]
    return pose


def joints() -> dict[str, ElementTree.Element]:
    root = ElementTree.fromstring(to_urdf_string(cylindrical()))
    assert root.get("name") == "cyl"
    return {j.get("name", ""): j for j in root.iter("joint")}


def test_every_row_is_one_joint_between_the_base_and_tool_fixed_joints():
    found = joints()
    assert list(found) == ["base_fixed", "slew", "lift", "bracket", "reach", "gripper_fixed"]
    assert [found[n].get("type") for n in found] == ["fixed", "revolute", "prismatic", "fixed", "prismatic", "fixed"]
    assert [(found[n].find("parent").get("link"), found[n].find("child").get("link")) for n in found] == [  # type: ignore[union-attr]
        ("world", "link0"), ("link0", "link1"), ("link1", "link2"), ("link2", "link3"), ("link3", "link4"),
        ("link4", "gripper")]


def test_limits_placeholders_and_unbounded_joints():
    found = joints()
    expected = {"slew": (-UNBOUNDED_LIMIT, UNBOUNDED_LIMIT), "lift": (0.0, 2.0), "reach": (0.1, UNBOUNDED_LIMIT)}
    for name, (lower, upper) in expected.items():
        limit = found[name].find("limit")
        assert limit is not None
        assert (float(limit.get("lower", "nan")), float(limit.get("upper", "nan"))) == (lower, upper)
        assert (float(limit.get("effort", "nan")), float(limit.get("velocity", "nan"))) == (URDF_EFFORT, URDF_VELOCITY)
        assert found[name].find("axis").get("xyz").split() == ["0.0", "0.0", "1.0"]  # type: ignore[union-attr]
    assert found["bracket"].find("limit") is None and found["bracket"].find("axis") is None


def test_the_joint_origins_are_the_rows_at_zero():
    origin = joints()["lift"].find("origin")
    assert origin is not None
    assert [float(v) for v in origin.get("xyz", "").split()] == [0.0, 0.0, LIFT0]
    reach = joints()["reach"].find("origin")
    assert reach is not None
    # RotX(-90 deg) RotZ(offset) = RotY(offset) RotX(-90 deg) (RotX(-90 deg) turns z into y), which in
    # URDF's fixed-axis roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) is roll -90 deg, pitch offset.
    np.testing.assert_allclose([float(v) for v in reach.get("rpy", "").split()], [-math.pi / 2, OFFSET, 0.0],
                               atol=1e-12)


@pytest.mark.parametrize("q", [(0.0, 0.0, 0.1), (0.8, 1.5, 2.0), (-2.9, 0.3, 40.0)])
def test_pinocchio_model_poses_equal_the_hand_pose(q):
    model = to_pinocchio(cylindrical())
    assert model.name == "cyl" and model.nq == 3
    np.testing.assert_allclose(model.lowerPositionLimit, [-UNBOUNDED_LIMIT, 0.0, 0.1])
    np.testing.assert_allclose(model.upperPositionLimit, [UNBOUNDED_LIMIT, 2.0, UNBOUNDED_LIMIT])
    data = model.createData()
    pin.forwardKinematics(model, data, np.array(q))
    pose = pin.updateFramePlacement(model, data, model.getFrameId("gripper")).homogeneous
    np.testing.assert_allclose(pose, by_hand(np.array(q)), atol=1e-12)
    np.testing.assert_allclose(cylindrical().fk(q), by_hand(np.array(q)), atol=1e-12)


def test_to_urdf_writes_the_string_and_refuses_a_non_path(tmp_path):
    chain = DHChain([DHLink(0.0, 0.0, 0.0, 0.0, "revolute", -1.0, 1.0)], base=rot_z(0.1))
    written = to_urdf(chain, tmp_path / "one.urdf")
    assert written.read_text() == to_urdf_string(chain)
    with pytest.raises(InvalidInputError, match="URDF path must be a str or path-like object"):
        to_urdf(chain, 3)  # type: ignore[arg-type]


def test_an_unwritable_target_is_one_model_file_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("keep")
    with pytest.raises(ModelFileError, match=f"^cannot write URDF to {blocker / 'one.urdf'}"):
        to_urdf(cylindrical(), blocker / "one.urdf")
    assert blocker.read_text() == "keep"


@pytest.mark.parametrize("module, export, message", [
    ("yourdfpy", to_urdf_string, "URDF export needs yourdfpy: pip install yourdfpy"),
    ("pinocchio", to_pinocchio, "the Pinocchio export needs Pinocchio: pip install pin"),
])
def test_a_missing_backend_says_what_to_install(monkeypatch, module, export, message):
    monkeypatch.setitem(sys.modules, module, None)  # import raises ImportError
    with pytest.raises(BackendUnavailableError, match=f"^{message}$"):
        export(cylindrical())
