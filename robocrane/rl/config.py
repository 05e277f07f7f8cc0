"""PPOConfig: every hyperparameter and every PPO-I improvement of the paper as one switch.

The paper (section 3.4) improves plain PPO with six changes; each is a field here so that the
ablation can turn them off one at a time:

1. ``norm_adv``: advantage normalization over the whole batch (Tucker et al., 2018);
2. ``reward_scaling``: rewards divided by the running std of the discounted return (Engstrom et al., 2020);
3. ``entropy_bonus`` (with ``ent_coef``): an entropy bonus in the actor loss (Lapan, 2018);
4. ``grad_clip`` (with ``max_grad_norm``): gradient-norm clipping (Pascanu et al., 2013);
5. ``anneal_lr``: linear learning-rate decay to zero over the run;
6. ``adam_eps`` = 1e-5 and ``activation`` = "tanh" instead of PPO's 1e-8 and "relu".

This module imports nothing heavy (no torch), so the CLI can list presets without the ``rl`` extra.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np

from robocrane.errors import InvalidInputError

__all__ = ["ACTIVATIONS", "CR2_KINDS", "OBSERVATION_KINDS", "PRESETS", "PPOConfig", "observation_of"]

#: Activation names the networks understand.
ACTIVATIONS = ("tanh", "relu")

#: Observation kinds of the lifting env (``robocrane.env.world.OBSERVATIONS``, named here without importing it).
OBSERVATION_KINDS = ("paper", "crane")

#: Readings of the lifting env's CR2 reward (``robocrane.env.rewards.CR2_MODES``, named here without importing it).
CR2_KINDS = ("progress", "cosine", "around")


#: Boolean switches of :class:`PPOConfig` (the PPO-I improvements, observation normalization, the curriculum).
_FLAGS = ("anneal_lr", "norm_adv", "reward_scaling", "entropy_bonus", "grad_clip", "obs_norm", "curriculum")
_POSITIVE_INTS = ("num_envs", "num_steps", "num_minibatches", "update_epochs", "hidden", "torch_threads",
                  "demo_epochs")
#: Bound of |init_log_std|: e^10 is a std of 22,026 action units, far past any use (actions are clipped to [-1, 1]).
MAX_ABS_LOG_STD = 10.0


@dataclass(frozen=True)
class PPOConfig:
    """Hyperparameters of PPO / PPO-I (cleanrl's ``ppo_continuous_action.py`` naming where it exists)."""

    num_envs: int = 16
    """Environments stepped in parallel (one vector environment)."""
    num_steps: int = 128
    """Rollout length per environment and update; the batch holds ``num_envs * num_steps`` transitions."""
    num_minibatches: int = 4
    """Minibatches per epoch."""
    update_epochs: int = 10
    """Passes over the batch per update (K in the PPO paper)."""
    learning_rate: float = 3e-4
    """Adam learning rate at the start of training."""
    anneal_lr: bool = True
    """PPO-I: decay the learning rate linearly to 0 over the requested steps."""
    adam_eps: float = 1e-5
    """PPO-I: Adam's epsilon (the paper: 1e-5 instead of PPO's 1e-8)."""
    activation: str = "tanh"
    """PPO-I: hidden-layer activation, "tanh" (the paper) or "relu" (plain PPO)."""
    gamma: float = 0.99
    """Discount factor (equations 10-11)."""
    gae_lambda: float = 0.95
    """GAE bias-variance parameter lambda (equation 10)."""
    clip_coef: float = 0.2
    """Clip range epsilon of the surrogate (equation 9)."""
    norm_adv: bool = True
    """PPO-I: normalize the advantages over the whole batch before the policy update."""
    reward_scaling: bool = True
    """PPO-I: divide rewards by the running std of the discounted return."""
    entropy_bonus: bool = True
    """PPO-I: add ``ent_coef`` times the policy entropy to the maximized actor objective."""
    ent_coef: float = 0.01
    """Entropy coefficient, used only when ``entropy_bonus`` is on."""
    grad_clip: bool = True
    """PPO-I: clip the global gradient norm to ``max_grad_norm``."""
    max_grad_norm: float = 0.5
    """Gradient-norm bound, used only when ``grad_clip`` is on."""
    vf_coef: float = 0.5
    """Weight of the critic's MSE (equation 13) in the summed loss."""
    init_log_std: float = 0.0
    """Initial state-independent log-std of the Gaussian policy (0: std 1 in action units)."""
    obs_norm: bool = False
    """Normalize observations by running mean and std (not one of the paper's improvements)."""
    hidden: int = 64
    """Width of both hidden layers of the actor and the critic (Figure 4: 64)."""
    observation: str = "paper"
    """The lifting env's observation: "paper" (the 14 states of section 3.4) or "crane" (and 11 states of the crane)."""
    cr2: str = "progress"
    """The lifting env's CR2 reward while training: "progress" (towards the target), "cosine" (Table 3's
    literal entry) or "around" (progress around the slew axis; robocrane.env.rewards). Evaluation counts
    successes, which no reward reading changes."""
    curriculum: bool = False
    """Draw more training scenarios of the setups whose episodes fail (robocrane.rl.curriculum; lifting env only)."""
    torch_threads: int = 1
    """Torch intra-op threads; 1 lets two seeds run side by side on two cores."""
    demos: int = 0
    """Scripted planner episodes of the training pool whose actions and returns the networks are fitted to
    before PPO starts (robocrane.rl.demos; lifting env only); 0: none. Their steps count in the run's steps."""
    demo_epochs: int = 20
    """Passes over the demonstrations when ``demos`` > 0."""

    def __post_init__(self) -> None:
        self._normalize_numbers()
        for name in _FLAGS:
            if not isinstance(getattr(self, name), bool):
                raise InvalidInputError(f"PPOConfig.{name} must be True or False, got {getattr(self, name)!r}")
        for name in _POSITIVE_INTS:
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise InvalidInputError(f"PPOConfig.{name} must be a positive integer, got {value!r}")
        if not isinstance(self.demos, int) or isinstance(self.demos, bool) or self.demos < 0:
            raise InvalidInputError(f"PPOConfig.demos must be an integer >= 0, got {self.demos!r}")
        if self.num_minibatches > self.num_envs * self.num_steps:
            raise InvalidInputError(
                f"PPOConfig.num_minibatches ({self.num_minibatches}) exceeds the batch size "
                f"num_envs * num_steps = {self.num_envs * self.num_steps}"
            )
        if self.observation not in OBSERVATION_KINDS:
            raise InvalidInputError(f"PPOConfig.observation must be one of {OBSERVATION_KINDS}, got "
                                    f"{self.observation!r}")
        if self.cr2 not in CR2_KINDS:
            raise InvalidInputError(f"PPOConfig.cr2 must be one of {CR2_KINDS}, got {self.cr2!r}")
        if self.activation not in ACTIVATIONS:
            raise InvalidInputError(f"PPOConfig.activation must be one of {ACTIVATIONS}, got {self.activation!r}")
        for name, low, high in (("gamma", 0.0, 1.0), ("gae_lambda", 0.0, 1.0)):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and low <= value <= high):
                raise InvalidInputError(f"PPOConfig.{name} must lie in [{low}, {high}], got {value!r}")
        for name in ("learning_rate", "adam_eps", "clip_coef", "max_grad_norm"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InvalidInputError(f"PPOConfig.{name} must be a finite positive number, got {value!r}")
        for name in ("ent_coef", "vf_coef"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise InvalidInputError(f"PPOConfig.{name} must be a finite number >= 0, got {value!r}")
        if not (isinstance(self.init_log_std, int | float) and abs(self.init_log_std) <= MAX_ABS_LOG_STD):
            raise InvalidInputError(f"PPOConfig.init_log_std must lie in [-{MAX_ABS_LOG_STD}, {MAX_ABS_LOG_STD}] "
                                    f"(a std of e^{MAX_ABS_LOG_STD} action units at most), got {self.init_log_std!r}")

    def _normalize_numbers(self) -> None:
        """numpy integers and floats (from arrays, JSON readers) as the Python ints and floats of the fields."""
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.bool_):
                object.__setattr__(self, f.name, bool(value))
            elif isinstance(value, bool):
                continue
            elif isinstance(value, np.integer):
                object.__setattr__(self, f.name, int(value))
            elif isinstance(value, np.floating):
                object.__setattr__(self, f.name, float(value))

    @property
    def batch_size(self) -> int:
        """Transitions per update, ``num_envs * num_steps``."""
        return self.num_envs * self.num_steps

    @classmethod
    def ppo(cls) -> PPOConfig:
        """Plain PPO (Schulman et al., 2017): every PPO-I improvement off, Adam eps 1e-8, ReLU."""
        return cls(
            anneal_lr=False,
            adam_eps=1e-8,
            activation="relu",
            norm_adv=False,
            reward_scaling=False,
            entropy_bonus=False,
            grad_clip=False,
        )

    @classmethod
    def ppo_i(cls) -> PPOConfig:
        """The paper's PPO-I bundle exactly: all six improvements on, Adam eps 1e-5, tanh."""
        return cls()

    @classmethod
    def default(cls) -> PPOConfig:
        """What trains best on robocrane's lifting environment: PPO-I observing the crane, started from the
        scripted planner's demonstrations, initial std e^-1.

        Measured (docs/rl.md, "What trains best here"): on CraneLift-v2 the paper's 14 states do not say
        where the crane stands or how its booms lie, and policies trained on them stall at 0.7-0.85; with the
        crane's 11 states (``observation="crane"``) cases 3 and 4 reach 0.98-0.99, but a third of the seeds
        stall near 0.87 on one setup, where the load must go round the slew axis. Cloning 2,048 scripted
        episodes first (``demos``) shows the policy the way round; with the std of e^-1 (0.37 m) every seed of
        every case then reaches 0.99 on the test pool, with e^-0.5 (0.61 m) 7 of 12 runs do.
        ReLU instead of tanh stalled in 2 of 6 seeds of case 2 (v0), so the paper's tanh is kept.
        """
        return cls(init_log_std=-1.0, observation="crane", demos=2048)

    @classmethod
    def a2c(cls) -> PPOConfig:
        """A2C in the same code: one gradient step per 5-step rollout, where the clipped ratio is exactly 1.

        With one epoch and one minibatch the surrogate's gradient equals the vanilla policy gradient
        ``A * grad log pi`` (the ratio is 1 at the only evaluation point), so this is A2C with Adam.
        """
        return cls(
            num_steps=5,
            num_minibatches=1,
            update_epochs=1,
            learning_rate=7e-4,
            gae_lambda=1.0,
            norm_adv=False,
            reward_scaling=False,
            entropy_bonus=False,
            activation="tanh",
        )

    @classmethod
    def preset(cls, name: str) -> PPOConfig:
        """The preset called ``name`` (one of :data:`PRESETS`).

        Raises:
            InvalidInputError: For an unknown name; the message lists the known ones.
        """
        factory = PRESETS.get(name) if isinstance(name, str) else None
        if factory is None:
            raise InvalidInputError(f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
        return factory()

    def replace(self, **changes: Any) -> PPOConfig:
        """A copy with ``changes`` applied (validated again).

        Raises:
            InvalidInputError: For an unknown field name or an invalid value.
        """
        known = {f.name for f in fields(self)}
        unknown = sorted(set(changes) - known)
        if unknown:
            raise InvalidInputError(f"unknown PPOConfig field(s) {unknown}; known fields: {sorted(known)}")
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (JSON- and checkpoint-safe)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PPOConfig:
        """Rebuild a config from :meth:`to_dict` output.

        Raises:
            InvalidInputError: For unknown fields or invalid values.
        """
        if not isinstance(data, dict) or not all(isinstance(key, str) for key in data):
            raise InvalidInputError(f"a PPOConfig is rebuilt from a dict of field names, got {data!r}")
        return cls().replace(**data)


#: Preset name -> factory, in the order the docs list them.
PRESETS = {
    "default": PPOConfig.default,
    "ppo-i": PPOConfig.ppo_i,
    "ppo": PPOConfig.ppo,
    "a2c": PPOConfig.a2c,
}


def observation_of(actor: Any) -> str:
    """The lifting env's observation ``actor`` acts on: its ``config.observation`` ("paper" or "crane"), or
    "paper" for an actor without a config (an adapter around another library, a scripted actor)."""
    return str(getattr(getattr(actor, "config", None), "observation", "paper"))
