"""Property tests (hypothesis) on random DH chains: rigid transforms, prismatic joints, batching."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from robocrane.dh import DHChain, DHLink

ANGLE = st.floats(-math.pi, math.pi, allow_nan=False)
LENGTH = st.floats(-2.0, 2.0, allow_nan=False)
LINK = st.builds(DHLink, alpha=ANGLE, a=LENGTH, theta=ANGLE, d=LENGTH,
                 joint=st.sampled_from(["revolute", "prismatic", "fixed"]))


@st.composite
def chain_and_q(draw: st.DrawFn, batch: tuple[int, ...] = ()) -> tuple[DHChain, np.ndarray]:
    links = draw(st.lists(LINK, min_size=1, max_size=8))
    if all(not link.is_movable for link in links):
        links.append(DHLink(0.0, 0.0, 0.0, 0.0, "prismatic"))
    chain = DHChain(links)
    values = draw(st.lists(st.floats(-4.0, 4.0, allow_nan=False), min_size=chain.dof * max(1, math.prod(batch)),
                           max_size=chain.dof * max(1, math.prod(batch))))
    return chain, np.array(values).reshape(batch + (chain.dof,))


def _assert_rigid(transforms: np.ndarray) -> None:
    rot = transforms[..., :3, :3]
    eye = np.broadcast_to(np.eye(3), rot.shape)
    np.testing.assert_allclose(np.swapaxes(rot, -1, -2) @ rot, eye, atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(rot), 1.0, atol=1e-12)
    np.testing.assert_array_equal(transforms[..., 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], transforms.shape[:-1]))


@settings(max_examples=80, deadline=None)
@given(chain_and_q(batch=(3,)))
def test_every_transform_is_rigid(case: tuple[DHChain, np.ndarray]) -> None:
    chain, q = case
    _assert_rigid(chain.fk(q))
    _assert_rigid(chain.frames(q))
    _assert_rigid(np.stack(chain.link_transforms(q)))


@settings(max_examples=80, deadline=None)
@given(chain_and_q(), st.floats(-1.0, 1.0, allow_nan=False))
def test_prismatic_joint_moves_the_tip_along_its_axis(case: tuple[DHChain, np.ndarray], dq: float) -> None:
    chain, q = case
    frames = chain.frames(q)
    before = chain.fk(q)
    movable = [i for i, link in enumerate(chain.links) if link.is_movable]
    for col, i in enumerate(movable):
        if chain.links[i].joint != "prismatic":
            continue
        moved = q.copy()
        moved[col] += dq
        after = chain.fk(moved)
        z_axis = frames[i + 1, :3, 2]  # joint i slides along z of DH frame i
        np.testing.assert_allclose(after[:3, 3] - before[:3, 3], dq * z_axis, atol=1e-12)
        np.testing.assert_allclose(after[:3, :3], before[:3, :3], atol=1e-12)


@settings(max_examples=50, deadline=None)
@given(chain_and_q(batch=(2, 3)))
def test_batched_fk_equals_a_loop(case: tuple[DHChain, np.ndarray]) -> None:
    chain, q = case
    batched = chain.fk(q)
    flat = chain.fk(q.reshape(-1, chain.dof))
    assert batched.shape == (2, 3, 4, 4) and flat.shape == (6, 4, 4)
    for idx in np.ndindex(2, 3):
        single = chain.fk(q[idx])  # 0-d batch: one configuration
        np.testing.assert_allclose(batched[idx], single, atol=1e-12)
        np.testing.assert_allclose(flat[idx[0] * 3 + idx[1]], single, atol=1e-12)
        np.testing.assert_allclose(chain.fk(q[idx][None])[0], single, atol=1e-12)  # 1-d batch of one
