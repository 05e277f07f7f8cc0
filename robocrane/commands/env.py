"""CLI commands of the env layer: ``robocrane env check`` and ``robocrane env render``.

gymnasium is optional (``pip install "robocrane[env]"``): it is imported inside the commands, and a
missing install is one clear error line (exit 1), not a traceback.
"""

from __future__ import annotations

import importlib.util
import warnings
from pathlib import Path
from typing import Any

import click

from robocrane.commands._common import print_json, print_table, simple_table
from robocrane.errors import BackendUnavailableError, RobocraneError


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    group.add_command(env_group)


def _require_gymnasium(command: str) -> None:
    try:
        import gymnasium  # noqa: F401
    except ImportError:
        raise BackendUnavailableError(
            f'`robocrane env {command}` needs gymnasium: pip install "robocrane[env]"') from None


@click.group("env")
def env_group() -> None:
    """The lifting environment (gymnasium): check it, draw an episode."""


@env_group.command("check")
@click.option("--case", type=click.IntRange(1, 4), default=None, help="Case study of section 5.1 (default: all).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seed of the rollout.")
@click.option("--steps", type=click.IntRange(min=1), default=200, show_default=True, help="Rollout steps.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
def check_command(case: int | None, seed: int, steps: int, as_json: bool) -> None:
    """Run gymnasium's env checker and a seeded random rollout on each case; fail on any warning.

    \b
    Example:   robocrane env check --case 2
    In Python: gymnasium.utils.env_checker.check_env(robocrane.env.CraneLiftEnv(case=2))
    """
    _require_gymnasium("check")
    from robocrane.env import ENV_ID
    from robocrane.env.check import check_case

    rows = [check_case(c, seed=seed, steps=steps) for c in ([case] if case else [1, 2, 3, 4])]
    if as_json:
        print_json(rows)
    else:
        table = simple_table("Case", "check_env", "Warnings", "Steps", "Episodes", "Return", "Pool/drawn")
        for r in rows:
            table.add_row(str(r["case"]), "passed" if r["passed"] else "FAILED", str(len(r["warnings"])),
                          str(r["steps"]), str(r["episodes"]), f"{r['return']:.2f}",
                          f"{r['pool_size']}/{r['pool_drawn']}")
        print_table(table, f"{ENV_ID} (steps, episodes and return of the seeded random rollout; "
                           "scenario pool: kept of drawn)")
    failed = [r for r in rows if not r["passed"]]
    for r in failed:
        for text in r["warnings"]:
            click.echo(f"case {r['case']}: {text}", err=True)
    if failed:
        raise RobocraneError(f"env check failed for case {', '.join(str(r['case']) for r in failed)}")


@env_group.command("render")
@click.option("--case", type=click.IntRange(1, 4), default=1, show_default=True, help="Case study of section 5.1.")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Picks the scenario.")
@click.option("--policy", type=click.Choice(["scripted", "random"]), default="scripted", show_default=True,
              help="Who moves the hook (ignored with --checkpoint).")
@click.option("--checkpoint", type=click.Path(dir_okay=False, exists=True, path_type=Path), default=None,
              help="A trained policy file (robocrane train) instead of --policy; needs torch.")
@click.option("-o", "--out", "image", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="Image to write (PNG, SVG or PDF by the suffix).")
def render_command(case: int, seed: int, policy: str, checkpoint: Path | None, image: Path) -> None:
    """Run one episode and draw it: top and side view of the site, containers, hook path and crane.

    \b
    Example:   robocrane env render --case 2 --seed 0 -o episode.png --policy scripted
    In Python: robocrane.env.render.save_episode(env, "episode.png") after an episode of env
    """
    _require_gymnasium("render")
    from robocrane.env import CraneLiftEnv, ScriptedPlanner
    from robocrane.env.render import run_episode, save_episode

    act: Any
    if checkpoint is not None:
        if importlib.util.find_spec("torch") is None:
            raise BackendUnavailableError('--checkpoint needs torch: pip install "robocrane[rl]"')
        from robocrane.rl.checkpoint import load_policy
        from robocrane.rl.runs import env_identity

        loaded = load_policy(checkpoint, expected_env=env_identity())
        env = CraneLiftEnv(case=case, observation=loaded.config.observation)
        act = loaded.act
        who = f"policy {checkpoint.name}"
    elif policy == "scripted":
        env = CraneLiftEnv(case=case)
        act = ScriptedPlanner(env)
        who = "the scripted planner"
    else:
        env = CraneLiftEnv(case=case)
        env.action_space.seed(seed)
        act = lambda obs: env.action_space.sample()  # noqa: E731
        who = "random actions"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # matplotlib's backend notes are not the user's concern
        result = run_episode(env, act, seed=seed)
        path = save_episode(env, image)
    outcome = "reached the target" if result["success"] else (
        "collided" if result["collision"] else "left the working space" if result["out_of_workspace"]
        else "ran out of steps")
    click.echo(f"case {case}, seed {seed}, {who}: {result['steps']} steps, return {result['return']:.2f}, "
               f"{outcome}; drawing: {path}")
