"""The crane's drawn parts sit where the kinematics put the links: hand-computed poses and the closed-form FK."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("meshcat")

from robocrane.viewer.body import BOOM_HALF_WIDTH_M, MIN_LENGTH_M, crane_parts, part_poses  # noqa: E402

NAMES = [p.name for p in crane_parts()]
C45 = math.cos(math.pi / 4)


def _axis(pose: np.ndarray, scale: np.ndarray, shape: str) -> tuple[np.ndarray, np.ndarray]:
    """The two ends of a part's long axis (z for the telescopes, x for the inner boom, the cylinder's y)."""
    i = {"box_x": 0, "box_z": 2, "cylinder": 1}[shape]
    half = pose[:3, i] * scale[i] / 2
    return pose[:3, 3] - half, pose[:3, 3] + half


def test_home_pose_by_hand(crane) -> None:
    # Home: theta = (0, -45, 45) deg, d4 = 3.2 m: the inner boom 45 deg up, the outer boom vertical.
    poses, scales = part_poses(crane, crane.home)
    knuckle = np.array([5.6 * C45, 0.0, 3.0 + 5.6 * C45])
    turret = NAMES.index("turret")
    np.testing.assert_allclose(_axis(poses[turret], scales[turret], "cylinder"), [[0, 0, 0], [0, 0, 3.0]],
                               atol=1e-12)
    inner = NAMES.index("inner_boom")
    np.testing.assert_allclose(_axis(poses[inner], scales[inner], "box_x"), [[0, 0, 3.0], knuckle], atol=1e-12)
    np.testing.assert_allclose(scales[inner], [5.6, 2 * BOOM_HALF_WIDTH_M, 2 * BOOM_HALF_WIDTH_M])
    tele1 = NAMES.index("tele1")
    np.testing.assert_allclose(_axis(poses[tele1], scales[tele1], "box_z"), [knuckle, knuckle + [0, 0, 3.2]],
                               atol=1e-12)
    for k in ("tele2", "tele3", "tele4"):  # retracted: drawn MIN_LENGTH_M long, centred on the tip
        i = NAMES.index(k)
        assert scales[i, 2] == MIN_LENGTH_M
        np.testing.assert_allclose(poses[i, :3, 3], knuckle + [0, 0, 3.2], atol=1e-12)


def test_booms_join_and_end_at_the_closed_form_tip(crane, rng) -> None:
    q = crane.random_configurations(50, rng)
    q[:, 4:] = np.maximum(q[:, 4:], 0.01)  # every telescope drawn at its true length
    poses, scales = part_poses(crane, q)
    tips = crane.position(q)  # equations 3-6, not the chain frames the parts are built from
    for n in range(len(q)):
        inner = _axis(poses[n, NAMES.index("inner_boom")], scales[n, NAMES.index("inner_boom")], "box_x")
        previous_end = inner[1]
        np.testing.assert_allclose(inner[0], [0.0, 0.0, crane.l1], atol=1e-12)
        for j, k in enumerate(("tele1", "tele2", "tele3", "tele4")):
            start, end = _axis(poses[n, NAMES.index(k)], scales[n, NAMES.index(k)], "box_z")
            np.testing.assert_allclose(start, previous_end, atol=1e-9)
            assert np.linalg.norm(end - start) == pytest.approx(q[n, 3 + j], abs=1e-12)
            previous_end = end
        np.testing.assert_allclose(previous_end, tips[n], atol=1e-9)
        rotations = poses[n, :, :3, :3]
        np.testing.assert_allclose(rotations @ rotations.transpose(0, 2, 1), np.broadcast_to(np.eye(3), (7, 3, 3)),
                                   atol=1e-12)  # rigid: the sizes live in the scales only
