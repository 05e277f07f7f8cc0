"""The Craig-DH core against Pinocchio on real robots of example-robot-data whose DH tables are published.

The base and tool transforms between the published DH frames and the URDF frames were determined once by
comparing the two at q = 0 and checking that the offset stays constant over random configurations
(``test_*_offsets_are_constant`` below repeats that derivation); they are documented in docs/model.md.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.dh import DHChain, DHLink, StandardDHRow, craig_from_standard
from robocrane.dh.transforms import rot_z

pin = pytest.importorskip("pinocchio")
erd = pytest.importorskip("example_robot_data")

# Universal Robots UR5, standard (distal) DH table as published by Universal Robots:
# d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 [m],
# alpha = [pi/2, 0, 0, pi/2, -pi/2, 0] [rad], all theta offsets 0.
UR5_D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
UR5_A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
UR5_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
#: Derived: the URDF's world/base_link is the DH base frame turned by pi about z (UR's "base" frame is the DH one).
UR5_BASE = rot_z(math.pi)
#: Derived: "tool0" is DH frame 6 itself; "ee_link" has x along z6, y along -x6, z along -y6.
UR5_TOOL0 = np.eye(4)
UR5_EE_LINK = np.array([[0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])

# Franka Emika Panda, Craig (modified) DH table from Franka's documentation (alpha_{i-1}, a_{i-1}, d_i):
PANDA_ROWS = ((0.0, 0.0, 0.333), (-math.pi / 2, 0.0, 0.0), (math.pi / 2, 0.0, 0.316), (math.pi / 2, 0.0825, 0.0),
              (-math.pi / 2, -0.0825, 0.384), (math.pi / 2, 0.0, 0.0), (math.pi / 2, 0.088, 0.0))
PANDA_FLANGE_D = 0.107
#: Derived: the base is panda_link0 itself; "panda_link8" is the flange frame; "panda_hand" is turned -pi/4 about z.
PANDA_HAND = rot_z(-math.pi / 4)


def _ur5_chain(tool: np.ndarray) -> DHChain:
    rows = [StandardDHRow(0.0, d, a, alpha) for d, a, alpha in zip(UR5_D, UR5_A, UR5_ALPHA, strict=True)]
    return craig_from_standard(rows, base=UR5_BASE, tool=tool, name="ur5")


def _panda_chain(tool: np.ndarray | None = None) -> DHChain:
    links = [DHLink(alpha, a, 0.0, d) for alpha, a, d in PANDA_ROWS]
    links.append(DHLink(0.0, 0.0, 0.0, PANDA_FLANGE_D, "fixed", name="flange"))
    return DHChain(links, tool=tool, name="panda")


@pytest.fixture(scope="module")
def ur5() -> object:
    return erd.load("ur5")


@pytest.fixture(scope="module")
def panda() -> object:
    return erd.load("panda")


def _pin_frames(robot: object, frame: str, qs: np.ndarray) -> np.ndarray:
    model = robot.model  # type: ignore[attr-defined]
    data = model.createData()
    fid = model.getFrameId(frame)
    out = np.empty((len(qs), 4, 4))
    for i, q in enumerate(qs):
        full = np.zeros(model.nq)
        full[:len(q)] = q
        pin.forwardKinematics(model, data, full)
        out[i] = pin.updateFramePlacement(model, data, fid).homogeneous
    return out


@pytest.mark.parametrize(("frame", "tool"), [("tool0", UR5_TOOL0), ("ee_link", UR5_EE_LINK)])
def test_ur5_matches_pinocchio(ur5: object, frame: str, tool: np.ndarray) -> None:
    chain = _ur5_chain(tool)
    qs = np.random.default_rng(5).uniform(-math.pi, math.pi, (1000, 6))
    expected = _pin_frames(ur5, frame, qs)
    got = chain.fk(qs)
    np.testing.assert_allclose(got[:, :3, 3], expected[:, :3, 3], atol=1e-9)
    np.testing.assert_allclose(got[:, :3, :3], expected[:, :3, :3], atol=1e-9)


def test_ur5_offsets_are_constant(ur5: object) -> None:
    # Derivation of UR5_BASE and UR5_TOOL0: with the DH chain alone (no base, no tool), the URDF's tool0 is
    # B @ dh(q) @ T. The base B is the URDF's "base" frame at q = 0; T = dh(q)^-1 B^-1 pin(q) must not depend on q.
    plain = _ur5_chain(np.eye(4))
    bare = DHChain(plain.links, tool=plain.tool)  # the same chain without the base transform
    model = ur5.model  # type: ignore[attr-defined]
    base = _pin_frames(ur5, "base", np.zeros((1, 6)))[0]
    np.testing.assert_allclose(base, UR5_BASE, atol=1e-12)
    qs = np.random.default_rng(6).uniform(-math.pi, math.pi, (50, 6))
    offsets = np.linalg.inv(bare.fk(qs)) @ np.linalg.inv(base) @ _pin_frames(ur5, "tool0", qs)
    np.testing.assert_allclose(offsets, np.broadcast_to(UR5_TOOL0, offsets.shape), atol=1e-9)
    assert model.nq == 6


def test_panda_matches_pinocchio(panda: object) -> None:
    qs = np.random.default_rng(7).uniform(-2.5, 2.5, (1000, 7))
    for frame, tool in (("panda_link8", None), ("panda_hand", PANDA_HAND)):
        got = _panda_chain(tool).fk(qs)
        expected = _pin_frames(panda, frame, qs)
        np.testing.assert_allclose(got[:, :3, 3], expected[:, :3, 3], atol=1e-9)
        np.testing.assert_allclose(got[:, :3, :3], expected[:, :3, :3], atol=1e-9)


def test_panda_offsets_are_constant(panda: object) -> None:
    # Derivation: with base = identity, panda_link8^-1-offsets to the DH flange frame are constant (identity).
    qs = np.random.default_rng(8).uniform(-2.5, 2.5, (50, 7))
    flange = _panda_chain().fk(qs)
    for frame, tool in (("panda_link8", np.eye(4)), ("panda_hand", PANDA_HAND)):
        offsets = np.linalg.inv(flange) @ _pin_frames(panda, frame, qs)
        np.testing.assert_allclose(offsets, np.broadcast_to(tool, offsets.shape), atol=1e-12)


def test_a_wrong_dh_value_is_detected(ur5: object) -> None:
    # The comparison can fail: a 1 mm error in d4 shows up far above the tolerance.
    rows = [StandardDHRow(0.0, d + (1e-3 if i == 3 else 0.0), a, alpha)
            for i, (d, a, alpha) in enumerate(zip(UR5_D, UR5_A, UR5_ALPHA, strict=True))]
    chain = craig_from_standard(rows, base=UR5_BASE, name="ur5-wrong")
    qs = np.random.default_rng(9).uniform(-math.pi, math.pi, (20, 6))
    assert np.abs(chain.fk(qs)[:, :3, 3] - _pin_frames(ur5, "tool0", qs)[:, :3, 3]).max() > 5e-4
