"""The pick pipeline (Action Strategy 1) on synthetic scenes: detection box -> world point -> IK."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError
from robocrane.localization import BasePose, Camera, PickupZone, SetupPosition, Site, intrinsic_matrix, plan_pick

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "site.toml"
CONTAINER_HEIGHT = 2.6  # [m]


@pytest.fixture(scope="module")
def site() -> Site:
    return Site.from_file(EXAMPLE)


def box_around(center_uv: np.ndarray, half_w: float = 60.0, half_h: float = 40.0) -> list[float]:
    return [center_uv[0] - half_w, center_uv[1] - half_h, center_uv[0] + half_w, center_uv[1] + half_h]


def test_pick_lands_the_boom_tip_on_the_approach_point(site: Site) -> None:
    rng = np.random.default_rng(4)
    crane = site.crane
    for setup in site.setups:
        for _ in range(5):
            zone = setup.zone
            top = np.array([rng.uniform(zone.x_min + 1, zone.x_max - 1), rng.uniform(zone.y_min + 1, zone.y_max - 1),
                            zone.z + CONTAINER_HEIGHT])
            bbox = box_around(setup.camera.project(top))
            plan = plan_pick(site, setup.id, bbox, top[2], clearance=2.0, q0=crane.home)
            assert plan.success, plan.reason
            np.testing.assert_allclose(plan.point_site, top, rtol=0, atol=1e-9)
            np.testing.assert_allclose(plan.approach_site, top + [0, 0, 2.0], rtol=0, atol=1e-9)
            # The boom tip of the command, by the closed-form FK, placed on the site by the setup's pose
            # (written out here: rotation by the heading, then the base position).
            tip = crane.position(plan.q)
            c, s = math.cos(setup.base.heading), math.sin(setup.base.heading)
            tip_site = np.array([setup.base.x + c * tip[0] - s * tip[1], setup.base.y + s * tip[0] + c * tip[1],
                                 tip[2]])
            assert np.linalg.norm(tip_site - plan.approach_site) < 1e-6
            np.testing.assert_allclose(plan.tip_site, tip_site, atol=1e-12)
            crane.check_limits(plan.q)
            assert plan.in_zone and plan.reason == "" and plan.reachable_setups == ()


def test_pick_follows_the_current_configuration(site: Site) -> None:
    setup = site.setup(3)
    top = setup.zone.center + [0.5, 1.0, CONTAINER_HEIGHT]
    bbox = box_around(setup.camera.project(top))
    first = plan_pick(site, 3, bbox, top[2])
    again = plan_pick(site, 3, bbox, top[2], q0=first.q)
    assert again.success
    assert np.abs(again.q - first.q).max() < 1e-6  # already there: stay put


def two_setup_site() -> Site:
    """Setup 1 at the origin, setup 2 at (30, 0); camera 1 looks at a point 25 m from setup 1."""
    K = intrinsic_matrix(900.0, 900.0, 640.0, 360.0)
    camera = Camera.from_pose(K, [20.0, 0.0, 10.0], look_at=[25.0, 0.0, 0.0], image_size=(1280, 720))
    setups = [
        SetupPosition(1, BasePose(0.0, 0.0, 0.0), PickupZone(4.0, 12.0, -4.0, 4.0), camera),
        SetupPosition(2, BasePose(30.0, 0.0, math.pi), PickupZone(18.0, 26.0, -4.0, 4.0), camera),
    ]
    return Site(setups, robocrane.copma510(), name="two")


def test_out_of_reach_names_the_setups_that_can_reach() -> None:
    site = two_setup_site()
    setup = site.setup(1)
    point = np.array([25.0, 0.0, 0.0])
    plan = plan_pick(site, 1, box_around(setup.camera.project(point)), 0.0)
    assert not plan.success
    assert plan.reachable_setups == (2,)
    assert not plan.in_zone
    assert "out of reach from setup 1" in plan.reason and "setup positions 2 can reach it" in plan.reason
    # 25 m above the ground, higher than the boom tip can go (l1 + l3 + 13.6 m < 22.2 m): nobody can.
    ground = np.array([27.0, 0.0, 0.0])
    plan_far = plan_pick(site, 1, box_around(setup.camera.project(ground)), 0.0, clearance=25.0)
    assert not plan_far.success and plan_far.reachable_setups == ()
    assert "no setup position of the site can reach it" in plan_far.reason


@pytest.mark.parametrize("method", ["closed-form", "qp"])
def test_every_point_of_a_failed_pick_names_its_frame_issue_14(site: Site, method: str) -> None:
    setup = site.setup(3)
    plan = plan_pick(site, 3, [600, 320, 700, 400], -30.0, method=method)
    assert not plan.success and plan.nearest_crane is not None and plan.nearest_site is not None
    # Independent check of the two frames: the nearest point is the crane's, carried by the setup's base pose.
    crane = site.crane
    np.testing.assert_allclose(plan.nearest_crane, crane.nearest_reachable(plan.target_crane))
    np.testing.assert_allclose(setup.crane_from_site(plan.nearest_site), plan.nearest_crane, atol=1e-9)
    assert crane.reachable(plan.nearest_crane)
    points = re.findall(r"\((?:[^()]*?,){2}[^()]*?\) m( \([a-z ]+\)| in the [a-z]+ frame)?", plan.reason)
    assert len(points) >= 3 and all(points), plan.reason  # every "(x, y, z) m" is followed by its frame
    site_point = "(" + ", ".join(f"{v:.3f}" for v in plan.nearest_site) + ") m in the site frame"
    assert site_point in plan.reason and "(site frame)" in plan.reason
    if method == "closed-form":  # its reason gives the pivot and the nearest point, in the crane's frame
        assert plan.reason.count("(crane frame)") == 2, plan.reason


def test_bad_input(site: Site) -> None:
    with pytest.raises(InvalidInputError, match="has no setup position 9"):
        plan_pick(site, 9, [0, 0, 10, 10], 2.6)
    with pytest.raises(InvalidInputError, match="clearance must be a non-negative number"):
        plan_pick(site, 3, [600, 300, 700, 400], 2.6, clearance=-1.0)
    with pytest.raises(InvalidInputError, match="bbox has 3 values"):
        plan_pick(site, 3, [600, 300, 700], 2.6)
    with pytest.raises(InvalidInputError, match="outside the 1280x720 image"):
        plan_pick(site, 3, [1300, 300, 1400, 400], 2.6)
    with pytest.raises(InvalidInputError, match="behind the camera"):
        plan_pick(site, 3, [600, 300, 700, 400], 15.0)  # above the 10 m camera
