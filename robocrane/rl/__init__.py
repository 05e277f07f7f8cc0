"""PPO / PPO-I for the lifting task (optional extra ``robocrane[rl]``: torch).

``from robocrane.rl import PPOConfig`` works without torch; everything else (``train``,
``evaluate``, checkpoints, the shipped policies) imports torch on first access; ``run_sweep`` runs on Ray
(``robocrane[sweep]``), imported when a sweep starts.

>>> from robocrane.rl import PPOConfig
>>> PPOConfig.ppo().activation, PPOConfig.ppo_i().activation
('relu', 'tanh')
"""

from __future__ import annotations

import importlib
from typing import Any

from robocrane.rl.config import PRESETS, PPOConfig

__all__ = [
    "PRESETS",
    "Checkpoint",
    "EvalResult",
    "Policy",
    "PPOConfig",
    "Sweep",
    "SweepResult",
    "SweepTask",
    "TrainResult",
    "UpdateRecord",
    "compute_gae",
    "evaluate",
    "load_checkpoint",
    "load_policy",
    "load_sweep",
    "run_sweep",
    "save_checkpoint",
    "shipped_policy",
    "train",
]

# name -> module that defines it; loaded on first attribute access (PEP 562) so torch stays optional.
_LAZY = {
    "Checkpoint": "checkpoint",
    "load_checkpoint": "checkpoint",
    "load_policy": "checkpoint",
    "save_checkpoint": "checkpoint",
    "EvalResult": "evaluation",
    "evaluate": "evaluation",
    "Policy": "networks",
    "TrainResult": "ppo",
    "UpdateRecord": "ppo",
    "train": "ppo",
    "compute_gae": "losses",
    "shipped_policy": "shipped",
    "Sweep": "sweep_file",
    "SweepTask": "sweep_file",
    "load_sweep": "sweep_file",
    "SweepResult": "sweep",
    "run_sweep": "sweep",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'robocrane.rl' has no attribute {name!r}")
    return getattr(importlib.import_module(f"robocrane.rl.{module}"), name)
