"""ChainKernel (the column-update FK behind DHChain.fk) against poses derived by hand.

The references are written from geometry, not from equation 1's matrices: a planar two-link arm with a
tool offset (x = l1 cos q1 + (l2 + t) cos(q1 + q2)), and a cylindrical robot (slew, lift, radial slide
along the slewed y axis) whose orientation is RotZ(q1) RotX(-90 deg) RotZ(offset), each elementary
rotation written out below. One configuration (Python floats) and batches (numpy blocks, across the
BLOCK boundary) must both match.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.dh import DHLink
from robocrane.dh.kernel import BLOCK, ChainKernel

L1, L2, TOOL = 0.7, 0.45, 0.12
LIFT0, OFFSET = 0.9, 0.3


def rz(t: float) -> np.ndarray:
    return np.array([[math.cos(t), -math.sin(t), 0.0], [math.sin(t), math.cos(t), 0.0], [0.0, 0.0, 1.0]])


def rx(t: float) -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0], [0.0, math.cos(t), -math.sin(t)], [0.0, math.sin(t), math.cos(t)]])


def planar() -> ChainKernel:
    links = [DHLink(0.0, 0.0, 0.0, 0.0, "revolute"), DHLink(0.0, L1, 0.0, 0.0, "revolute"),
             DHLink(0.0, L2, 0.0, 0.0, "fixed")]
    tool = np.eye(4)
    tool[0, 3] = TOOL
    return ChainKernel(links, np.eye(4), tool)


def planar_by_hand(q1: float, q2: float) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = rz(q1 + q2)
    pose[:3, 3] = [L1 * math.cos(q1) + (L2 + TOOL) * math.cos(q1 + q2),
                   L1 * math.sin(q1) + (L2 + TOOL) * math.sin(q1 + q2), 0.0]
    return pose


def cylindrical(base: np.ndarray) -> ChainKernel:
    links = [DHLink(0.0, 0.0, 0.0, 0.0, "revolute"), DHLink(0.0, 0.0, 0.0, LIFT0, "prismatic"),
             DHLink(-math.pi / 2, 0.0, OFFSET, 0.0, "prismatic")]
    return ChainKernel(links, base, np.eye(4))


def cylindrical_by_hand(q: np.ndarray, base: np.ndarray) -> np.ndarray:
    slew, lift, reach = q
    pose = np.eye(4)
    pose[:3, :3] = rz(slew) @ rx(-math.pi / 2) @ rz(OFFSET)
    # The slide's axis is z after RotX(-90 deg): the slewed y axis (-sin q1, cos q1, 0).
    pose[:3, 3] = [-reach * math.sin(slew), reach * math.cos(slew), LIFT0 + lift]
    return base @ pose


BASE = np.eye(4)
BASE[:3, :3] = rz(0.4)
BASE[:3, 3] = [1.0, -2.0, 0.5]


@pytest.mark.parametrize("q", [(0.0, 0.0), (math.pi / 2, 0.0), (0.3, -1.1), (-2.5, 2.0)])
def test_planar_arm_with_a_tool(q):
    kernel = planar()
    expected = planar_by_hand(*q)
    np.testing.assert_allclose(kernel.fk_single(list(q)), expected, atol=1e-15)
    np.testing.assert_allclose(kernel.fk_batch(np.array([q]))[0], expected, atol=1e-15)


@pytest.mark.parametrize("q", [(0.0, 0.0, 0.0), (0.5, 0.2, 1.3), (-3.0, -0.4, 0.01)])
@pytest.mark.parametrize("base", [np.eye(4), BASE], ids=["identity-base", "moved-base"])
def test_cylindrical_robot_with_a_twist_a_slide_offset_and_a_base(q, base):
    kernel = cylindrical(base)
    expected = cylindrical_by_hand(np.array(q), base)
    np.testing.assert_allclose(kernel.fk_single(list(q)), expected, atol=1e-15)
    np.testing.assert_allclose(kernel.fk_batch(np.array([q]))[0], expected, atol=1e-15)


def test_a_fixed_link_with_an_angle_and_an_offset_in_batches(rng):
    # A fixed row with theta and d (the batch's constant rotation and offset) between two joints.
    links = [DHLink(0.0, 0.0, 0.0, 0.0, "revolute"), DHLink(0.0, 0.5, math.pi / 2, 0.2, "fixed"),
             DHLink(0.0, 0.3, 0.0, 0.0, "revolute")]
    kernel = ChainKernel(links, np.eye(4), np.eye(4))
    for q1, q2 in rng.uniform(-3.0, 3.0, (20, 2)):
        expected = np.eye(4)
        expected[:3, :3] = rz(q1 + math.pi / 2 + q2)
        expected[:3, 3] = [0.5 * math.cos(q1) + 0.3 * math.cos(q1 + math.pi / 2),
                           0.5 * math.sin(q1) + 0.3 * math.sin(q1 + math.pi / 2), 0.2]
        np.testing.assert_allclose(kernel.fk_single([q1, q2]), expected, atol=1e-15)
        np.testing.assert_allclose(kernel.fk_batch(np.array([[q1, q2]]))[0], expected, atol=1e-15)


def test_batches_across_the_block_boundary_equal_one_configuration_at_a_time(rng):
    kernel = cylindrical(BASE)
    q = rng.uniform(-1.0, 1.0, (BLOCK + 3, 3))
    out = kernel.fk_batch(q)
    assert out.shape == (BLOCK + 3, 4, 4)
    for i in (0, BLOCK - 1, BLOCK, BLOCK + 2):
        np.testing.assert_allclose(out[i], cylindrical_by_hand(q[i], BASE), atol=1e-14)
        np.testing.assert_allclose(out[i], kernel.fk_single(q[i].tolist()), atol=1e-15)
    np.testing.assert_array_equal(out[:, 3], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (BLOCK + 3, 4)))


def test_an_empty_batch():
    assert planar().fk_batch(np.zeros((0, 2))).shape == (0, 4, 4)


@pytest.mark.parametrize("angle", [1e-9, -3e-10])
def test_angles_whose_cosine_rounds_to_one_still_rotate(angle):
    # cos(1e-9) is 1.0 in float64 but sin is not 0: skipping the rotation would lose a 1e-9 term.
    assert math.cos(angle) == 1.0 and math.sin(angle) != 0.0
    kernel = planar()
    expected = planar_by_hand(angle, 0.0)
    np.testing.assert_allclose(kernel.fk_single([angle, 0.0]), expected, rtol=0, atol=1e-18)
    # The same angle as a fixed row's constant theta, in batches.
    fixed = ChainKernel([DHLink(0.0, 0.0, angle, 0.0, "fixed"), DHLink(0.0, 1.0, 0.0, 0.0, "prismatic")],
                        np.eye(4), np.eye(4))
    pose = fixed.fk_batch(np.array([[0.5]]))[0]
    np.testing.assert_allclose(pose[:3, :3], rz(angle), rtol=0, atol=1e-18)
    assert pose[1, 0] == math.sin(angle)
