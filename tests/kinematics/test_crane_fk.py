"""Closed-form FK of the crane (equations 3-6) against the DH chain, Pinocchio, yourdfpy and hand computations."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import robocrane
from robocrane.errors import InvalidInputError, JointLimitError

DEG = math.pi / 180.0


def test_home_position_by_hand(crane: robocrane.Crane) -> None:
    # Home: inner boom raised 45 deg (theta2 = -45), outer boom vertical (theta2 + theta3 = 0), D = 3.2 m.
    # Tip radius = l3 cos 45, height = l1 + l3 sin 45 + D.
    expected = [5.6 * math.cos(math.pi / 4), 0.0, 3.0 + 5.6 * math.sin(math.pi / 4) + 3.2]
    np.testing.assert_allclose(crane.position(crane.home), expected, atol=1e-12)


@pytest.mark.parametrize(("q", "position", "boom_axis"), [
    # Inner boom horizontal, outer boom folded 90 deg outwards: everything in a line at the pivot height.
    ([0, 0, 90 * DEG, 4.0, 1.0, 0, 0], [5.6 + 5.0, 0.0, 3.0], [1.0, 0.0, 0.0]),
    # The same slewed by 90 deg: along +y.
    ([90 * DEG, 0, 90 * DEG, 3.2, 0, 0, 0], [0.0, 8.8, 3.0], [0.0, 1.0, 0.0]),
    # Inner boom raised 80 deg (theta2 = -80), outer boom vertical (theta3 = 80), all telescopes out.
    ([0, -80 * DEG, 80 * DEG, 5.8, 2.6, 2.6, 2.6], [5.6 * math.cos(80 * DEG), 0.0,
                                                   3.0 + 5.6 * math.sin(80 * DEG) + 13.6], [0.0, 0.0, 1.0]),
    # Outer boom hanging down (theta2 + theta3 = 180 deg) from a horizontal inner boom, slewed 180 deg.
    ([180 * DEG, 10 * DEG, 170 * DEG, 3.2, 0, 0, 0], [-5.6 * math.cos(10 * DEG), 0.0,
                                                    3.0 - 5.6 * math.sin(10 * DEG) - 3.2], [0.0, 0.0, -1.0]),
])
def test_poses_by_hand(crane: robocrane.Crane, q: list[float], position: list[float], boom_axis: list[float]) -> None:
    pose = crane.fk(q)
    np.testing.assert_allclose(pose[:3, 3], position, atol=1e-12)
    np.testing.assert_allclose(crane.position(q), position, atol=1e-12)
    np.testing.assert_allclose(pose[:3, 2], boom_axis, atol=1e-12)  # z of the tip frame points along the boom
    np.testing.assert_allclose(pose[:3, 1], [-math.sin(q[0]), math.cos(q[0]), 0.0], atol=1e-12)  # the luff axis


def test_closed_form_equals_chain(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    q = crane.random_configurations(5000, rng)
    np.testing.assert_allclose(crane.fk(q), crane.chain.fk(q), atol=1e-12)
    np.testing.assert_allclose(crane.fk(q), crane.chain.frames(q)[:, -1], atol=1e-12)
    np.testing.assert_allclose(crane.position(q), crane.chain.fk(q)[:, :3, 3], atol=1e-12)
    np.testing.assert_allclose(crane.fk_chain(q), crane.chain.fk(q), atol=0)


def test_closed_form_equals_pinocchio(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    pin = pytest.importorskip("pinocchio")
    model = crane.to_pinocchio()
    data = model.createData()
    fid = model.getFrameId("boom_tip")
    assert model.nq == 7 and fid < model.nframes
    q = crane.random_configurations(3000, rng)
    expected = np.empty((len(q), 4, 4))
    for i, qi in enumerate(q):
        pin.forwardKinematics(model, data, qi)
        expected[i] = pin.updateFramePlacement(model, data, fid).homogeneous
    np.testing.assert_allclose(crane.fk(q), expected, atol=1e-12)
    np.testing.assert_allclose(crane.position(q), expected[:, :3, 3], atol=1e-12)
    np.testing.assert_allclose(crane.chain.fk(q), expected, atol=1e-12)


def test_closed_form_equals_yourdfpy(crane: robocrane.Crane, rng: np.random.Generator, tmp_path: Path) -> None:
    yourdfpy = pytest.importorskip("yourdfpy")
    path = crane.to_urdf(tmp_path / "crane.urdf")
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)
    assert list(urdf.actuated_joint_names) == list(crane.joint_names)
    q = crane.random_configurations(200, rng)
    poses = crane.fk(q)
    for qi, pose in zip(q, poses, strict=True):
        urdf.update_cfg(qi)
        np.testing.assert_allclose(urdf.get_transform("boom_tip", "world"), pose, atol=1e-12)


def test_jacobian_is_the_chain_jacobian(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    q = crane.random_configurations(5, rng)
    jac = crane.jacobian(q)
    assert jac.shape == (5, 6, 7)
    h = 1e-6
    for k in range(5):
        for j in range(7):
            dq = np.zeros(7)
            dq[j] = h
            column = (crane.position(q[k] + dq) - crane.position(q[k] - dq)) / (2 * h)
            np.testing.assert_allclose(jac[k, :3, j], column, atol=1e-8)
    # The four telescopes move the tip along the same axis, the outer boom.
    np.testing.assert_allclose(jac[:, :3, 4:], np.repeat(jac[:, :3, 3:4], 3, axis=2), atol=1e-15)


@pytest.mark.parametrize("shape", [(), (1,), (5,), (2, 3), (2, 1, 4)])
def test_batched_fk_equals_a_loop(crane: robocrane.Crane, rng: np.random.Generator, shape: tuple[int, ...]) -> None:
    q = crane.random_configurations(max(1, math.prod(shape)), rng).reshape(shape + (7,))
    poses, positions = crane.fk(q), crane.position(q)
    assert poses.shape == shape + (4, 4) and positions.shape == shape + (3,)
    for idx in np.ndindex(*shape):
        qi = q[idx].tolist()
        np.testing.assert_allclose(poses[idx], crane.chain.fk(qi), atol=1e-12)
        np.testing.assert_allclose(positions[idx], crane.fk(qi)[:3, 3], atol=1e-12)


def test_long_batches_cross_blocks(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    q = crane.random_configurations(40_000, rng)  # more than two blocks of 16384 rows
    poses, positions = crane.fk(q), crane.position(q)
    for i in (0, 16383, 16384, 32767, 32768, 39_999):
        np.testing.assert_allclose(poses[i], crane.chain.fk(q[i]), atol=1e-12)
        np.testing.assert_allclose(positions[i], crane.chain.fk(q[i])[:3, 3], atol=1e-12)
    assert crane.fk(np.zeros((0, 7))).shape == (0, 4, 4)
    assert crane.position(np.zeros((0, 7))).shape == (0, 3)


@pytest.mark.parametrize("convert", [list, tuple, lambda q: np.asarray(q, dtype=np.float32).astype(np.float64),
                                     lambda q: q.reshape(1, 7)[0], lambda q: np.asfortranarray(q)])
def test_single_configuration_input_types(crane: robocrane.Crane, convert: object) -> None:
    q = np.array([0.3, -0.5, 0.9, 4.0, 0.5, 0.25, 0.125])
    expected = crane.chain.fk(q)
    value = convert(q)  # type: ignore[operator]
    np.testing.assert_allclose(crane.position(value), expected[:3, 3], atol=1e-12)
    np.testing.assert_allclose(crane.fk(value), expected, atol=1e-12)
    assert crane.position(value).dtype == np.float64 and crane.position(value).shape == (3,)
    np.testing.assert_allclose(crane.position([0, -1, 1, 3, 0, 0, 0]), crane.chain.fk([0, -1, 1, 3, 0, 0, 0])[:3, 3],
                               atol=1e-12)  # integers


def test_inputs_are_not_mutated(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    q = crane.random_configurations(10, rng)
    before = q.copy()
    crane.fk(q), crane.position(q), crane.fk(q[0]), crane.position(q[0]), crane.jacobian(q)
    np.testing.assert_array_equal(q, before)
    crane.position(crane.home)  # read-only input
    assert not crane.home.flags.writeable


BAD = [
    ([0.0] * 6, "q has 6 values but 7 are expected"),
    ([0.0] * 8, "q has 8 values but 7 are expected"),
    ([math.nan, 0, 0, 3.2, 0, 0, 0], r"non-finite value \(nan\) at index \(0,\)"),
    ([0, 0, 0, math.inf, 0, 0, 0], r"non-finite value \(inf\) at index \(3,\)"),
    ([0, 0, -math.inf, 3.2, 0, 0, 0], r"non-finite value \(-inf\) at index \(2,\)"),
    (["a", 0, 0, 3.2, 0, 0, 0], "q must be numeric"),
    ("slew", "q must be numeric"),
    (None, "q has a scalar but 7 are expected"),
    (1.5, "q has a scalar but 7 are expected"),
    ([[0, 0, 0, 3.2, 0, 0, 0], [0, 0]], "q must be numeric"),
    (np.zeros((7, 1)), "q has 1 values but 7 are expected"),
    (np.full((2, 7), math.nan), r"non-finite value \(nan\) at index \(0, 0\)"),
]


@pytest.mark.parametrize(("q", "message"), BAD)
def test_bad_input_raises_invalid_input(crane: robocrane.Crane, q: object, message: str) -> None:
    for method in (crane.fk, crane.position, crane.fk_chain, crane.jacobian, crane.check_limits):
        with pytest.raises(InvalidInputError, match=message):
            method(q)


def test_wrong_count_message_names_the_joints(crane: robocrane.Crane) -> None:
    with pytest.raises(InvalidInputError) as err:
        crane.position([0.0, -0.7, 0.7])
    assert str(err.value) == ("q has 3 values but 7 are expected: crane 'copma510' has joints "
                              "slew, luff, fold, tele1, tele2, tele3, tele4")


def test_check_limits_names_the_joint(crane: robocrane.Crane) -> None:
    q = np.array(crane.home)
    crane.check_limits(q)
    q[1] = 25 * DEG
    with pytest.raises(JointLimitError) as err:
        crane.check_limits(q)
    assert str(err.value) == "joint luff = 25 deg is above its upper limit 10 deg by 15 deg"
    q[1], q[4] = -45 * DEG, 2.75
    with pytest.raises(JointLimitError, match="joint tele2 = 2.75 m is above its upper limit 2.6 m by 0.15 m"):
        crane.check_limits(q)
    # FK itself does not enforce limits: a configuration beyond them is still computed.
    np.testing.assert_allclose(crane.position(q), crane.chain.fk(q)[:3, 3], atol=1e-12)


JOINT = st.tuples(st.floats(-7, 7), st.floats(-7, 7), st.floats(-7, 7), st.floats(0.5, 6), st.floats(0, 3),
                  st.floats(0, 3), st.floats(0, 3))


@settings(max_examples=100, deadline=None)
@given(JOINT)
def test_fk_is_rigid(q: tuple[float, ...]) -> None:
    pose = robocrane.copma510().fk(q)
    rot = pose[:3, :3]
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(rot) - 1.0) < 1e-12
    np.testing.assert_array_equal(pose[3], [0.0, 0.0, 0.0, 1.0])


@settings(max_examples=100, deadline=None)
@given(JOINT, st.integers(3, 6), st.floats(-1.0, 1.0))
def test_each_telescope_moves_the_tip_along_the_outer_boom(q: tuple[float, ...], joint: int, dq: float) -> None:
    crane = robocrane.copma510()
    frames = crane.chain.frames(q)
    knuckle, tip = frames[3, :3, 3], frames[-1, :3, 3]
    boom = (tip - knuckle) / np.linalg.norm(tip - knuckle)  # geometry: the telescopes extend away from the knuckle
    moved = np.array(q)
    moved[joint] += dq
    step = crane.position(moved) - crane.position(q)
    np.testing.assert_allclose(step, dq * frames[joint + 1, :3, 2], atol=1e-12)  # along z of its own frame
    np.testing.assert_allclose(step, dq * boom, atol=1e-12)
    np.testing.assert_allclose(crane.fk(moved)[:3, :3], crane.fk(q)[:3, :3], atol=1e-15)


def test_numpy_scalars_in_a_list_are_computed_in_float64(crane: robocrane.Crane) -> None:
    # float32 arithmetic would lose about 1e-7 relative; every single-configuration path works in float64.
    values = [np.float32(0.1), np.float32(-0.7), 0.7, np.float32(3.3), 0.1, 0.0, 0.0]
    reference = np.array([float(v) for v in values])
    for fn in (crane.position, lambda q: crane.fk(q)[:3, 3], lambda q: crane.chain.fk(q)[:3, 3]):
        np.testing.assert_allclose(fn(values), crane.chain.fk(reference)[:3, 3], atol=1e-12, rtol=0)
    obj = np.array(values, dtype=object)
    np.testing.assert_allclose(crane.position(obj), crane.chain.fk(reference)[:3, 3], atol=1e-12, rtol=0)
