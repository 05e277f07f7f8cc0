"""The actor and critic of Figure 4 and the deployable :class:`Policy` (torch).

Actor: ``obs_dim-64-64-act_dim`` giving the mean of a Gaussian with a state-independent log-std;
critic: ``obs_dim-64-64-1``. Two separate networks, as in the paper (no shared trunk). Weights are
initialized orthogonally (gain sqrt(2) in the hidden layers, 0.01 on the actor's output so the first
policy is centred, 1 on the critic's output), the usual PPO initialization.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
import torch
from torch import nn
from torch.distributions import Normal

from robocrane.errors import InvalidInputError
from robocrane.rl.config import PPOConfig
from robocrane.rl.normalization import ObsNormalizer

__all__ = ["ActorCritic", "Policy"]

_HALF_LOG_2PI = 0.5 * math.log(2.0 * math.pi)


def _layer(n_in: int, n_out: int, gain: float) -> nn.Linear:
    layer = nn.Linear(n_in, n_out)
    nn.init.orthogonal_(layer.weight, gain)
    nn.init.zeros_(layer.bias)
    return layer


class MLP(nn.Sequential):
    """Linear layers with an activation between them, in ``nn.Sequential``'s layout (its ``state_dict`` keys are
    the checkpoints'), evaluated by one loop that training and acting share.

    Each linear layer is the kernel ``F.linear`` itself calls (``addmm`` on a batch; on one observation
    ``addmv``, which adds the bias in the same call, to the same bits) and the activation a function, so a
    forward pass makes no module calls: a planning rollout evaluates the actor once per env step on one
    observation, where the modules' call machinery cost several times the arithmetic (docs/planning.md,
    "Planning time").
    """

    def __init__(self, n_in: int, hidden: int, n_out: int, activation: str, out_gain: float):
        act: type[nn.Module] = nn.Tanh if activation == "tanh" else nn.ReLU
        root2 = math.sqrt(2.0)
        super().__init__(_layer(n_in, hidden, root2), act(), _layer(hidden, hidden, root2), act(),
                         _layer(hidden, n_out, out_gain))
        # in place: the product that an activation overwrites is needed by no backward pass (addmm's gradient
        # reads its inputs; tanh's and relu's their own result)
        self.activation = torch.tanh_ if activation == "tanh" else torch.relu_
        self._read_layers()

    def _read_layers(self) -> None:
        # The layers' own parameter objects (optimizers and load_state_dict update them in place), read once
        # here rather than through nn.Module's attribute lookup on every pass.
        self.layers = tuple((m.weight, m.bias) for m in self if isinstance(m, nn.Linear))
        # The same tensors detached: they share the parameters' storage, so every in-place update shows, and a
        # pass over them records no autograd graph in any grad mode (see :meth:`infer`). A conversion such as
        # ``.to(...)`` or ``.double()`` gives the parameters new storage: read the layers again after one.
        self.detached_layers = tuple((w.detach(), b.detach()) for w, b in self.layers)

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Unpickling and ``copy.deepcopy``: a copied parameter gets storage of its own (``Parameter.__deepcopy__``
        clones), so the layers are read again from the copy's modules."""
        super().__setstate__(state)
        self._read_layers()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The network on ``(obs_dim,)`` or ``(batch, obs_dim)`` inputs."""
        return self.run(self.layers, x)

    def infer(self, x: torch.Tensor) -> torch.Tensor:
        """:meth:`forward`'s values without autograd, outside any grad mode: the pass over the parameters'
        detached tensors. Acting on one observation needs no ``torch.inference_mode`` then, whose entry costs
        about as much as a layer (docs/planning.md, "Planning time")."""
        return self.run(self.detached_layers, x)

    def run(self, layers: tuple[tuple[torch.Tensor, torch.Tensor], ...], x: torch.Tensor) -> torch.Tensor:
        """The pass over ``layers`` ``((weight, bias), ...)``, an activation after each but the last."""
        one, activation, last = x.dim() == 1, self.activation, len(layers) - 1
        for i, (w, b) in enumerate(layers):
            x = torch.addmv(b, w, x) if one else torch.addmm(b, x, w.t())
            if i < last:
                x = activation(x)
        return x


class ActorCritic(nn.Module):
    """Actor (Gaussian mean + log-std) and critic of Figure 4.

    Args:
        obs_dim: Observation length (14 for the lifting task).
        act_dim: Action length (3: boom-tip displacement per axis).
        hidden: Width of both hidden layers (64).
        activation: "tanh" or "relu".
        init_log_std: Initial log-std of every action dimension.
    """

    def __init__(
        self, obs_dim: int, act_dim: int, hidden: int = 64, activation: str = "tanh", init_log_std: float = 0.0
    ):
        super().__init__()
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.actor = MLP(obs_dim, hidden, act_dim, activation, 0.01)
        self.critic = MLP(obs_dim, hidden, 1, activation, 1.0)
        self.log_std = nn.Parameter(torch.full((act_dim,), float(init_log_std)))

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        """V_phi(s), shape ``(batch,)``."""
        return self.critic(obs).squeeze(-1)

    def distribution(self, obs: torch.Tensor) -> Normal:
        """The Gaussian policy pi(. | s) (independent per action dimension)."""
        mean = self.actor(obs)
        return Normal(mean, self.log_std.expand_as(mean).exp())

    def act(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Sample actions: ``(action, log pi(action | s), V(s))``, shapes ``(b, act_dim)``, ``(b,)``, ``(b,)``.

        The Gaussian is written out (``a = mu + sigma * z``, ``log pi = sum(-z^2 / 2 - log sigma - log(2 pi) / 2)``)
        instead of building a ``torch.distributions.Normal`` per call: the rollout calls this once per
        vector step, and the object costs more than the arithmetic. Tests check it against ``Normal``.
        """
        mean = self.actor(obs)
        noise = torch.randn_like(mean)
        action = mean + self.log_std.exp() * noise
        logp = (-0.5 * noise.square() - self.log_std - _HALF_LOG_2PI).sum(-1)
        return action, logp, self.value(obs)

    def evaluate(self, obs: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """``(log pi(action | s), entropy, V(s))`` for the update, each shape ``(b,)`` (Gaussian written out)."""
        mean = self.actor(obs)
        z = (action - mean) * torch.exp(-self.log_std)
        logp = (-0.5 * z.square() - self.log_std - _HALF_LOG_2PI).sum(-1)
        entropy = (0.5 + _HALF_LOG_2PI + self.log_std).sum().expand(logp.shape)
        return logp, entropy, self.value(obs)


class Policy:
    """A trained actor ready to drive an environment: observation normalization + deterministic mean.

    Args:
        model: The actor-critic.
        config: The configuration it was trained with.
        obs_normalizer: Running observation statistics, or ``None`` when trained without them.
        meta: Free-form provenance (case, seed, steps, environment id and version).
    """

    def __init__(
        self,
        model: ActorCritic,
        config: PPOConfig,
        obs_normalizer: ObsNormalizer | None = None,
        meta: dict[str, Any] | None = None,
    ):
        self.model = model
        self.config = config
        self.obs_normalizer = obs_normalizer
        self.meta: dict[str, Any] = dict(meta or {})

    @classmethod
    def new(cls, obs_dim: int, act_dim: int, config: PPOConfig) -> Policy:
        """A freshly initialized (untrained) policy; torch's global RNG draws the weights."""
        model = ActorCritic(obs_dim, act_dim, config.hidden, config.activation, config.init_log_std)
        return cls(model, config, ObsNormalizer(obs_dim) if config.obs_norm else None)

    def normalize(self, obs: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """The network input for raw observations (identity without observation normalization)."""
        if self.obs_normalizer is None:
            return np.ascontiguousarray(obs, dtype=np.float32)
        return self.obs_normalizer(obs)

    def act(self, obs: npt.ArrayLike, deterministic: bool = True,
            generator: torch.Generator | None = None) -> npt.NDArray[np.float32]:
        """Actions in [-1, 1] for raw observations of shape ``(obs_dim,)`` or ``(n, obs_dim)``.

        The mean is the actor's :meth:`MLP.infer` (the forward pass over its detached parameters: no autograd, no
        grad mode to enter, no ``nn.Module.__call__``) and needs no ``Normal``: a planning rollout calls this once
        per env step.

        Args:
            obs: Raw environment observations.
            deterministic: The Gaussian's mean (evaluation) instead of a sample.
            generator: The random numbers of a sample (default torch's global generator).

        Returns:
            Clipped actions, shape ``(act_dim,)`` or ``(n, act_dim)``, float32.

        Raises:
            InvalidInputError: For observations that are not finite real numbers of that shape.
        """
        x = torch.from_numpy(self.normalize(self._check_obs(obs)))
        mean = self.model.actor.infer(x)
        if deterministic:
            return mean.clamp_(-1.0, 1.0).numpy()
        with torch.inference_mode():
            std = self.model.log_std.detach().expand_as(mean).exp()
            return torch.normal(mean, std, generator=generator).clamp_(-1.0, 1.0).numpy()  # Normal(mean, std).sample()

    def _check_obs(self, obs: npt.ArrayLike) -> npt.NDArray[Any]:
        n = self.model.obs_dim
        try:
            arr = np.asarray(obs)
        except (TypeError, ValueError) as exc:  # ragged or unconvertible
            raise InvalidInputError(f"observations must be an array of shape ({n},) or (n, {n}), got {obs!r}") from exc
        if arr.dtype.kind not in "fiu" or arr.ndim not in (1, 2) or arr.shape[-1] != n:
            raise InvalidInputError(f"observations must be real numbers of shape ({n},) or (n, {n}), got "
                                    f"{arr.dtype} of shape {arr.shape}")
        if not np.isfinite(arr).all():
            raise InvalidInputError("observations must be finite (no NaN or infinity)")
        return arr

    @property
    def std(self) -> npt.NDArray[np.float64]:
        """Current action std per dimension (action units)."""
        return self.model.log_std.detach().exp().double().numpy()

