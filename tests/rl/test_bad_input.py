"""Bad input to the RL layer is one InvalidInputError or ModelFileError, never a torch or Python error."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from robocrane.errors import InvalidInputError, ModelFileError  # noqa: E402
from robocrane.rl.checkpoint import load_checkpoint, save_checkpoint  # noqa: E402
from robocrane.rl.config import PPOConfig  # noqa: E402
from robocrane.rl.networks import Policy  # noqa: E402

ENV = {"id": "robocrane/CraneLift-v1", "version": "1"}


@pytest.fixture
def policy():
    torch.manual_seed(0)
    return Policy.new(14, 3, PPOConfig.default())


@pytest.mark.parametrize("name, value", [("anneal_lr", "no"), ("grad_clip", "False"), ("norm_adv", 0.5),
                                         ("obs_norm", None), ("entropy_bonus", 1)])
def test_switches_must_be_booleans(name, value):
    with pytest.raises(InvalidInputError, match=f"PPOConfig.{name} must be True or False"):
        PPOConfig().replace(**{name: value})


def test_numpy_numbers_are_taken_as_python_numbers():
    config = PPOConfig().replace(num_envs=np.int64(4), gamma=np.float32(0.5), anneal_lr=np.bool_(False))
    assert (config.num_envs, config.gamma, config.anneal_lr) == (4, 0.5, False)
    assert type(config.num_envs) is int and type(config.gamma) is float and type(config.anneal_lr) is bool
    assert PPOConfig.from_dict(config.to_dict()) == config


def test_init_log_std_is_bounded_and_lookups_are_typed():
    with pytest.raises(InvalidInputError, match=r"init_log_std must lie in \[-10.0, 10.0\]"):
        PPOConfig().replace(init_log_std=1e300)
    with pytest.raises(InvalidInputError, match="unknown preset"):
        PPOConfig.preset(["ppo"])
    for data in (None, [1, 2], {1: 2}):
        with pytest.raises(InvalidInputError, match="rebuilt from a dict of field names"):
            PPOConfig.from_dict(data)


@pytest.mark.parametrize("obs", [np.full(14, np.nan), np.zeros(13), None, ["a"] * 14, np.zeros((2, 3, 14)),
                                 [[0.0] * 14, [0.0] * 13], np.full((2, 14), np.inf)])
def test_policy_act_refuses_bad_observations(policy, obs):
    with pytest.raises(InvalidInputError, match="observations must"):
        policy.act(obs)


def test_policy_act_on_good_observations(policy):
    assert policy.act(np.zeros(14)).shape == (3,)
    assert policy.act(np.zeros((5, 14), dtype=np.float32)).shape == (5, 3)
    assert policy.act([0] * 14).shape == (3,)  # integers are real numbers


def test_checkpoint_arguments_and_contents(tmp_path, policy):
    path = save_checkpoint(tmp_path / "policy.pt", policy, ENV)
    with pytest.raises(InvalidInputError, match="expected_env must be a dict"):
        load_checkpoint(path, expected_env="x")
    with pytest.raises(InvalidInputError, match="obs_dim must be an integer"):
        load_checkpoint(path, obs_dim="14")
    with pytest.raises(ModelFileError, match="is a folder; give the policy.pt"):
        load_checkpoint(tmp_path)
    payload = torch.load(path, weights_only=True)
    payload["model"]["actor.0.weight"][0, 0] = float("nan")
    torch.save(payload, tmp_path / "nan.pt")
    with pytest.raises(ModelFileError, match="inconsistent: non-finite weights in actor.0.weight"):
        load_checkpoint(tmp_path / "nan.pt")
    payload = torch.load(path, weights_only=True)
    payload["obs_dim"] = 14.7
    torch.save(payload, tmp_path / "dim.pt")
    with pytest.raises(ModelFileError, match="obs_dim and act_dim must be positive integers"):
        load_checkpoint(tmp_path / "dim.pt")


@pytest.mark.parametrize("path", [None, 123, b"policy.pt"])
def test_a_checkpoint_path_must_be_a_path(path):
    with pytest.raises(InvalidInputError, match="checkpoint path must be a str or path-like object"):
        load_checkpoint(path)
