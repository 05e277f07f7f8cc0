"""Tests for robocrane/kinematics/branches.py: every closed-form branch against the law of cosines by hand.

The COPMA 510 (``robocrane/kinematics/data/copma510.toml``): l1 = 3 m, l3 = 5.6 m, slew window +-200 deg,
luff [-80, 10] deg, fold [-80, 100] deg, telescopes d4 in [3.2, 5.8] m, d5..d7 in [0, 2.6] m.

Equations 4-6 (written out here, not read from the library): with phi = t2 + t3 and D = d4 + ... + d7,
the signed radius is ``R = D sin(phi) + l3 cos(t2)`` and the height ``z = D cos(phi) + l1 - l3 sin(t2)``;
the knuckle sits at ``(l3 cos t2, l1 - l3 sin t2)``. Relative to the luff pivot O = (0, l1) the tip is
the knuckle plus ``D (sin phi, cos phi)``, so ``|T - O|^2 = l3^2 + D^2 + 2 l3 D sin(t3)`` (law of
cosines): ``sin t3 = (rho^2 - l3^2 - D^2) / (2 l3 D)``, whose two roots t3 and 180 deg - t3 are the two
knuckles. The slew is ``atan2(y, x)`` (front, R > 0) or that plus 180 deg (over the top, R < 0), plus
whole turns, inside the slew window.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane

L1, L3 = 3.0, 5.6


def hand_tip(q: np.ndarray) -> np.ndarray:
    """Equations 4-6 written out by hand."""
    t1, t2, t3 = q[:3]
    ext = float(np.sum(q[3:]))
    radial = ext * math.sin(t2 + t3) + L3 * math.cos(t2)
    return np.array([math.cos(t1) * radial, math.sin(t1) * radial, ext * math.cos(t2 + t3) + L1 - L3 * math.sin(t2)])


def hand_within(crane: robocrane.Crane, q: np.ndarray) -> bool:
    return bool(np.all(q >= crane.limits.lower) and np.all(q <= crane.limits.upper))


def angle_diff(a: float, b: float) -> float:
    """``a - b`` wrapped to [-pi, pi]."""
    return (a - b + math.pi) % (2 * math.pi) - math.pi


# A target built by hand: slew 30 deg, luff -30 deg, fold 60 deg, D = 8 m.
T1, T2, T3, D = math.radians(30.0), math.radians(-30.0), math.radians(60.0), 8.0
TARGET = hand_tip(np.array([T1, T2, T3, 5.8, 2.2, 0.0, 0.0]))


def test_hand_target_is_what_it_says() -> None:
    # R = 8 sin 30 + 5.6 cos(-30) = 4 + 4.849742 = 8.849742; z = 8 cos 30 + 3 + 2.8 = 12.728203.
    r = 4.0 + 5.6 * math.sqrt(3) / 2
    np.testing.assert_allclose(TARGET, [r * math.sqrt(3) / 2, r / 2, 8 * math.sqrt(3) / 2 + 3.0 + 2.8], atol=1e-12)


def test_branches_obey_the_law_of_cosines(crane: robocrane.Crane) -> None:
    branches = crane.ik_all(TARGET, extension=D)
    rho2 = float(np.hypot(TARGET[0], TARGET[1]) ** 2 + (TARGET[2] - L1) ** 2)
    sin_t3 = (rho2 - L3 ** 2 - D ** 2) / (2 * L3 * D)  # = sin 60 deg by construction
    assert sin_t3 == pytest.approx(math.sin(T3), abs=1e-12)
    assert {(b.side, b.knuckle) for b in branches} == {("front", "up"), ("front", "down"),
                                                       ("over-the-top", "up"), ("over-the-top", "down")}
    for b in branches:
        assert b.reachable and b.extension == pytest.approx(D, abs=1e-12)
        assert math.sin(b.q[2]) == pytest.approx(sin_t3, abs=1e-9)
        np.testing.assert_allclose(hand_tip(b.q), TARGET, atol=1e-9)
        assert b.position_error == pytest.approx(float(np.linalg.norm(hand_tip(b.q) - TARGET)), abs=1e-12)
        assert b.within_limits == hand_within(crane, b.q)
        assert b.success == (b.reachable and b.within_limits)
        # The two knuckles of a side: t3 and 180 deg - t3.
    for side in ("front", "over-the-top"):
        up, down = (next(b for b in branches if b.side == side and b.knuckle == k) for k in ("up", "down"))
        assert abs(angle_diff(up.q[2] + down.q[2], math.pi)) < 1e-9
        # "up" is the higher knuckle: l1 - l3 sin t2 larger.
        assert L1 - L3 * math.sin(up.q[1]) > L1 - L3 * math.sin(down.q[1])
        assert up.q[1] != pytest.approx(down.q[1], abs=1e-6)


def test_front_branch_is_the_constructed_configuration(crane: robocrane.Crane) -> None:
    branches = crane.ik_all(TARGET, extension=D)
    front = [b for b in branches if b.side == "front"]
    mine = min(front, key=lambda b: abs(angle_diff(b.q[1], T2)))
    np.testing.assert_allclose(mine.q[:3], [T1, T2, T3], atol=1e-9)
    assert mine.slew_turns == 0
    assert mine.within_limits  # -30, 60 deg are inside luff [-80, 10], fold [-80, 100]
    # The other knuckle: t3' = 120 deg, and t2' from the direction of the target seen from O.
    other = next(b for b in front if b is not mine)
    assert other.q[2] == pytest.approx(math.radians(120.0), abs=1e-9)


def test_over_the_top_side_has_negative_radius_and_slew_plus_180(crane: robocrane.Crane) -> None:
    for b in crane.ik_all(TARGET, extension=D):
        radial = D * math.sin(b.q[1] + b.q[2]) + L3 * math.cos(b.q[1])
        if b.side == "front":
            assert radial > 0.0
            assert b.q[0] == pytest.approx(T1, abs=1e-12)
        else:
            assert radial < 0.0
            # 30 + 180 = 210 deg lies outside +-200 deg; 210 - 360 = -150 deg is inside: n = -1.
            assert b.q[0] == pytest.approx(math.radians(-150.0), abs=1e-12)
            assert b.slew_turns == -1


def test_sequential_and_synchronous_telescoping(crane: robocrane.Crane) -> None:
    seq = crane.ik_all(TARGET, extension=D)[0]
    np.testing.assert_allclose(seq.q[3:], [5.8, 2.2, 0.0, 0.0], atol=1e-12)  # d4 full first, then d5
    syn = crane.ik_all(TARGET, extension=D, telescoping="synchronous")[0]
    # 8 - 3.2 = 4.8 m shared over four equal 2.6 m spans: 1.2 m each.
    np.testing.assert_allclose(syn.q[3:], [4.4, 1.2, 1.2, 1.2], atol=1e-12)
    np.testing.assert_allclose(hand_tip(syn.q), TARGET, atol=1e-9)


@pytest.mark.parametrize(("alpha_deg", "front", "back"), [
    (30.0, {(0, 30.0)}, {(-1, -150.0)}),
    # 170 and 170 - 360 = -190 are both inside +-200; over the top 350 - 360 = -10 only.
    (170.0, {(0, 170.0), (-1, -190.0)}, {(-1, -10.0)}),
    (-175.0, {(0, -175.0), (1, 185.0)}, {(0, 5.0)}),
])
def test_slew_turns_inside_the_window(crane: robocrane.Crane, alpha_deg: float, front: set, back: set) -> None:
    a = math.radians(alpha_deg)
    r = float(np.hypot(TARGET[0], TARGET[1]))
    target = [r * math.cos(a), r * math.sin(a), TARGET[2]]
    branches = crane.ik_all(target, extension=D)
    got = {side: {(b.slew_turns, round(math.degrees(b.q[0]), 9)) for b in branches if b.side == side}
           for side in ("front", "over-the-top")}
    assert got["front"] == {(n, round(t, 9)) for n, t in front}
    assert got["over-the-top"] == {(n, round(t, 9)) for n, t in back}
    for b in branches:
        assert math.radians(-200.0) <= b.q[0] <= math.radians(200.0)
        assert len([c for c in branches if c.side == b.side and c.slew_turns == b.slew_turns]) == 2  # 2 knuckles


def test_unreachable_extension_gives_closest_approach(crane: robocrane.Crane) -> None:
    # At D = 3.2 m the tip is at most l3 + D = 8.8 m from O; TARGET is rho = 9.30 m away: no solution.
    rho = math.hypot(float(np.hypot(TARGET[0], TARGET[1])), TARGET[2] - L1)
    branches = crane.ik_all(TARGET, extension=3.2)
    for b in branches:
        assert not b.reachable and not b.success
        # The closest approach is the boom stretched towards the target: error rho - (l3 + D).
        if b.side == "front":
            assert b.position_error == pytest.approx(rho - (L3 + 3.2), abs=1e-9)
        assert b.position_error == pytest.approx(float(np.linalg.norm(hand_tip(b.q) - TARGET)), abs=1e-12)


def test_luff_just_past_its_limit_is_flagged(crane: robocrane.Crane) -> None:
    # luff 10.03 deg (limit 10 deg): the branch reaches but is outside the limits.
    q = np.array([0.0, math.radians(10.03), math.radians(40.0), 5.8, 0.2, 0.0, 0.0])
    target = hand_tip(q)
    b = min((b for b in crane.ik_all(target, extension=6.0) if b.side == "front"),
            key=lambda b: abs(b.q[1] - q[1]))
    np.testing.assert_allclose(b.q[:3], q[:3], atol=1e-9)
    assert b.reachable and not b.within_limits and not b.success
