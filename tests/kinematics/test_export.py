"""URDF and Pinocchio export of DH chains and of the crane: structure, limits, and FK round trips."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.dh import DHChain, DHLink
from robocrane.dh.export import UNBOUNDED_LIMIT, to_pinocchio, to_urdf, to_urdf_string
from robocrane.dh.transforms import rot_x, rot_z, translation
from robocrane.errors import ModelFileError

pin = pytest.importorskip("pinocchio")
yourdfpy = pytest.importorskip("yourdfpy")


def _mixed_chain() -> DHChain:
    return DHChain([DHLink(0.0, 0.0, 0.4, 0.5, "revolute", -2.0, 2.0, name="hip"),
                    DHLink(-math.pi / 2, 0.3, 0.0, 0.1, "prismatic", 0.0, 1.2, name="slide"),
                    DHLink(0.6, 0.2, -0.3, 0.05, "fixed", name="bracket"),
                    DHLink(math.pi / 2, 0.0, 0.0, 0.2, "revolute", name="wrist")],
                   base=translation(1.0, -0.5, 0.25) @ rot_z(0.7), tool=translation(0.0, 0.0, 0.1) @ rot_x(0.4),
                   name="mixed", end_frame="flange")


def _pin_pose(model: object, frame: str, q: np.ndarray) -> np.ndarray:
    data = model.createData()  # type: ignore[attr-defined]
    pin.forwardKinematics(model, data, q)
    return pin.updateFramePlacement(model, data, model.getFrameId(frame)).homogeneous  # type: ignore[attr-defined]


def test_crane_urdf_structure(crane: robocrane.Crane) -> None:
    root = ElementTree.fromstring(crane.to_urdf_string())
    assert root.tag == "robot" and root.get("name") == "copma510"
    joints = {j.get("name"): j for j in root.iter("joint")}
    assert list(joints) == ["base_fixed", *crane.joint_names, "boom_tip_fixed"]
    for name, kind, lo, hi in zip(crane.joint_names, crane.joint_kinds, crane.limits.lower, crane.limits.upper,
                                  strict=True):
        joint = joints[name]
        assert joint.get("type") == kind
        assert joint.find("axis").get("xyz").split() == ["0.0", "0.0", "1.0"]  # type: ignore[union-attr]
        limit = joint.find("limit")
        assert float(limit.get("lower")) == pytest.approx(lo, abs=1e-15)  # type: ignore[union-attr,arg-type]
        assert float(limit.get("upper")) == pytest.approx(hi, abs=1e-15)  # type: ignore[union-attr,arg-type]
    assert {link.get("name") for link in root.iter("link")} >= {"world", "boom_tip"}


def test_crane_pinocchio_model(crane: robocrane.Crane) -> None:
    model = crane.to_pinocchio()
    assert model.name == "copma510" and model.nq == model.nv == 7
    assert [model.names[i] for i in range(1, model.njoints)] == list(crane.joint_names)
    assert [model.joints[i].shortname() for i in range(1, model.njoints)] == ["JointModelRZ"] * 3 + ["JointModelPZ"] * 4
    np.testing.assert_allclose(model.lowerPositionLimit, crane.limits.lower, atol=1e-15)
    np.testing.assert_allclose(model.upperPositionLimit, crane.limits.upper, atol=1e-15)
    assert model.existFrame("boom_tip")
    np.testing.assert_allclose(_pin_pose(model, "boom_tip", crane.home), crane.fk(crane.home), atol=1e-12)


def test_mixed_chain_round_trips_through_urdf(tmp_path: Path) -> None:
    chain = _mixed_chain()
    model = to_pinocchio(chain)
    assert model.nq == 3 and model.existFrame("flange")
    path = to_urdf(chain, tmp_path / "mixed.urdf")
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)
    assert list(urdf.actuated_joint_names) == ["hip", "slide", "wrist"]
    assert urdf.joint_map["bracket"].type == "fixed"
    for q in np.random.default_rng(11).uniform(-1.0, 1.0, (50, 3)):
        expected = chain.fk(q)
        np.testing.assert_allclose(_pin_pose(model, "flange", q), expected, atol=1e-12)
        urdf.update_cfg(q)
        np.testing.assert_allclose(urdf.get_transform("flange", "world"), expected, atol=1e-12)


def test_unbounded_limits_are_exported_as_large_bounds() -> None:
    joint = ElementTree.fromstring(to_urdf_string(_mixed_chain())).find("joint[@name='wrist']/limit")
    assert joint is not None
    assert (float(joint.get("lower", "0")), float(joint.get("upper", "0"))) == (-UNBOUNDED_LIMIT, UNBOUNDED_LIMIT)


def test_urdf_write_errors(crane: robocrane.Crane, tmp_path: Path) -> None:
    written = crane.to_urdf(tmp_path / "crane.urdf")
    assert written == tmp_path / "crane.urdf" and written.read_text().startswith("<?xml")
    with pytest.raises(ModelFileError, match="cannot write URDF to"):
        crane.to_urdf(tmp_path / "missing-dir" / "crane.urdf")
    with pytest.raises(ModelFileError):
        crane.to_urdf(tmp_path)  # a directory
