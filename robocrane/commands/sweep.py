"""CLI command ``sweep``: a grid of training runs as Ray tasks (:mod:`robocrane.rl.sweep`).

Ray is the optional extra ``robocrane[sweep]`` and torch ``robocrane[rl]``; both are imported when the
command runs, and a missing one gives one line saying what to install.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from robocrane.commands._common import EXIT_FAILURE, print_table, simple_table, stderr_console
from robocrane.errors import BackendUnavailableError


def register(group: click.Group) -> None:
    """Add this module's command to the ``robocrane`` group."""
    group.add_command(sweep_command)


@click.command("sweep")
@click.argument("sweep_file", metavar="SWEEP.toml", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Sweep folder: one run folder per task and summary.json.")
@click.option("--address", default=None, metavar="ADDR",
              help="Run on the Ray cluster at ADDR (host:port, as `ray start --head` prints). "
                   "Default: a local Ray instance, started and stopped by the command.")
@click.option("--cpus", type=click.IntRange(min=1), default=None,
              help="CPUs of the local Ray instance, one per task at a time (default: all of the machine's).")
def sweep_command(sweep_file: Path, out_dir: Path, address: str | None, cpus: int | None) -> None:
    """Train every point of a sweep file's grid as a Ray task and collect the results in OUT/summary.json.

    The grid is the product of the [grid] table's case, seed, preset, steps and set (PPOConfig
    overrides, as train --set takes them) values; docs/sweeps.md has the format. Each task writes a
    run folder OUT/<task id> as `robocrane train` does. Running the command again skips the tasks that
    finished and runs the rest; a failed task is recorded with its error while the others go on (exit 1
    when any failed). Progress (tasks done, running, failed) is shown on stderr. Ctrl-C stops the sweep
    (exit 130) and keeps the summary of what finished.

    \b
    Example:   robocrane sweep examples/sweep.toml -o runs/sweep
    In Python: robocrane.rl.sweep.run_sweep(load_sweep("examples/sweep.toml"), "runs/sweep")
    """
    from robocrane.rl.sweep_file import load_sweep

    sweep = load_sweep(sweep_file)
    _require_backends()
    from robocrane.rl.sweep import run_sweep

    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("ended: {task.fields[done]} done, {task.fields[running]} running, {task.fields[failed]} "
                              "failed{task.fields[note]}"),
                   console=stderr_console(), transient=False)
    task = bar.add_task("sweep", total=len(sweep.tasks), done=0, running=0, failed=0, note="")

    def progress(counts: Any) -> None:
        bar.start()
        note = f" ({counts.skipped} finished before)" if counts.skipped else ""
        bar.update(task, completed=counts.done + counts.failed, done=counts.done, running=counts.running,
                   failed=counts.failed, note=note)

    try:
        result = run_sweep(sweep, out_dir, address=address, num_cpus=cpus, progress=progress)
    except KeyboardInterrupt:
        bar.console.quiet = True  # the group's one line replaces the bar
        raise
    finally:
        if bar.live.is_started:
            bar.stop()
    table = simple_table("Task", "Status", "Validation success", "Steps to 97 %", "Wall [s]", "CPU [s]", left=2)
    table.columns[0].overflow = "fold"  # a task id is its run folder: shown whole, folded on narrow terminals
    for entry in result.entries:
        table.add_row(entry["id"], entry["status"], _number(entry.get("validation_success"), 2),
                      _number(entry.get("steps_to_97"), 0), _number(entry.get("wall_s"), 0),
                      _number(entry.get("cpu_s"), 0))
    counts = result.counts
    print_table(table, f"{counts.done} of {counts.total} tasks finished, {counts.failed} failed; "
                       f"summary: {result.summary_path}")
    if counts.failed:
        first = next(e for e in result.entries if e["status"] == "failed")
        click.echo(f"Error: {counts.failed} task(s) failed; the first, {first['id']}: {first['error']} "
                   f"(every error is in {result.summary_path})", err=True)
        raise click.exceptions.Exit(EXIT_FAILURE)


def _require_backends() -> None:
    """Import Ray, torch and gymnasium now, or raise the one-line install hint."""
    for module, extra in (("ray", "sweep"), ("torch", "rl"), ("gymnasium", "rl")):
        try:
            __import__(module)
        except ImportError as exc:
            raise BackendUnavailableError(
                f'`robocrane sweep` needs {module}: pip install "robocrane[{extra}]" ({exc})'
            ) from exc


def _number(value: Any, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}f}"
