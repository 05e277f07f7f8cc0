"""PPOConfig presets and validation; robocrane.rl.config imports no torch."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import fields

import pytest

from robocrane.errors import InvalidInputError
from robocrane.rl.config import PRESETS, PPOConfig

IMPROVEMENTS = ("norm_adv", "reward_scaling", "entropy_bonus", "grad_clip", "anneal_lr")


def test_ppo_preset_has_every_improvement_off():
    cfg = PPOConfig.ppo()
    assert not any(getattr(cfg, name) for name in IMPROVEMENTS)
    assert (cfg.adam_eps, cfg.activation) == (1e-8, "relu")


def test_ppo_i_preset_is_the_papers_bundle():
    cfg = PPOConfig.ppo_i()
    assert all(getattr(cfg, name) for name in IMPROVEMENTS)
    assert (cfg.adam_eps, cfg.activation) == (1e-5, "tanh")
    assert (cfg.hidden, cfg.num_envs * cfg.num_steps) == (64, cfg.batch_size)


def test_default_preset_is_ppo_i_observing_the_crane_with_a_smaller_initial_std():
    # The measured choice of docs/rl.md: only the observation and the initial log-std differ from the paper's bundle.
    assert PPOConfig.default() == PPOConfig.ppo_i().replace(init_log_std=-1.0, observation="crane", demos=2048)
    assert PPOConfig.ppo_i().observation == PPOConfig.ppo().observation == "paper"


def test_an_unknown_observation_is_refused():
    with pytest.raises(InvalidInputError, match=r"PPOConfig.observation must be one of \('paper', 'crane'\)"):
        PPOConfig.default().replace(observation="booms")


def test_a2c_preset_is_one_gradient_step_per_short_rollout():
    cfg = PPOConfig.a2c()
    assert (cfg.num_steps, cfg.update_epochs, cfg.num_minibatches, cfg.gae_lambda) == (5, 1, 1, 1.0)


def test_every_field_has_a_docstring_line():
    source = open(sys.modules[PPOConfig.__module__].__file__).read()
    for f in fields(PPOConfig):
        block = source.split(f"    {f.name}: ", 1)[1].splitlines()
        assert block[1].strip().startswith('"""'), f.name


def test_presets_lookup_and_round_trip():
    assert set(PRESETS) == {"default", "ppo-i", "ppo", "a2c"}
    for name in PRESETS:
        cfg = PPOConfig.preset(name)
        assert PPOConfig.from_dict(cfg.to_dict()) == cfg
    with pytest.raises(InvalidInputError, match="unknown preset 'ppo2'; choose one of default, ppo-i, ppo, a2c"):
        PPOConfig.preset("ppo2")


@pytest.mark.parametrize(
    "change, message",
    [
        ({"num_envs": 0}, "num_envs must be a positive integer"),
        ({"activation": "gelu"}, "activation must be one of"),
        ({"gamma": 1.5}, r"gamma must lie in \[0.0, 1.0\]"),
        ({"learning_rate": float("nan")}, "learning_rate must be a finite positive number"),
        ({"ent_coef": -0.1}, "ent_coef must be a finite number >= 0"),
        ({"num_minibatches": 10_000}, "exceeds the batch size"),
        ({"batch": 3}, "unknown PPOConfig field"),
    ],
)
def test_invalid_values_raise(change, message):
    with pytest.raises(InvalidInputError, match=message):
        PPOConfig().replace(**change)


def test_importing_the_config_does_not_import_torch():
    code = "import robocrane, robocrane.rl, sys; robocrane.rl.PPOConfig.ppo(); print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_cr2_reading_is_validated_and_named_like_the_envs():
    from robocrane.env.rewards import CR2_MODES
    from robocrane.rl.config import CR2_KINDS

    assert CR2_KINDS == CR2_MODES
    with pytest.raises(InvalidInputError, match=r"PPOConfig.cr2 must be one of"):
        PPOConfig.default().replace(cr2="straight")
