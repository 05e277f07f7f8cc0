"""The load's swing: the small-angle closed form under a constant push, energy under a still tip, a real lift."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError
from robocrane.motion import GRAVITY, integrate_pendulum, swing, time_parametrize, tip_motion

L = 6.5
OMEGA = math.sqrt(GRAVITY / L)


@pytest.mark.parametrize("push_s", [2.0, 2 * math.pi / OMEGA, 7.0])
def test_a_constant_push_matches_the_small_angle_closed_form(push_s: float) -> None:
    # The tip accelerates at a0 along x for push_s seconds, then stands still. Small angles (linear pendulum):
    # theta(t) = -(a0 / g) (1 - cos(w t)) while pushed, then -(a0 / g) (cos(w (t - T)) - cos(w t)); the
    # residual amplitude is 2 (a0 / g) |sin(w T / 2)|, zero after a push of exactly one period.
    a0 = 0.02
    t_eval = np.linspace(0.0, push_s + 12.0, 1201)
    offset, _ = integrate_pendulum([0.0, push_s], [[a0, 0, 0], [a0, 0, 0]], L, t_eval)
    theta = np.arctan2(offset[:, 0], -offset[:, 2])
    pushed = -(a0 / GRAVITY) * (1 - np.cos(OMEGA * t_eval))
    after = -(a0 / GRAVITY) * (np.cos(OMEGA * (t_eval - push_s)) - np.cos(OMEGA * t_eval))
    expected = np.where(t_eval <= push_s, pushed, after)
    amplitude = 2 * a0 / GRAVITY  # 4.1e-3 rad: the linearization's error is of order amplitude^3
    np.testing.assert_allclose(theta, expected, atol=1e-3 * amplitude)
    np.testing.assert_allclose(offset[:, 1], 0.0, atol=1e-12)
    residual = np.abs(theta[t_eval > push_s]).max()
    assert residual == pytest.approx(2 * a0 / GRAVITY * abs(math.sin(OMEGA * push_s / 2)), abs=2e-3 * amplitude)


def test_energy_is_conserved_under_a_still_tip() -> None:
    # A conical swing: 40 deg out, a sideways speed; no tip acceleration, so 1/2 |v|^2 + g z stays constant.
    angle = math.radians(40.0)
    x0 = L * np.array([math.sin(angle), 0.0, -math.cos(angle)])
    v0 = np.array([0.0, 2.0, 0.0])
    t_eval = np.linspace(0.0, 30.0, 3001)
    offset, velocity = integrate_pendulum([0.0], np.zeros((1, 3)), L, t_eval, offset=x0, velocity=v0)
    energy = 0.5 * np.sum(velocity**2, axis=1) + GRAVITY * offset[:, 2]
    assert np.abs(energy - energy[0]).max() < 1e-6 * abs(energy[0])
    np.testing.assert_allclose(np.linalg.norm(offset, axis=1), L, rtol=1e-6)
    assert np.ptp(offset[:, 1]) > L  # it swings around, not in one plane


def test_a_telescope_move_swings_as_the_closed_form_says(crane: robocrane.Crane) -> None:
    # Both booms horizontal (theta2 = 0, theta3 = 90 deg), slew 0: tele2 moves the tip along +x only, with the
    # trapezoid's accelerations +0.25 m/s^2 for 1 s, then -0.25 m/s^2 for 1 s at the end. The small-angle
    # response is the sum of the steps' responses (superposition).
    start = np.array([0.0, 0.0, math.pi / 2, 3.2, 0.0, 0.0, 0.0])
    end = start.copy()
    end[4] = 2.6
    # 500 Hz: the swing sees the tip's acceleration linear between samples, so each step of the trapezoid is
    # spread over one sample (at 50 Hz that shifts the steps by up to 10 ms, about 2 % of this swing)
    traj = time_parametrize(crane, [start, end], rate_hz=500.0)
    _, _, acc = tip_motion(crane, traj.q, traj.qd, traj.qdd)
    assert np.abs(acc[:, 1:]).max() < 1e-12
    result = swing(traj, L)
    a, steps = 0.25, [(0.0, 0.25), (1.0, -0.25), (10.4, -0.25), (11.4, 0.25)]
    t = result.t
    theta = sum(-(da / GRAVITY) * (1 - np.cos(OMEGA * (t - tk))) * (t >= tk) for tk, da in steps)
    np.testing.assert_allclose(result.angle, np.abs(theta), atol=0.01 * a / GRAVITY)
    assert result.duration == traj.t[-1] and result.t[-1] == pytest.approx(traj.t[-1] + 2 * math.pi / OMEGA)
    assert result.peak == pytest.approx(np.abs(theta[t <= traj.t[-1]]).max(), abs=0.01 * a / GRAVITY)
    assert result.residual == pytest.approx(np.abs(theta[t > traj.t[-1]]).max(), abs=0.01 * a / GRAVITY)
    assert result.length_drift < 1e-5


def test_the_lift_swings_and_stays_on_its_rope(crane: robocrane.Crane, lift_path: np.ndarray) -> None:
    result = swing(time_parametrize(crane, lift_path), L)
    assert 0 < result.peak < math.radians(45) and result.residual > 0
    assert result.length_drift < 1e-4 * L
    assert not result.angle.flags.writeable


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"rope_length": 0.0}, "rope_length must be a positive number of m, got 0.0"),
    ({"rope_length": math.nan}, "rope_length must be finite, a real number (Python or numpy), got nan"),
    ({"rope_length": 5.0, "settle": -1.0}, "settle must be a positive number of s, got -1.0"),
])
def test_bad_swing_input(crane: robocrane.Crane, kwargs: dict, message: str) -> None:
    end = crane.home.copy()
    end[0] = 0.5
    traj = time_parametrize(crane, [crane.home, end])
    with pytest.raises(InvalidInputError) as err:
        swing(traj, **kwargs)
    assert str(err.value) == message


def test_bad_pendulum_input() -> None:
    with pytest.raises(InvalidInputError, match="swing takes a robocrane.motion.Trajectory"):
        swing("traj.csv", 5.0)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="offset must have the rope's length 5.0 m"):
        integrate_pendulum([0.0], np.zeros((1, 3)), 5.0, [0.0, 1.0], offset=[0.0, 0.0, -4.0])
    with pytest.raises(InvalidInputError, match="velocity must be perpendicular to offset"):
        integrate_pendulum([0.0], np.zeros((1, 3)), 5.0, [0.0, 1.0], velocity=[0.0, 0.0, 1.0])
    with pytest.raises(InvalidInputError, match=r"tip_acceleration must be finite with shape \(2, 3\)"):
        integrate_pendulum([0.0, 1.0], [[0, 0, math.nan], [0, 0, 0]], 5.0, [0.0, 1.0])
    with pytest.raises(InvalidInputError, match="t must increase strictly"):
        integrate_pendulum([1.0, 0.0], np.zeros((2, 3)), 5.0, [0.0, 1.0])
