"""The shipped policies load, match the installed environment, and reach their success on a seeded evaluation."""

from __future__ import annotations

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("gymnasium")

from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.rl.checkpoint import load_checkpoint  # noqa: E402
from robocrane.rl.evaluation import evaluate  # noqa: E402
from robocrane.rl.runs import env_identity  # noqa: E402
from robocrane.rl.shipped import SHIPPED_CASES, shipped_policy, shipped_policy_path  # noqa: E402

#: A seeded evaluation (held-out pool, seeds other than the documented 100-scenario set). The bar is the
#: lowest success measured on 1,000 other held-out scenarios (case 4: 0.961, docs/benchmarks.md) minus two
#: binomial standard deviations for 100 episodes (0.02): an environment change that breaks a policy falls far
#: below it.
EPISODES, SEED, MIN_SUCCESS = 100, 4242, 0.92


@pytest.mark.parametrize("case", SHIPPED_CASES)
def test_shipped_policy_reaches_its_success(case):
    checkpoint = load_checkpoint(shipped_policy_path(case), expected_env=env_identity(), obs_dim=14, act_dim=3)
    assert checkpoint.trainer is None  # shipped files hold the policy only
    recorded = checkpoint.meta["heldout"]
    assert recorded["episodes"] == 100 and recorded["success"] >= 0.99
    result = evaluate(shipped_policy(case), case, episodes=EPISODES, seed=SEED)
    assert result.success >= MIN_SUCCESS, result
    assert 0.0 < result.xi_ac <= 1.0


def test_shipped_files_are_tiny():
    for case in SHIPPED_CASES:
        assert shipped_policy_path(case).stat().st_size < 100_000


def test_unknown_case_is_refused():
    with pytest.raises(InvalidInputError, match=r"no shipped policy for case 5; shipped cases: \(1, 2, 3, 4\)"):
        shipped_policy(5)


def test_rl_evaluate_is_the_function_even_after_its_module_is_imported() -> None:
    # Regression: robocrane.rl.evaluate used to be shadowed by the submodule of the same name.
    import robocrane.rl
    import robocrane.rl.evaluation  # noqa: F401

    assert callable(robocrane.rl.evaluate)
    assert robocrane.rl.evaluate is robocrane.rl.evaluation.evaluate
