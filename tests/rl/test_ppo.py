"""Training smoke runs on the point-reaching env: learning happens, seeding is exact, resume works."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from gymnasium.vector import AutoresetMode, SyncVectorEnv  # noqa: E402

from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.rl.config import PPOConfig  # noqa: E402
from robocrane.rl.evaluation import evaluate_vector  # noqa: E402
from robocrane.rl.networks import Policy  # noqa: E402
from robocrane.rl.ppo import train  # noqa: E402

FAST = PPOConfig.default().replace(demos=0, num_envs=8, num_steps=64, update_epochs=4, num_minibatches=2,
                                   learning_rate=1e-3)
EVAL_SEED = 777


@pytest.fixture(scope="module")
def trained(make_point_env):
    return train(make_point_env, FAST, steps=8192, seed=0)


def test_training_raises_success_far_above_the_untrained_policy(make_point_env, trained):
    envs = SyncVectorEnv([make_point_env] * 60)
    torch.manual_seed(0)
    untrained = evaluate_vector(Policy.new(14, 3, FAST), envs, seed=EVAL_SEED)
    after = evaluate_vector(trained.policy, envs, seed=EVAL_SEED)
    assert untrained.success <= 0.1
    assert after.success >= 0.8
    assert after.success + after.timeout + after.working_space + after.collision == pytest.approx(1.0)


def test_history_has_one_record_per_update(trained):
    updates = 8192 // FAST.batch_size
    assert [r.update for r in trained.history] == list(range(1, updates + 1))
    assert trained.global_step == 8192
    assert trained.history[-1].global_step == 8192
    assert all(np.isfinite(r.actor_loss) and r.critic_loss >= 0 for r in trained.history)
    # Linear decay: the last update's rate is 1/updates of the first.
    assert trained.history[-1].learning_rate == pytest.approx(FAST.learning_rate / updates)
    norm = trained.normalized_returns()
    assert np.nanmin(norm) == 0.0 and np.nanmax(norm) == 1.0


def test_same_seed_same_run_other_seed_other_run(make_point_env):
    cfg = FAST.replace(anneal_lr=False)
    a = train(make_point_env, cfg, steps=1024, seed=3)
    b = train(make_point_env, cfg, steps=1024, seed=3)
    c = train(make_point_env, cfg, steps=1024, seed=4)
    assert [r.actor_loss for r in a.history] == [r.actor_loss for r in b.history]
    for key, value in a.policy.model.state_dict().items():
        assert torch.equal(value, b.policy.model.state_dict()[key])
    assert [r.actor_loss for r in a.history] != [r.actor_loss for r in c.history]


def test_same_step_autoreset_trains_too(make_point_env):
    envs = SyncVectorEnv([make_point_env] * 8, autoreset_mode=AutoresetMode.SAME_STEP)
    result = train(envs, FAST.replace(obs_norm=True), steps=8192, seed=1)
    after = evaluate_vector(result.policy, SyncVectorEnv([make_point_env] * 60), seed=EVAL_SEED)
    assert after.success >= 0.8


def test_callback_can_stop_and_resume_continues(make_point_env):
    seen: list[int] = []

    def stop_after_two(trainer) -> bool:
        seen.append(trainer.global_step)
        return len(seen) == 2

    first = train(make_point_env, FAST, steps=4096, seed=2, callback=stop_after_two)
    assert seen == [512, 1024] and first.global_step == 1024
    state: dict = {}

    def grab(trainer) -> None:
        state.update(trainer.state_dict())

    train(make_point_env, FAST, steps=1024, seed=2, callback=grab)
    resumed = train(make_point_env, FAST, steps=2048, seed=2, resume=state)
    assert [r.global_step for r in resumed.history] == [512, 1024, 1536, 2048]


def test_a2c_preset_runs_one_gradient_step_per_rollout(make_point_env):
    result = train(make_point_env, PPOConfig.a2c().replace(num_envs=4), steps=200, seed=0)
    assert len(result.history) == 10
    assert all(r.clip_fraction == 0.0 for r in result.history)  # the ratio is exactly 1


def test_bad_arguments_raise_invalid_input(make_point_env):
    with pytest.raises(InvalidInputError, match="steps must be a positive integer"):
        train(make_point_env, FAST, steps=0)
    with pytest.raises(InvalidInputError, match="seed must be a non-negative integer"):
        train(make_point_env, FAST, steps=10, seed=-1)


def _record(update: int, episode_return: float):
    from robocrane.rl.ppo import UpdateRecord

    return UpdateRecord(update=update, global_step=100 * update, episodes=1, episode_return=episode_return,
                        episode_length=10.0, success=0.0, actor_loss=0.0, critic_loss=0.0, entropy=0.0,
                        approx_kl=0.0, clip_fraction=0.0, learning_rate=1e-3, action_std=1.0, train_time_s=0.0)


@pytest.mark.parametrize("returns, expected", [
    ([2.0, 6.0, 4.0], [0.0, 1.0, 0.5]),
    ([float("nan"), -1.0, 3.0], [float("nan"), 0.0, 1.0]),  # an update without episodes stays NaN
    ([5.0, 5.0], [0.0, 0.0]),                                 # flat: zeros, not a division by zero
    ([float("nan")], [0.0]),                                  # no finite return at all
])
def test_normalized_returns_by_hand(returns, expected):
    from robocrane.rl.ppo import TrainResult

    result = TrainResult(policy=None, history=[_record(i + 1, r) for i, r in enumerate(returns)],  # type: ignore[arg-type]
                         global_step=0, train_time_s=0.0)
    out = result.normalized_returns()
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, expected)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_issue20_history_counts_episodes_as_the_script_has_them(make_scripted_env, mode):
    # 3-step episodes paying 1, 2, 3 and ending in success: every finished episode has length 3, return 6,
    # success 1, whatever the autoreset mode (next-step reset transitions are not part of any episode).
    import functools

    envs = SyncVectorEnv([functools.partial(make_scripted_env, i, 3, 1.0, "success") for i in range(2)],
                         autoreset_mode=mode)
    config = PPOConfig.ppo().replace(num_envs=2, num_steps=16, num_minibatches=1, update_epochs=1, hidden=8)
    result = train(envs, config, steps=64, seed=0)
    # 16 steps per update: 5 episodes per env, or 4 when a reset step follows each.
    expected_episodes = [10, 10] if mode is AutoresetMode.SAME_STEP else [8, 8]
    assert [r.episodes for r in result.history] == expected_episodes
    for record in result.history:
        assert (record.episode_length, record.episode_return, record.success) == (3.0, 6.0, 1.0)


def plain_update(model: torch.nn.Module, batch: dict, cfg: PPOConfig, shuffle: torch.Generator,
                 optimizer: torch.optim.Optimizer) -> None:
    """The update written plainly (cleanrl's loop): a gather per minibatch, Adam and clipping one tensor at a time."""
    n = batch["obs"].shape[0]
    adv = batch["advantages"]
    adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    mb = n // cfg.num_minibatches
    for _ in range(cfg.update_epochs):
        order = torch.randperm(n, generator=shuffle)
        for start in range(0, mb * cfg.num_minibatches, mb):
            idx = order[start:start + mb]
            logp, entropy, value = model.evaluate(batch["obs"][idx], batch["actions"][idx])
            ratio = (logp - batch["logp"][idx]).exp()
            surrogate = torch.min(ratio * adv[idx], ratio.clamp(1 - cfg.clip_coef, 1 + cfg.clip_coef) * adv[idx])
            loss = -surrogate.mean() + cfg.vf_coef * ((value - batch["returns"][idx]) ** 2).mean() \
                - cfg.ent_coef * entropy.mean()
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.max_grad_norm, foreach=False)
            optimizer.step()


def test_the_update_is_bit_identical_to_the_plain_loop(make_point_env):
    # Issue 17: the update gathers each column once per epoch and steps Adam and the clipping over all parameters
    # at once (foreach); the arithmetic is the plain loop's, so the weights come out equal to the last bit.
    import copy

    from robocrane.rl.ppo import PPOTrainer

    cfg = FAST.replace(num_minibatches=4, update_epochs=3)
    trainer = PPOTrainer(SyncVectorEnv([make_point_env] * cfg.num_envs), cfg, seed=5)
    seen: dict = {}
    optimize = trainer._optimize

    def capture(batch):
        seen.update(batch=batch, model=copy.deepcopy(trainer.policy.model), shuffle=trainer.shuffle.get_state(),
                    optimizer=copy.deepcopy(trainer.optimizer.state_dict()))
        return optimize(batch)

    trainer._optimize = capture  # type: ignore[method-assign]
    for _ in range(2):  # the second update starts from Adam's moments of the first
        trainer.step_update(4 * cfg.batch_size)
    model = seen["model"]
    optimizer = torch.optim.Adam(model.parameters(), lr=trainer.optimizer.param_groups[0]["lr"], eps=cfg.adam_eps,
                                 foreach=False)
    optimizer.load_state_dict(seen["optimizer"])
    for group in optimizer.param_groups:
        group["foreach"] = False
    plain_update(model, seen["batch"], cfg, torch.Generator().set_state(seen["shuffle"]), optimizer)
    for name, value in model.state_dict().items():
        assert torch.equal(value, trainer.policy.model.state_dict()[name]), name
