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

#: The test-pool success each shipped policy recorded when it was shipped (tools/train_shipped.py on
#: CraneLift-v2, docs/rl.md "Shipped policies"): the evaluation on the 1,000 test scenarios must reproduce
#: it exactly (the policy is deterministic and the scenarios fixed).
RECORDED = {1: 0.999, 2: 0.996, 3: 1.0, 4: 0.998}

#: A quick re-evaluation on the validation pool's first 100 scenarios must stay within three binomial
#: standard deviations of the recorded validation figure p, 3 sqrt(p (1 - p) / 100) (at least 0.03); an
#: environment change that breaks a policy falls far below.
EPISODES = 100


@pytest.mark.parametrize("case", SHIPPED_CASES)
def test_shipped_policy_reaches_its_recorded_test_success(case):
    checkpoint = load_checkpoint(shipped_policy_path(case), expected_env=env_identity(), obs_dim=25, act_dim=3)
    assert checkpoint.trainer is None  # shipped files hold the policy only
    assert checkpoint.policy.config.observation == "crane"
    recorded = checkpoint.meta["test"]
    assert recorded["episodes"] == 1000 and recorded["success"] == RECORDED[case]
    assert evaluate(shipped_policy(case), case).success == RECORDED[case]  # the default: the whole test pool


@pytest.mark.parametrize("case", SHIPPED_CASES)
def test_shipped_policy_holds_its_validation_success_on_a_quick_run(case):
    validation = load_checkpoint(shipped_policy_path(case)).meta["validation"]["success"]
    result = evaluate(shipped_policy(case), case, episodes=EPISODES, pool="validation")
    spread = max(0.03, 3 * (validation * (1 - validation) / EPISODES) ** 0.5)
    assert result.success >= validation - spread, result
    assert 0.0 < result.xi_ac <= 1.0


@pytest.mark.parametrize("case", SHIPPED_CASES)
def test_shipped_policy_meets_the_099_rule_on_the_test_pool(case):
    assert load_checkpoint(shipped_policy_path(case)).meta["test"]["success"] >= 0.99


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
