"""Training runs on disk: periodic validation evaluation, checkpoints, resume, and reading runs back.

A run folder holds ``run.json`` (what was asked: case, preset, config, seed, steps, evaluation
settings), ``history.json`` (the per-update records and the periodic evaluations),
``checkpoint.pt`` (latest weights + trainer state, for ``--resume``) and ``policy.pt`` (the final
policy). ``robocrane train`` and the ablation both go through :func:`run_training`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gymnasium.vector import VectorEnv

from robocrane._files import make_folder
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.rl.checkpoint import load_checkpoint, save_checkpoint
from robocrane.rl.config import PPOConfig
from robocrane.rl.evaluation import EvalResult, evaluate_vector, pool_vec
from robocrane.rl.history import write_json
from robocrane.rl.pools import EVAL_SEED, POOL_SCENARIOS
from robocrane.rl.ppo import PPOTrainer, UpdateRecord, train

__all__ = ["RunSettings", "RunSummary", "env_identity", "run_training"]

#: The files of a run folder (what ``--force`` replaces).
RUN_FILES = ("run.json", "history.json", "checkpoint.pt", "policy.pt")
#: (case, num_envs, seed) -> vector env; default :func:`robocrane.env.make_vec`.
EnvFn = Callable[[int, int, int], VectorEnv]


def _make_vec(case: int, num_envs: int, seed: int, observation: str = "paper", cr2: str = "progress") -> VectorEnv:
    import robocrane.env as env_module  # lazy: the env layer loads only when a run starts

    envs: VectorEnv = env_module.make_vec(case, num_envs, seed, observation=observation,
                                          rewards=env_module.RewardParams(cr2=cr2))
    return envs


def env_identity() -> dict[str, Any]:
    """The environment id and version stored in checkpoints: ``robocrane/CraneLift-v2`` -> version "2".

    The env layer bumps the id's version whenever its behaviour changes (docs/STYLE: bump
    ``CraneLift-v2``), so a policy trained on another version is refused, with the command that retrains it,
    rather than silently misused.
    """
    import robocrane.env as env_module

    env_id = str(env_module.ENV_ID)
    version = getattr(env_module, "ENV_VERSION", env_id.rpartition("-v")[2])
    return {"id": env_id, "version": str(version)}


@dataclass(frozen=True)
class RunSettings:
    """What a run is asked to do."""

    case: int
    """Case study 1-4 (or any id the env function understands)."""
    steps: int
    """Total environment steps."""
    seed: int = 0
    """Training seed."""
    preset: str = "default"
    """Name of the preset the config came from (recorded only)."""
    eval_every: int = 20_000
    """Environment steps between validation evaluations (0: only at the end)."""
    eval_episodes: int = 100
    """Validation scenarios per evaluation: the validation pool's first ones (docs/rl.md, "Three pools")."""
    eval_seed: int | None = None
    """None: the validation pool's first ``eval_episodes`` scenarios; a seed draws them from it instead."""
    checkpoint_every: int = 100_000
    """Environment steps between checkpoints (and always at the end)."""
    stop_success: float | None = None
    """Stop early once a validation evaluation reaches this success ratio (None: never)."""


@dataclass
class RunSummary:
    """What :func:`run_training` did."""

    out_dir: Path | None
    history: list[UpdateRecord]
    evals: list[dict[str, Any]] = field(default_factory=list)
    global_step: int = 0
    train_time_s: float = 0.0
    final: EvalResult | None = None


def run_training(
    settings: RunSettings,
    config: PPOConfig,
    out_dir: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: Callable[[PPOTrainer, dict[str, Any] | None], None] | None = None,
    env_fn: EnvFn | None = None,
    env_id: dict[str, Any] | None = None,
    force: bool = False,
) -> RunSummary:
    """Train on one case with periodic validation evaluation, checkpoints and optional resume.

    Args:
        settings: Case, steps, seed and evaluation / checkpoint cadence.
        config: PPO hyperparameters.
        out_dir: Run folder (created); ``None`` keeps everything in memory. A folder that already holds a
            run is refused unless ``resume`` or ``force`` is given (issue 14: a forgotten ``--resume`` wiped
            a long run).
        resume: Continue from ``out_dir/checkpoint.pt`` (the run's settings must match).
        progress: Called after every update with the trainer and the evaluation just made (or None).
        env_fn: ``(case, num_envs, seed) -> VectorEnv``; default :func:`robocrane.env.make_vec`.
        env_id: Environment identity stored in checkpoints; default :func:`env_identity`.
        force: Start a new run in ``out_dir`` even if it holds one: the old run's files are deleted first.

    Returns:
        History, evaluations, step count, training time and the final evaluation.

    Raises:
        InvalidInputError: Bad settings, ``resume`` without a checkpoint / with other settings, ``resume``
            with ``force``, or a folder holding a run without either.
        ModelFileError: An unreadable checkpoint when resuming.
    """
    if env_fn is None and settings.eval_seed is None and settings.eval_episodes > POOL_SCENARIOS:
        raise InvalidInputError(f"eval_episodes must be at most {POOL_SCENARIOS} (the validation pool's scenarios), "
                                f"got {settings.eval_episodes}")
    make = env_fn or (lambda case, num_envs, seed: _make_vec(case, num_envs, seed, config.observation,
                                                                          config.cr2))
    identity = (
        env_id if env_id is not None else (env_identity() if env_fn is None else {"id": "custom", "version": "0"})
    )
    folder = None if out_dir is None else Path(out_dir)
    request = {"settings": settings.__dict__, "config": config.to_dict()}
    state, evals = _prepare(folder, request, resume, force)
    if env_fn is None:
        eval_envs = pool_vec(settings.case, settings.eval_episodes, "validation", config.observation)
        eval_seed = settings.eval_seed
    else:  # a custom env draws its scenarios by seed
        eval_seed = EVAL_SEED if settings.eval_seed is None else settings.eval_seed
        eval_envs = make(settings.case, settings.eval_episodes, eval_seed)
    next_eval = _next_mark(state["global_step"] if state else 0, settings.eval_every)
    next_ckpt = _next_mark(state["global_step"] if state else 0, settings.checkpoint_every)
    meta = {"case": settings.case, "seed": settings.seed, "preset": settings.preset}

    def after_update(trainer: PPOTrainer) -> bool:
        nonlocal next_eval, next_ckpt
        done = trainer.global_step >= settings.steps
        entry = None
        if (settings.eval_every and trainer.global_step >= next_eval) or done:
            result = evaluate_vector(trainer.policy, eval_envs, eval_seed, case=settings.case)
            entry = {"global_step": trainer.global_step, "train_time_s": trainer.train_time_s,
                     "train_cpu_s": trainer.train_cpu_s, **result.to_dict()}
            evals.append(entry)
            next_eval = _next_mark(trainer.global_step, settings.eval_every)
        stop = entry is not None and settings.stop_success is not None and entry["success"] >= settings.stop_success
        if folder is not None and (trainer.global_step >= next_ckpt or done or stop):
            _save(folder, trainer, identity, {**meta, "global_step": trainer.global_step}, evals)
            next_ckpt = _next_mark(trainer.global_step, settings.checkpoint_every)
        if progress is not None:
            progress(trainer, entry)
        return stop

    try:
        result = train(
            make(settings.case, config.num_envs, settings.seed),
            config,
            settings.steps,
            settings.seed,
            callback=after_update,
            resume=state,
        )
    finally:
        eval_envs.close()
    if folder is not None:
        save_checkpoint(folder / "policy.pt", result.policy, identity, {**meta, "global_step": result.global_step})
    final = None
    if evals:
        timing = ("global_step", "train_time_s", "train_cpu_s")
        final = EvalResult(**{k: v for k, v in evals[-1].items() if k not in timing})
    return RunSummary(folder, result.history, evals, result.global_step, result.train_time_s, final)


def _next_mark(step: int, every: int) -> int:
    return (step // every + 1) * every if every > 0 else 2**62


def _prepare(folder: Path | None, request: dict[str, Any], resume: bool,
             force: bool) -> tuple[dict[str, Any] | None, list[Any]]:
    """Create the run folder (or check it for resume); the trainer state and past evaluations.

    Every check comes before anything is written: a refused run leaves the disk as it was.
    """
    if resume and force:
        raise InvalidInputError("give either --resume (continue the run) or --force (replace it), not both")
    if folder is None:
        if resume:
            raise InvalidInputError("resume needs a run folder (-o DIR)")
        return None, []
    if not resume:
        held = [name for name in RUN_FILES if (folder / name).exists()]
        if held and not force:
            raise InvalidInputError(f"{str(folder)!r} already holds a training run ({', '.join(held)}): continue it "
                                    "with --resume, or replace it with --force")
        make_folder(folder, "the run folder")
        for name in held:
            _remove(folder / name)
        write_json(folder / "run.json", request)
        return None, []
    checkpoint = folder / "checkpoint.pt"
    if not checkpoint.is_file():
        raise InvalidInputError(f"cannot resume: {str(checkpoint)!r} does not exist (start the run without --resume)")
    saved = json.loads((folder / "run.json").read_text())
    for key in ("case", "seed"):
        if saved["settings"][key] != request["settings"][key]:
            raise InvalidInputError(
                f"cannot resume {str(folder)!r}: it was run with {key}={saved['settings'][key]}, "
                f"not {request['settings'][key]}"
            )
    if saved["config"] != request["config"]:
        raise InvalidInputError(f"cannot resume {str(folder)!r}: the PPO config differs from the one it was run with")
    ckpt = load_checkpoint(checkpoint)
    if ckpt.trainer is None:
        raise ModelFileError(f"{str(checkpoint)!r} holds no trainer state to resume from")
    write_json(folder / "run.json", request)  # the step budget may have grown
    evals = (
        json.loads((folder / "history.json").read_text()).get("evals", [])
        if (folder / "history.json").is_file()
        else []
    )
    return ckpt.trainer, evals


def _remove(path: Path) -> None:
    try:
        path.unlink()
    except OSError as exc:
        raise ModelFileError(f"cannot replace the run: cannot delete {path}: {exc.strerror}") from exc


def _save(folder: Path, trainer: PPOTrainer, identity: dict[str, Any], meta: dict[str, Any], evals: list[Any]) -> None:
    save_checkpoint(folder / "checkpoint.pt", trainer.policy, identity, meta, trainer=trainer.state_dict())
    write_json(folder / "history.json", {"updates": [r.__dict__ for r in trainer.history], "evals": evals})
