"""The lean path of ``Crane.ik`` (default closed form) against the general dispatch, and the fast solver against the
vectorized one on cranes of every limit structure (issue 3, the single-solve speed target)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError
from robocrane.kinematics import batch, fast, planar

DEG = math.pi / 180.0


def _cases(crane: robocrane.Crane, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Targets (sampled reachable ones, random moves, points on the slew axis) and starts (some outside the limits)."""
    q0 = crane.random_configurations(n, rng)
    q0[: n // 8] = crane.home
    q0[n // 8: n // 4] += rng.normal(0.0, 0.4, (n // 4 - n // 8, 7))  # starts outside the limits are clipped
    tips = crane.position(crane.random_configurations(n, rng))
    half = n // 2
    tips[half:] = crane.position(crane.random_configurations(n - half, rng)) + rng.uniform(-10, 10, (n - half, 3))
    tips[:20, :2] = 0.0  # on the slew axis
    tips[20:40] *= 2.5   # mostly beyond the reach
    return tips, q0


#: name -> the crane, from the session crane and the ``crane_variant`` fixture (conftest.py)
CRANES = {
    "copma510": lambda c, v: c,
    "window -30..60": lambda c, v: c.with_outer_boom_window(-30 * DEG, 60 * DEG),
    "window from 50": lambda c, v: c.with_outer_boom_window(50 * DEG),
    "fold 120": lambda c, v: v(c, fold=(-20, 100)),
    "fold 250": lambda c, v: v(c, fold=(-120, 130)),
    "luff 200": lambda c, v: v(c, luff=(-150, 50)),
    "slew 300, luff 360": lambda c, v: v(c, slew=(-150, 150), luff=(-180, 180)),
    "no minimum extension": lambda c, v: v(c, tele1=(0.0, 5.8)),
}


@pytest.mark.parametrize("name", ["copma510", "window -30..60", "fold 250"])
def test_lean_path_equals_the_general_path(crane: robocrane.Crane, crane_variant, rng: np.random.Generator,
                                           name: str) -> None:
    """``crane.ik(p)`` (lean) and ``crane.ik(p, policy=..., telescoping=...)`` (backend + finalize) agree exactly."""
    c = CRANES[name](crane, crane_variant)
    tips, q0 = _cases(c, rng, 1200)
    solved = 0
    for i, (tip, start) in enumerate(zip(tips, q0, strict=True)):
        # the three start forms the lean path takes: none (home), a list, an array
        q_arg = None if i % 3 == 0 else (start.tolist() if i % 3 == 1 else start)
        target = tip if i % 2 else tip.tolist()
        lean = c.ik(target, q0=q_arg)
        general = c.ik(target, q0=q_arg, policy="nearest", telescoping="sequential")
        assert lean.success == general.success
        np.testing.assert_array_equal(lean.q, general.q)
        np.testing.assert_array_equal(lean.target, general.target)
        assert lean.position_error == general.position_error
        assert (lean.reason, lean.method, lean.iterations) == (general.reason, general.method, general.iterations)
        solved += lean.success
    assert 0.3 * len(tips) < solved < len(tips)  # both outcomes are exercised


@pytest.mark.parametrize("name", list(CRANES))
def test_fast_solver_equals_the_vectorized_solver(crane: robocrane.Crane, crane_variant, rng: np.random.Generator,
                                                 name: str) -> None:
    """The scalar solver's side bounds and ordered breakpoint search change no answer (batch.solve_arrays: numpy)."""
    c = CRANES[name](crane, crane_variant)
    k = planar.constants(c)
    tips, q0 = _cases(c, rng, 1500)
    ref_q, ref_ok = batch.solve_arrays(k, tips, q0)
    for tip, start, q_ref, ok in zip(tips.tolist(), q0.tolist(), ref_q, ref_ok, strict=True):
        found = fast.solve_nearest(k, *tip, start)
        assert (found is not None) == ok
        if found is not None:
            np.testing.assert_allclose(found, q_ref, rtol=0.0, atol=1e-12)
    assert 0.2 < ref_ok.mean() < 1.0


def test_lean_results_put_the_tip_on_the_target_within_the_limits(crane: robocrane.Crane,
                                                                  rng: np.random.Generator) -> None:
    targets = crane.position(crane.random_configurations(500, rng))
    for target in targets:
        result = crane.ik(target)
        assert result.success
        assert np.linalg.norm(crane.fk_chain(result.q)[:3, 3] - target) < 1e-9  # the generic DH chain, not the lean FK
        assert crane.limits.contains(result.q)


def test_lean_results_are_read_only(crane: robocrane.Crane) -> None:
    result = crane.ik([8.0, 2.0, 6.0])
    assert result.success and type(result.q) is np.ndarray and result.q.dtype == np.float64
    for array in (result.q, result.target):
        assert not array.flags.writeable
        with pytest.raises(ValueError):
            array[0] = 0.0
        with pytest.raises(ValueError):
            array.setflags(write=True)
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.success = False  # type: ignore[misc]
    assert dataclasses.replace(result, reason="x").reason == "x"
    assert result.target.tolist() == [8.0, 2.0, 6.0]


@pytest.mark.parametrize("target, kwargs, message", [
    ([np.nan, 0.0, 5.0], {}, "target"),
    ([8.0, 0.0, math.inf], {}, "target"),
    ([8.0, 0.0], {}, "target"),
    ([[8.0, 0.0, 5.0]], {}, "one point"),
    ([8.0, 0.0, 5.0], {"q0": [0.0] * 6}, "q"),
    ([8.0, 0.0, 5.0], {"q0": [0.0, 0.0, 0.0, 3.2, 0.0, 0.0, math.nan]}, "q"),
    ([8.0, 0.0, 5.0], {"tol": 0.0}, "tol"),
    ([8.0, 0.0, 5.0], {"tol": math.nan}, "tol"),
    ([8.0, 0.0, 5.0], {"max_iter": 0}, "max_iter"),
])
def test_bad_input_still_raises_one_clear_error(crane: robocrane.Crane, target: object, kwargs: dict[str, object],
                                                message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        crane.ik(target, **kwargs)


def test_inputs_the_lean_path_leaves_to_the_general_one_give_the_same_answer(crane: robocrane.Crane) -> None:
    reference = crane.ik([8.0, 2.0, 6.0])
    for target in ([8, 2, 6], (8.0, 2.0, 6.0), np.array([8.0, 2.0, 6.0], dtype=np.float32), np.array([8, 2, 6])):
        np.testing.assert_array_equal(crane.ik(target).q, reference.q)
    np.testing.assert_array_equal(crane.ik([8.0, 2.0, 6.0], tol=1e-3).q, reference.q)
    unreachable = crane.ik([60.0, 0.0, 0.0])
    assert not unreachable.success and "beyond" in unreachable.reason
    np.testing.assert_array_equal(unreachable.q, crane.home)
