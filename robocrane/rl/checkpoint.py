"""One-file checkpoints: weights, config, observation statistics, environment version, training state.

Files are written with ``torch.save`` (atomically: a temporary file renamed over the target) and
read with ``torch.load(weights_only=True)``, which unpickles only tensors and plain containers, so a
checkpoint from an untrusted source cannot run code. Every problem reading one (missing, truncated,
corrupted, another format, other observation/action sizes, another environment version) raises
:class:`~robocrane.errors.ModelFileError` with the path and what to do.
"""

from __future__ import annotations

import numbers
import os
import pickle
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from robocrane._checks import check_path
from robocrane._files import output_file
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.rl.config import PRESETS, PPOConfig
from robocrane.rl.networks import ActorCritic, Policy
from robocrane.rl.normalization import ObsNormalizer

__all__ = ["FORMAT", "FORMAT_VERSION", "Checkpoint", "load_checkpoint", "load_policy", "retrain_command",
           "save_checkpoint"]

#: Tag stored in every checkpoint.
FORMAT = "robocrane-ppo-checkpoint"
#: Bumped when the layout changes.
FORMAT_VERSION = 1


@dataclass
class Checkpoint:
    """A loaded checkpoint.

    Attributes:
        policy: The policy, ready to act.
        env: Environment identity it was trained on (``{"id": ..., "version": ...}``).
        meta: Provenance (case, seed, steps, preset, ...).
        trainer: The trainer's ``state_dict()`` for resuming, or ``None`` (e.g. shipped policies).
    """

    policy: Policy
    env: dict[str, Any]
    meta: dict[str, Any] = field(default_factory=dict)
    trainer: dict[str, Any] | None = None


def save_checkpoint(
    path: str | os.PathLike[str],
    policy: Policy,
    env: dict[str, Any],
    meta: dict[str, Any] | None = None,
    trainer: dict[str, Any] | None = None,
) -> Path:
    """Write ``policy`` (and optionally the trainer state) to one file.

    Args:
        path: Target file (``.pt``); parent folders are created.
        policy: The policy to save.
        env: Environment identity, e.g. ``{"id": "robocrane/CraneLift-v2", "version": "2"}``.
        meta: Plain-data provenance (str, int, float, bool, lists, dicts).
        trainer: A :meth:`PPOTrainer.state_dict` to resume from, or ``None`` for a policy only.

    Returns:
        The written path.
    """
    normalizer = policy.obs_normalizer
    payload = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "config": policy.config.to_dict(),
        "obs_dim": policy.model.obs_dim,
        "act_dim": policy.model.act_dim,
        "model": policy.model.state_dict(),
        "obs_rms": None if normalizer is None else normalizer.rms.state_dict(),
        "env": dict(env),
        "meta": dict(meta or {}),
        "trainer": trainer,
    }
    with output_file(path, "the checkpoint", make_parents=True) as temporary:
        torch.save(payload, temporary)
    return Path(path)


def _read(path: Path) -> dict[str, Any]:
    if path.is_dir():
        raise ModelFileError(f"checkpoint {str(path)!r} is a folder; give the policy.pt or checkpoint.pt in it")
    if not path.is_file():
        raise ModelFileError(f"checkpoint {str(path)!r} does not exist; train one with `robocrane train -o DIR`")
    unreadable = f"checkpoint {str(path)!r} cannot be read (truncated, corrupted or not a torch file)"
    if not zipfile.is_zipfile(path):
        raise ModelFileError(f"{unreadable}: it is not a complete zip archive, which torch.save writes")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:  # weights_only refused an object (torch's message suggests not to)
        raise ModelFileError(f"{unreadable}: it holds objects other than tensors and plain data, which robocrane "
                             "does not unpickle") from exc
    except Exception as exc:  # torch raises RuntimeError, EOFError, zip errors ...
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ModelFileError(f"{unreadable}: {reason}") from exc
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ModelFileError(f"{str(path)!r} is a torch file but not a robocrane PPO checkpoint (no {FORMAT!r} tag)")
    if payload.get("format_version") != FORMAT_VERSION:
        raise ModelFileError(
            f"checkpoint {str(path)!r} has format version {payload.get('format_version')!r}, "
            f"this robocrane reads version {FORMAT_VERSION}; retrain it with `robocrane train`"
        )
    return payload


def load_checkpoint(
    path: str | os.PathLike[str],
    expected_env: dict[str, Any] | None = None,
    obs_dim: int | None = None,
    act_dim: int | None = None,
) -> Checkpoint:
    """Read a checkpoint written by :func:`save_checkpoint`.

    Args:
        path: The file.
        expected_env: If given, the checkpoint's environment ``id`` and ``version`` must equal it.
        obs_dim: If given, the observation length the policy must take.
        act_dim: If given, the action length the policy must produce.

    Returns:
        The policy with its provenance and (if saved) the trainer state.

    Raises:
        ModelFileError: Missing, unreadable, foreign, inconsistent or mismatched file.
    """
    for name, wanted in (("obs_dim", obs_dim), ("act_dim", act_dim)):
        if wanted is not None and (not isinstance(wanted, numbers.Integral) or isinstance(wanted, bool)):
            raise InvalidInputError(f"{name} must be an integer or None, got {wanted!r}")
    if expected_env is not None and not isinstance(expected_env, dict):
        raise InvalidInputError(f"expected_env must be a dict with 'id' and 'version', got {expected_env!r}")
    source = check_path(path, "checkpoint path")
    payload = _read(source)
    try:
        config = PPOConfig.from_dict(payload["config"])
        file_obs, file_act = payload["obs_dim"], payload["act_dim"]
        if not all(isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in (file_obs, file_act)):
            raise ValueError(f"obs_dim and act_dim must be positive integers, got {file_obs!r} and {file_act!r}")
        model = ActorCritic(file_obs, file_act, config.hidden, config.activation, config.init_log_std)
        model.load_state_dict(payload["model"])
        normalizer = None
        if payload["obs_rms"] is not None:
            normalizer = ObsNormalizer(file_obs)
            normalizer.rms.load_state_dict(payload["obs_rms"])
        env = dict(payload["env"])
        meta = dict(payload["meta"])
        bad = [name for name, tensor in model.state_dict().items() if not bool(torch.isfinite(tensor).all())]
        if bad:
            raise ValueError(f"non-finite weights in {', '.join(bad)}")
    except (KeyError, TypeError, ValueError, RuntimeError, InvalidInputError) as exc:
        reason = " ".join(str(exc).split())  # torch's load_state_dict message spans lines
        raise ModelFileError(f"checkpoint {str(source)!r} is inconsistent: {reason}") from exc
    for label, wanted, found in (("observation", obs_dim, file_obs), ("action", act_dim, file_act)):
        if wanted is not None and wanted != found:
            raise ModelFileError(
                f"checkpoint {str(source)!r} takes {label}s of length {found}, the environment has {wanted}"
            )
    if expected_env is not None:
        for key in ("id", "version"):
            if str(env.get(key)) != str(expected_env.get(key)):
                raise ModelFileError(
                    f"checkpoint {str(source)!r} was trained on environment {key} {env.get(key)!r}, "
                    f"this robocrane has {expected_env.get(key)!r}; retrain it with `{retrain_command(meta)}`"
                )
    policy = Policy(model, config, normalizer, meta={**meta, "env": env})
    return Checkpoint(policy, env, meta, payload.get("trainer"))


def retrain_command(meta: dict[str, Any]) -> str:
    """The ``robocrane train`` command that retrains a checkpoint with provenance ``meta`` (case, steps, preset,
    seed where recorded) on the installed environment."""
    case = meta.get("case")
    parts = ["robocrane train"]
    if isinstance(case, int) and not isinstance(case, bool):
        parts.append(f"--case {case}")
    steps = meta.get("global_step")
    if isinstance(steps, int) and not isinstance(steps, bool) and steps > 0:
        parts.append(f"--steps {steps}")
    preset = meta.get("preset")
    if isinstance(preset, str) and preset in PRESETS:
        parts.append(f"--preset {preset}")
    seed = meta.get("seed")
    if isinstance(seed, int) and not isinstance(seed, bool) and seed >= 0:
        parts.append(f"--seed {seed}")
    parts.append(f"-o runs/case{case}" if isinstance(case, int) and not isinstance(case, bool) else "-o runs/retrained")
    return " ".join(parts)


def load_policy(path: str | os.PathLike[str], expected_env: dict[str, Any] | None = None) -> Policy:
    """Just the policy of a checkpoint (see :func:`load_checkpoint`)."""
    return load_checkpoint(path, expected_env).policy
