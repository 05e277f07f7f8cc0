"""LiftProblem.time_parametrize: a lift's timed trajectory checked against its site, corners tightened where the
rounding would cut into an obstacle."""

from __future__ import annotations

import numpy as np
import pytest

from robocrane.motion import time_parametrize
from robocrane.planning import LiftProblem, benchmark_scenarios
from robocrane.planning.plan import lift_env
from tests.planning.conftest import CRANE, container_overlaps, site_hook

pytest.importorskip("toppra")

#: A path RRT-Connect found for case 2's benchmark lift 0 (setup 2, south of the building): its joint-space lines
#: pass the env's swept check, 0.024 m from the building at the closest; the corner at the middle waypoint,
#: rounded within a quarter of its segments, swings the module into the building's south facade.
PATH = np.array([
    [0.27554869916975644, -1.3962634015954636, -0.11340783675694954, 5.8, 2.140745618344674, 0.0, 0.0],
    [-2.6096272852267752, -1.1791001194918826, 0.44272623734911276, 5.8, 2.091597286179451, 0.0, 0.0],
    [-2.702615313394488, -1.3962634015954636, 0.6245783316438396, 5.8, 2.6, 1.7720513471408261, 0.0],
])


def _boxes(problem: LiftProblem) -> list[tuple[np.ndarray, np.ndarray]]:
    """Every obstacle of the lift as drawn: the site's boxes, the setup's carrier, the two other containers."""
    w = problem.world
    site, setup = w.site, w.site.setups[problem.row]
    boxes = list(zip(site.box_lo, site.box_hi, strict=True)) + list(zip(setup.carrier_lo, setup.carrier_hi,
                                                                        strict=True))
    centres = np.asarray(problem.scenario.others)
    return boxes + [(c - w.half, c + w.half) for c in centres]


def _hits(problem: LiftProblem, q: np.ndarray) -> np.ndarray:
    """Whether the container under each configuration overlaps an obstacle or the ground: the kinematics' FK and
    plain interval arithmetic, not the env's kernels."""
    w = problem.world
    boxes = _boxes(problem)
    out = []
    for qi in q:
        hook = site_hook(w, problem.row, qi)
        out.append(hook[2] - w.height < 0.0 or any(container_overlaps(w, hook, lo, hi) for lo, hi in boxes))
    return np.array(out)


@pytest.fixture(scope="module")
def problem() -> LiftProblem:
    env = lift_env(2)
    return LiftProblem(env.world, benchmark_scenarios(2).scenarios[0], env.dynamics.goal_tolerance)


def test_a_corner_rounded_into_the_building_is_tightened_until_clear(problem: LiftProblem) -> None:
    # the lines themselves are clear: the env's check and dense samples of them (0.001 of each segment)
    assert problem.motion_failures(PATH).size == 0
    s = np.linspace(0.0, 1.0, 1001)[:, None]
    lines = np.concatenate([a + s * (b - a) for a, b in zip(PATH[:-1], PATH[1:], strict=True)])
    assert not _hits(problem, lines).any()
    # the timing with the default rounding cuts into the facade: the env's check between samples refuses it,
    # and the container of some samples overlaps the building by plain interval arithmetic
    free = time_parametrize(CRANE, PATH)
    refused = problem.motion_failures(free.q)
    assert refused.size > 10 and _hits(problem, free.q).any()
    assert problem.clearance(free.q) == 0.0
    # checked against the site: the corner is rounded less, and nothing touches
    traj = problem.time_parametrize(PATH)
    assert 0.0 < traj.corner_blends[0] < 0.25 and traj.refused.size == 0
    assert problem.motion_failures(traj.q).size == 0
    assert not _hits(problem, traj.q).any()
    assert problem.clearance(traj.q) > 0.0  # dense samples: no point moves more than 0.02 m between two
    assert free.duration < traj.duration < 1.05 * free.duration
    np.testing.assert_allclose(traj.q[[0, -1]], PATH[[0, -1]], atol=1e-12)


def test_motion_failures_are_the_motions_the_swept_check_refuses(problem: LiftProblem) -> None:
    # each refused motion of the free timing is refused alone, as the planners' motion check sees it, and the
    # accepted ones are not
    free = time_parametrize(CRANE, PATH)
    refused = set(problem.motion_failures(free.q).tolist())
    for i in range(1, len(free.q)):
        assert (problem.motion_code(free.q[i - 1], free.q[i]) != 0) == (i in refused)
    assert problem.motion_failures(PATH[:1]).size == 0 and problem.motion_failures(PATH[:0]).size == 0
