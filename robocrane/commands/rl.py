"""CLI commands of the rl layer: ``train``, ``evaluate``, ``lift`` and ``plot-training``.

Torch is the optional extra ``robocrane[rl]``: it is imported inside the commands, and a missing
install gives one line saying what to install. Each command parses, makes one library call
(:mod:`robocrane.rl`) and renders the answer.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import click
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from robocrane.commands._common import json_option, print_json, print_table, simple_table, stderr_console
from robocrane.errors import BackendUnavailableError, InvalidInputError
from robocrane.rl.config import PRESETS, PPOConfig
from robocrane.rl.overrides import parse_overrides

#: Table 6 of the paper: case -> (success ratio, xi_ac [m]).
PAPER_TABLE6 = {1: (1.00, 0.76), 2: (0.97, 0.74), 3: (0.99, 0.75), 4: (0.99, 0.77)}
CASES = (1, 2, 3, 4)


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    for command in (train_command, evaluate_command, lift_command, plot_training_command):
        group.add_command(command)


def _require_torch(command: str) -> None:
    """Import torch (and gymnasium) now, or raise the one-line install hint."""
    try:
        import gymnasium  # noqa: F401
        import torch  # noqa: F401
    except ImportError as exc:
        raise BackendUnavailableError(
            f'`robocrane {command}` needs torch and gymnasium: pip install "robocrane[rl]" ({exc})'
        ) from exc


def _parse_overrides(items: tuple[str, ...]) -> dict[str, Any]:
    """``KEY=VALUE`` strings -> typed PPOConfig changes (:func:`robocrane.rl.overrides.parse_overrides`)."""
    try:
        return parse_overrides(items)
    except InvalidInputError as exc:
        raise click.BadParameter(str(exc), param_hint="--set") from None


# -- train -------------------------------------------------------------------------------------
@click.command("train")
@click.option("--case", type=click.IntRange(1, 4), default=1, show_default=True, help="Case study of section 5.1.")
@click.option("--steps", type=click.IntRange(min=1), default=300_000, show_default=True, help="Environment steps.")
@click.option("--preset", type=click.Choice(list(PRESETS)), default="default", show_default=True,
              help="Hyperparameter preset: default (measured best), ppo-i (the paper), ppo, a2c.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Override one PPOConfig field, e.g. --set activation=tanh (repeatable).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Training seed.")
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Run folder: run.json, history.json, checkpoint.pt, policy.pt.")
@click.option("--resume", is_flag=True, help="Continue the run in --out from its checkpoint.")
@click.option("--force", is_flag=True, help="Replace the run in --out (its files are deleted first).")
@click.option("--eval-every", type=click.IntRange(min=0), default=20_000, show_default=True,
              help="Steps between evaluations on the validation pool (0: only at the end).")
@click.option("--eval-episodes", type=click.IntRange(1, 1000), default=100, show_default=True,
              help="Validation scenarios per evaluation (the pool's first ones, at most 1000).")
@click.option("--checkpoint-every", type=click.IntRange(min=1), default=100_000, show_default=True,
              help="Steps between checkpoints (always one at the end).")
@click.option("--stop-at", type=click.FloatRange(0, 1), default=None,
              help="Stop once a validation evaluation reaches this success ratio.")
def train_command(case: int, steps: int, preset: str, overrides: tuple[str, ...], seed: int, out_dir: Path,
                  resume: bool, force: bool, eval_every: int, eval_episodes: int, checkpoint_every: int,
                  stop_at: float | None) -> None:
    """Train a lifting policy with PPO / PPO-I on one case.

    Shows a progress bar (steps/s, training success, return), evaluates the deterministic policy
    on the validation pool's first --eval-episodes scenarios every --eval-every steps (docs/rl.md,
    "Three pools"), and writes checkpoints to --out;
    --resume continues an interrupted run. A folder that holds a run is refused (exit 2) unless
    --resume or --force is given. Ctrl-C stops the run (exit 130); --resume continues it from its last
    checkpoint.

    \b
    Example:   robocrane train --case 1 --steps 300000 --preset default --seed 0 -o runs/case1
    In Python: robocrane.rl.runs.run_training(RunSettings(case=1, steps=300_000), PPOConfig.default(), "runs/case1")
    """
    _require_torch("train")
    from robocrane.rl.runs import RunSettings, run_training

    config = PPOConfig.preset(preset).replace(**_parse_overrides(overrides))
    settings = RunSettings(case=case, steps=steps, seed=seed, preset=preset, eval_every=eval_every,
                           eval_episodes=eval_episodes, checkpoint_every=checkpoint_every, stop_success=stop_at)
    last: dict[str, Any] = {"held": "at the end" if eval_every == 0 else "-", "step": None}
    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("{task.fields[sps]:>6.0f} steps/s  train success {task.fields[success]}  "
                              "return {task.fields[ret]:>7}  validation {task.fields[held]}"),
                   console=stderr_console(), transient=False)
    task = bar.add_task(f"case {case} {preset}", total=steps, sps=0.0, success="-", ret="-", held=last["held"])

    def progress(trainer: Any, entry: dict[str, Any] | None) -> None:
        bar.start()  # at the first update: an error before training (a folder, a resume) prints only itself
        record = trainer.history[-1]
        if entry is not None:
            last["held"] = _or_dash(entry["success"], 2)
        last["step"] = trainer.global_step
        bar.update(task, completed=min(trainer.global_step, steps), success=_or_dash(record.success, 2),
                   ret=_or_dash(record.episode_return, 2), held=last["held"],
                   sps=trainer.global_step / max(record.train_time_s, 1e-9))

    try:
        summary = run_training(settings, config, out_dir, resume=resume, progress=progress, force=force)
    except KeyboardInterrupt:
        bar.console.quiet = True  # the one line below replaces the bar (rich would print it, or an empty line)
        when = "before its first update" if last["step"] is None else f"at step {last['step']} of {steps}"
        then = (f"--resume continues the run in {out_dir} from its last checkpoint"
                if (out_dir / "checkpoint.pt").is_file()
                else "it had no checkpoint yet, so --resume cannot continue it")
        raise KeyboardInterrupt(f"training stopped {when}; {then}") from None
    finally:
        if bar.live.is_started:
            bar.stop()
    table = simple_table("Steps", "Train time [s]", "Success", "xi_ac [m]", "Collision", "Working space", "Timeout")
    if summary.final is not None:
        f = summary.final
        table.add_row(str(summary.global_step), f"{summary.train_time_s:.1f}", f"{f.success:.2f}", f"{f.xi_ac:.2f}",
                      f"{f.collision:.2f}", f"{f.working_space:.2f}", f"{f.timeout:.2f}")
    print_table(table, f"Validation evaluation ({settings.eval_episodes} scenarios); policy: {out_dir / 'policy.pt'}")


def _warn_case_mismatch(policy: Any, checkpoint: Path, cases: tuple[int, ...]) -> None:
    """Warn on stderr when ``checkpoint`` records a training case other than some of ``cases`` (issue 14)."""
    trained = policy.meta.get("case")
    others = [c for c in cases if trained is not None and c != trained]
    if others:
        click.echo(f"Warning: {checkpoint} was trained on case {trained}, not case "
                   f"{', '.join(str(c) for c in others)}: its figures there are not the paper's comparison "
                   f"(Table 6 has one policy per case)", err=True)


# -- evaluate ----------------------------------------------------------------------------------
@click.command("evaluate")
@click.option("--case", type=click.IntRange(1, 4), default=None, help="Case study (default: --all).")
@click.option("--all", "all_cases", is_flag=True, help="Every case, 1 to 4 (the default).")
@click.option("--checkpoint", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Policy file (policy.pt / checkpoint.pt). Default: the shipped policy of each case.")
@click.option("--pool", type=click.Choice(["test", "validation", "training"]), default="test", show_default=True,
              help="Scenario pool: test (reported results), validation (every choice) or training (docs/rl.md).")
@click.option("--episodes", type=click.IntRange(min=1), default=1000, show_default=True,
              help="Scenarios per case: the pool's first ones (at most 1000 without --seed).")
@click.option("--seed", type=click.IntRange(min=0), default=None,
              help="Draw --episodes scenarios from the pool with this seed instead (with repeats).")
@json_option
def evaluate_command(case: int | None, all_cases: bool, checkpoint: Path | None, pool: str, episodes: int,
                     seed: int | None, as_json: bool) -> None:
    """Evaluate lifting policies: Table 6 (success ratio, xi_ac) beside the paper's figures.

    Runs the deterministic policy once on each of --episodes scenarios of the test pool (or
    --pool) and reports the success ratio, the action coordination ratio xi_ac (mean |action| per
    axis and step [m]) and why the other episodes ended (collision, working space, timeout).

    \b
    Example:   robocrane evaluate --all --episodes 1000 --json
    In Python: robocrane.rl.evaluate(robocrane.rl.shipped_policy(1), case=1, episodes=1000, pool="test")
    """
    _require_torch("evaluate")
    from robocrane.rl.checkpoint import load_policy
    from robocrane.rl.evaluation import evaluate
    from robocrane.rl.pools import POOL_SCENARIOS
    from robocrane.rl.runs import env_identity
    from robocrane.rl.shipped import shipped_policy

    if case is not None and all_cases:
        raise click.BadParameter("give either --case or --all, not both", param_hint="--case")
    if seed is None and episodes > POOL_SCENARIOS:
        raise click.BadParameter(f"the {pool} pool has {POOL_SCENARIOS} scenarios; give --seed to draw more "
                                 f"(with repeats)", param_hint="--episodes")
    cases = CASES if case is None else (case,)
    fixed = None if checkpoint is None else load_policy(checkpoint, expected_env=env_identity())
    if fixed is not None and checkpoint is not None:
        _warn_case_mismatch(fixed, checkpoint, cases)
    results = []
    for c in cases:
        policy = fixed if fixed is not None else shipped_policy(c)
        results.append(evaluate(policy, c, episodes, pool, seed))
    if as_json:
        keys = ("case", "episodes", "success", "xi_ac", "collision", "working_space", "timeout")
        print_json({"cases": [{k: r.to_dict()[k] for k in keys} for r in results]})
        return
    table = simple_table("Case", "Success", "Paper", "xi_ac [m]", "Paper", "Collision", "Working space", "Timeout")
    for r in results:
        paper_success, paper_xi = PAPER_TABLE6[int(r.case or 0)]
        table.add_row(str(r.case), f"{r.success:.3f}", f"{paper_success:.2f}", f"{r.xi_ac:.3f}", f"{paper_xi:.2f}",
                      f"{r.collision:.3f}", f"{r.working_space:.3f}", f"{r.timeout:.3f}")
    source = "shipped policies" if checkpoint is None else str(checkpoint)
    print_table(table, f"Table 6: {episodes} scenarios of the {pool} pool per case, {source}")


# -- lift --------------------------------------------------------------------------------------
@click.command("lift")
@click.option("--case", type=click.IntRange(1, 4), default=1, show_default=True, help="Case study.")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Picks the scenario.")
@click.option("--checkpoint", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Policy file. Default: the shipped policy of the case.")
@click.option("-o", "--out", "image", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Draw the lift (top and side view) to this image (.png, .svg or .pdf).")
@click.option("--trajectory", "trajectory_csv", type=click.Path(dir_okay=False, path_type=Path), default=None,
              metavar="CSV", help="Write the lift timed within the joint speeds and accelerations (columns t, "
                                  "q1..q7, qd1..qd7; SI units) to this file.")
@json_option
def lift_command(case: int, seed: int, checkpoint: Path | None, image: Path | None, trajectory_csv: Path | None,
                 as_json: bool) -> None:
    """Run the policy on one scenario and print the hook path and joint configurations step by step.

    The pick-up position is given by the scenario (no detection). Each row is one step of the
    environment (4 s): the hook position after the policy's move and the joint configuration the
    crane moved to, along a joint-space line checked for collisions all along, each joint within
    its velocity limit (docs/env.md, "One step"). --trajectory and --json also time the lift
    rest to rest within the joint speeds and accelerations (robocrane.motion, needs the motion
    extra), checked against the site between consecutive samples by the same swept check (a
    corner whose rounding would touch an obstacle is rounded less, down to a stop at its
    waypoint), and report its duration, the load's largest swing and the load chart's largest
    utilization.

    \b
    Example:   robocrane lift --case 2 --seed 3 -o lift.png --trajectory traj.csv
    In Python: robocrane.planning.timing.time_lift_in_site(run_lift(policy, case=2, seed=3))
    """
    _require_torch("lift")
    from robocrane.motion.trajectory import BLEND
    from robocrane.planning.timing import time_lift_in_site
    from robocrane.rl.checkpoint import load_policy
    from robocrane.rl.config import observation_of
    from robocrane.rl.lift import run_lift
    from robocrane.rl.runs import env_identity
    from robocrane.rl.shipped import shipped_policy

    policy = shipped_policy(case) if checkpoint is None else load_policy(checkpoint, expected_env=env_identity())
    if checkpoint is not None:
        _warn_case_mismatch(policy, checkpoint, (case,))
    trajectory = run_lift(policy, case, seed, image)
    checked = {}
    if as_json or trajectory_csv is not None:
        trajectory.timing, timed = time_lift_in_site(trajectory, observation_of(policy))
        tightened = 0 if timed is None else int((timed.corner_blends < BLEND).sum())
        refused = 0 if timed is None else int(timed.refused.size)
        checked = {"corners_tightened": tightened, "refused_motions": refused}
    if trajectory_csv is not None and trajectory.timing is not None:
        from robocrane.commands.motion import write_trajectory_csv

        write_trajectory_csv(trajectory_csv, trajectory.timing)  # type: ignore[arg-type]
    if as_json:
        print_json({**trajectory.to_dict(), **checked})
        return
    table = simple_table("Step", "Hook x y z [m]", "Slew luff fold [deg]", "Telescopes d4-d7 [m]", left=0)
    hooks = _aligned([step["hook"] for step in trajectory.steps], 2)
    angles = _aligned([[math.degrees(float(v)) for v in step["q"][:3]] for step in trajectory.steps], 1)
    telescopes = _aligned([step["q"][3:] for step in trajectory.steps], 2)
    for i, cells in enumerate(zip(hooks, angles, telescopes, strict=True), start=1):
        table.add_row(str(i), *cells)
    outcome = "reached the target" if trajectory.success else f"failed: {trajectory.outcome}"
    note = f"; drawing: {image}" if image is not None else ""
    if trajectory.timing is not None:
        timing = trajectory.timing
        note += (f"; timed: {timing.duration_s:.1f} s, swing up to {timing.max_swing_deg:.1f} deg, utilization up to "
                 f"{timing.max_utilization:.2f}, {checked['corners_tightened']} corners rounded less to clear the "
                 f"site; trajectory: {trajectory_csv}")
        if checked["refused_motions"]:
            note += (f"; {checked['refused_motions']} sampled motions on the lift's own steps touch an obstacle "
                     f"(the lift's end, or a graze within the swept check's 0.1 m)")
    print_table(table, f"Case {case}, scenario seed {seed}: {len(trajectory.steps)} steps, {outcome}{note}")


def _or_dash(value: float, digits: int) -> str:
    """``value`` with ``digits`` decimals, or "-" while there is none (NaN: no episode ended yet)."""
    return "-" if math.isnan(value) else f"{value:.{digits}f}"


def _aligned(rows: list[Any], digits: int) -> list[str]:
    """Rows of numbers as cells of joined values, each value padded to the widest, so they line up."""
    texts = [[f"{float(v):.{digits}f}" for v in row] for row in rows]
    width = max((len(t) for row in texts for t in row), default=0)
    return [" ".join(t.rjust(width) for t in row) for row in texts]


# -- plot-training -----------------------------------------------------------------------------
@click.command("plot-training")
@click.argument("runs", nargs=-1, required=True, type=click.Path(file_okay=False, path_type=Path))
@click.option("-o", "--out", "image", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="Output image (.png, .pdf, .svg).")
@click.option("--label", "labels", multiple=True, help="Legend entry per run, in order (default: preset, case, seed).")
@click.option("--smooth", type=click.IntRange(min=1), default=5, show_default=True, help="Trailing mean [updates].")
def plot_training_command(runs: tuple[Path, ...], image: Path, labels: tuple[str, ...], smooth: int) -> None:
    """Figure 8: normalized cumulative reward, actor loss and critic loss of several runs overlaid.

    \b
    Example:   robocrane plot-training runs/ppo-s0 runs/ppo-i-s0 -o figure8.png
    In Python: robocrane.rl.plotting.plot_training([read_run(p) for p in paths], "figure8.png")
    """
    from robocrane.rl.history import read_run
    from robocrane.rl.plotting import plot_training

    if labels and len(labels) != len(runs):
        raise InvalidInputError(f"got {len(labels)} --label values for {len(runs)} runs; give one per run or none")
    data = [read_run(path) for path in runs]
    written = plot_training(data, image, labels or None, smooth)
    click.echo(f"Wrote {written} ({len(data)} run{'' if len(data) == 1 else 's'})")
