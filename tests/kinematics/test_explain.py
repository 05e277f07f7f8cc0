"""The sentences of failed solves, against reach and limits worked by hand."""

from __future__ import annotations

import numpy as np

import robocrane
from robocrane.kinematics import explain


def test_reasons_outside_the_workspace(crane: robocrane.Crane) -> None:
    texts = explain.unreachable_reasons(crane, np.array([[8.0, 0.0, 6.0], [25.0, 0.0, 3.0], [0.0, 0.0, 3.5]]))
    assert texts[0] == ""
    assert texts[1].startswith("the target is beyond the maximum reach by 5.8 m")  # 25 - (5.6 + 13.6)
    assert texts[2].startswith("the target is below the minimum reach by 0.4724 m")  # 5.6 cos 80 deg - 0.5
    assert "(crane frame)" in texts[1] and "(crane frame)" in texts[2]


def test_active_limits_name_the_joints_at_their_limits(crane: robocrane.Crane) -> None:
    # below and in front, the boom folds down as far as it goes: the fold at 100 deg, luff at 10 deg (checked by
    # the configuration itself below)
    near = crane.nearest_reachable([12.0, 0.0, -3.0])
    text = explain.active_limits(crane, near[None, :])[0]
    q = crane.ik(near).q
    assert abs(np.degrees(q[2]) - 100.0) < 1e-6
    assert "joint fold at its upper limit (100 deg)" in text


def test_fixed_extension_sentence(crane: robocrane.Crane) -> None:
    text = explain.policy_sentence(crane, [8.0, 3.0, 6.0], crane.home.tolist(), "extension", 8.0, "up")
    assert text.startswith("with the total extension fixed at D = 8 m and the up knuckle the target is out of reach")
    assert text.endswith("other policies reach it") and "front: up knuckle: joint luff would be" in text


def test_violations_clause(crane: robocrane.Crane) -> None:
    assert explain.violations(crane, np.radians(-85.0), 0.0, 20.0) == (
        "joint luff would be -85 deg, below its lower limit -80 deg and the total extension would be 20 m, outside "
        "the telescopes' range [3.2, 13.6] m")
    assert explain.violations(crane, 0.0, 0.0, 5.0) == ""
