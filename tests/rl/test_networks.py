"""The actor-critic of Figure 4: layer sizes, and the written-out Gaussian against torch's Normal."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from torch.distributions import Normal  # noqa: E402

from robocrane.rl.config import PPOConfig  # noqa: E402
from robocrane.rl.networks import ActorCritic, Policy  # noqa: E402


def test_layers_are_14_64_64_3_and_14_64_64_1_with_the_chosen_activation():
    model = ActorCritic(14, 3, 64, "relu", -1.0)
    shapes = [tuple(p.shape) for p in model.actor.parameters()]
    assert shapes == [(64, 14), (64,), (64, 64), (64,), (3, 64), (3,)]
    assert [tuple(p.shape) for p in model.critic.parameters()][-2:] == [(1, 64), (1,)]
    assert type(model.actor[1]).__name__ == "ReLU"
    assert type(ActorCritic(14, 3).critic[1]).__name__ == "Tanh"
    np.testing.assert_allclose(model.log_std.detach().numpy(), [-1.0, -1.0, -1.0])


def test_log_prob_and_entropy_match_torch_normal(rng):
    torch.manual_seed(1)
    model = ActorCritic(14, 3, init_log_std=-0.3)
    with torch.no_grad():
        model.log_std.copy_(torch.tensor([-0.3, 0.2, -1.5]))
    obs = torch.as_tensor(rng.normal(size=(50, 14)), dtype=torch.float32)
    actions = torch.as_tensor(rng.normal(size=(50, 3)), dtype=torch.float32)
    logp, entropy, value = model.evaluate(obs, actions)
    reference = Normal(model.actor(obs), model.log_std.exp())
    torch.testing.assert_close(logp, reference.log_prob(actions).sum(-1))
    torch.testing.assert_close(entropy, reference.entropy().sum(-1))
    torch.testing.assert_close(value, model.critic(obs)[:, 0])


def test_sampled_actions_carry_their_own_log_prob(rng):
    torch.manual_seed(2)
    model = ActorCritic(14, 3, init_log_std=0.1)
    obs = torch.as_tensor(rng.normal(size=(200, 14)), dtype=torch.float32)
    action, logp, _ = model.act(obs)
    torch.testing.assert_close(logp, model.evaluate(obs, action)[0])
    std = (action - model.actor(obs)).std(dim=0)
    assert torch.all((std - np.exp(0.1)).abs() < 0.15)


def test_policy_acts_deterministically_and_clips(rng):
    torch.manual_seed(3)
    policy = Policy.new(14, 3, PPOConfig.default())
    with torch.no_grad():
        policy.model.actor[-1].bias.copy_(torch.tensor([5.0, -5.0, 0.0]))
    obs = rng.normal(size=(4, 14))
    a = policy.act(obs)
    np.testing.assert_array_equal(a, policy.act(obs))
    assert a.dtype == np.float32 and a.shape == (4, 3)
    assert np.all(a[:, 0] == 1.0) and np.all(a[:, 1] == -1.0)
    assert policy.act(obs[0]).shape == (3,)


def _modules(mlp: torch.nn.Sequential, x: torch.Tensor) -> torch.Tensor:
    """The reference: the layers called one by one as modules (nn.Linear's F.linear, nn.Tanh / nn.ReLU)."""
    return torch.nn.Sequential.forward(mlp, x)


@pytest.mark.parametrize("activation", ["tanh", "relu"])
@pytest.mark.parametrize("obs_norm", [False, True])
def test_policy_act_gives_the_modules_own_bits(rng, activation, obs_norm):
    torch.manual_seed(4)
    policy = Policy.new(14, 3, PPOConfig.default().replace(activation=activation, obs_norm=obs_norm))
    if obs_norm:
        policy.obs_normalizer.update(rng.normal(2.0, 3.0, size=(100, 14)))
    obs = rng.normal(size=(64, 14))
    with torch.no_grad():
        policy.model.actor[-1].bias.copy_(torch.tensor([0.3, -0.2, 0.0]))
        x = torch.as_tensor(policy.normalize(obs))
        batch = _modules(policy.model.actor, x).clamp(-1.0, 1.0).numpy()
        rows = np.stack([_modules(policy.model.actor, row).clamp(-1.0, 1.0).numpy() for row in x])
    np.testing.assert_array_equal(policy.act(obs), batch)
    np.testing.assert_array_equal(np.stack([policy.act(row) for row in obs]), rows)
    np.testing.assert_array_equal(policy.act(obs[::-2]), batch[::-2])  # a reversed, strided view
    torch.manual_seed(5)
    sampled = policy.act(obs, deterministic=False)
    torch.manual_seed(5)
    with torch.no_grad():
        reference = Normal(_modules(policy.model.actor, x), policy.model.log_std.exp()).sample().clamp(-1.0, 1.0)
    np.testing.assert_array_equal(sampled, reference.numpy())


def test_sampled_actions_of_a_generator_repeat_for_its_seed_and_leave_the_global_one_alone(rng):
    torch.manual_seed(6)
    policy = Policy.new(14, 3, PPOConfig.default())
    obs = rng.normal(size=(32, 14))
    state = torch.get_rng_state()
    a = policy.act(obs, deterministic=False, generator=torch.Generator().manual_seed(7))
    b = policy.act(obs, deterministic=False, generator=torch.Generator().manual_seed(7))
    c = policy.act(obs, deterministic=False, generator=torch.Generator().manual_seed(8))
    assert torch.equal(torch.get_rng_state(), state)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c) and not np.array_equal(a, policy.act(obs))


@pytest.mark.parametrize("activation", ["tanh", "relu"])
def test_training_through_the_mlp_gives_the_modules_gradients(rng, activation):
    torch.manual_seed(7)
    model = Policy.new(14, 3, PPOConfig.default().replace(activation=activation)).model
    x = torch.as_tensor(rng.normal(size=(32, 14)), dtype=torch.float32)
    grads = []
    for forward in (lambda net: net(x), lambda net: _modules(net, x)):
        model.zero_grad()
        (forward(model.actor).square().sum() + forward(model.critic).sum()).backward()
        grads.append([p.grad.clone() for p in model.parameters() if p.grad is not None])
    for mine, reference in zip(*grads, strict=True):
        torch.testing.assert_close(mine, reference, rtol=0, atol=0)


def test_policy_act_follows_training_of_its_model(rng):
    torch.manual_seed(6)
    policy = Policy.new(14, 3, PPOConfig.default())
    obs = rng.normal(size=14)
    before = policy.act(obs)
    with torch.no_grad():
        for p in policy.model.actor.parameters():
            p.mul_(1.5)  # an optimizer's in-place update
    assert not np.array_equal(policy.act(obs), before)
    with torch.no_grad():
        reference = _modules(policy.model.actor, torch.as_tensor(obs, dtype=torch.float32)).clamp(-1.0, 1.0)
    np.testing.assert_array_equal(policy.act(obs), reference.numpy())


def test_policy_act_follows_a_loaded_state_and_records_no_graph(rng):
    torch.manual_seed(8)
    policy = Policy.new(14, 3, PPOConfig.default())
    other = Policy.new(14, 3, PPOConfig.default())  # other weights (torch's RNG moved on)
    obs = rng.normal(size=(5, 14))
    before = policy.act(obs)
    policy.model.load_state_dict(other.model.state_dict())  # what loading a checkpoint does, in place
    assert not np.array_equal(policy.act(obs), before)
    np.testing.assert_array_equal(policy.act(obs), other.act(obs))
    with torch.enable_grad():  # outside any no-grad or inference mode: the pass still builds no graph
        mean = policy.model.actor.infer(torch.as_tensor(obs, dtype=torch.float32))
    assert not mean.requires_grad and mean.grad_fn is None
    with torch.no_grad():
        torch.testing.assert_close(mean, _modules(policy.model.actor, torch.as_tensor(obs, dtype=torch.float32)),
                                   rtol=0, atol=0)


@pytest.mark.parametrize("duplicate", ["deepcopy", "pickle"])
def test_a_copied_policy_acts_with_its_own_parameters(rng, duplicate):
    import copy
    import pickle

    torch.manual_seed(9)
    policy = Policy.new(14, 3, PPOConfig.default())
    obs = rng.normal(size=(5, 14))
    before = policy.act(obs)
    twin = copy.deepcopy(policy) if duplicate == "deepcopy" else pickle.loads(pickle.dumps(policy))
    with torch.no_grad():
        for p in twin.model.actor.parameters():
            p.mul_(1.5)  # training the copy, in place
        reference = _modules(twin.model.actor, torch.as_tensor(obs, dtype=torch.float32)).clamp(-1.0, 1.0)
    np.testing.assert_array_equal(twin.act(obs), reference.numpy())
    np.testing.assert_array_equal(policy.act(obs), before)  # the original keeps its own
