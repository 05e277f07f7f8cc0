"""CLI command of the planning layer: ``benchmark`` (PPO-I, the scripted planner and OMPL's planners on the
same lifts). Each planner's extra (``rl`` for PPO-I, ``plan`` for OMPL) is imported only when it runs."""

from __future__ import annotations

import math

import click
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from robocrane.commands._common import json_option, print_json, print_table, simple_table, stderr_console
from robocrane.errors import InvalidInputError

DEFAULT_PLANNERS = "ppo-i,scripted,rrtconnect,rrtstar"


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    group.add_command(benchmark_command)


@click.command("benchmark")
@click.option("--cases", "cases", type=int, multiple=True, metavar="N [N ...]",
              help="Case studies (1-4), e.g. --cases 1 2 3 4. Default: all four.")
@click.argument("more_cases", nargs=-1, type=int, metavar="[N]...")
@click.option("--episodes", type=click.IntRange(min=1), default=100, show_default=True,
              help="Published lifts per case (the first N of robocrane/planning/data/caseC.json, at most 100).")
@click.option("--planners", default=DEFAULT_PLANNERS, show_default=True,
              help="Comma-separated planners: ppo-i, scripted, rrtconnect, rrtstar, bitstar.")
@click.option("--time-limit", type=float, default=5.0, show_default=True,
              help="Each planner's budget per lift [s] (OMPL's search time; simplification takes up to a fifth "
                   "more).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="OMPL's seed (one per run: OMPL takes it once per process).")
@json_option
def benchmark_command(cases: tuple[int, ...], more_cases: tuple[int, ...], episodes: int, planners: str,
                      time_limit: float, seed: int, as_json: bool) -> None:
    """Plan the benchmark's lifts with each planner and compare: success, planning time, path, clearance.

    Every path is replayed by the env's rules (every waypoint, every motion by the swept check, the
    arrival); a lift counts as a success only when the replay confirms it. Per planner and case: the
    success ratio, the median and 95th percentile of the planning time, and over the successful
    lifts the median hook path length, smallest clearance and executed duration (timed rest to rest
    within the joint speeds, robocrane.motion). OMPL's planners need the plan extra
    (pip install "robocrane[plan]"), PPO-I the rl extra. docs/planning.md has the details.

    \b
    Example:   robocrane benchmark --cases 1 2 --episodes 100 --planners ppo-i,rrtconnect --time-limit 1
    In Python: robocrane.planning.benchmark([1, 2], 100, ["ppo-i", "rrtconnect"], time_limit=1.0)
    """
    from robocrane.planning import Episode, benchmark

    if more_cases and not cases:
        raise InvalidInputError(f"unexpected argument(s) {' '.join(map(str, more_cases))}: give cases as "
                                f"--cases N [N ...]")
    chosen = list(dict.fromkeys((*cases, *more_cases))) or [1, 2, 3, 4]
    names = [p.strip() for p in planners.split(",") if p.strip()]
    if not names:
        raise InvalidInputError(f"--planners must name at least one planner, got {planners!r}")
    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   console=stderr_console(), transient=True)
    task = bar.add_task("planning", total=len(chosen) * len(names) * episodes)

    started: list[bool] = []

    def progress(episode: Episode) -> None:
        if not started:
            bar.start()
            started.append(True)
        bar.update(task, advance=1, description=f"case {episode.case} {episode.planner}")

    from robocrane.commands.compiling import compile_notice

    try:
        with compile_notice():
            rows, _ = benchmark(chosen, episodes, names, time_limit, seed, progress)
    finally:
        if started:
            bar.stop()
    if as_json:
        print_json({"rows": [r.to_dict() for r in rows]})
        return
    table = simple_table("Planner", "Case", "Success", "t50 [s]", "t95 [s]", "Path [m]", "Gap [m]", "Dur [s]")
    table.columns[0].no_wrap = True
    for r in rows:
        table.add_row(r.planner, str(r.case), f"{r.success:.2f}", f"{r.planning_time_median_s:.3f}",
                      f"{r.planning_time_p95_s:.3f}", _cell(r.path_length_median_m, 1), _cell(r.min_clearance_m, 2),
                      _cell(r.duration_median_s, 1))
    print_table(table, f"Lift planning: {episodes} lifts per case, time limit {time_limit:g} s (t50, t95: median "
                       f"and 95th percentile planning time; path, gap (the smallest clearance), duration: medians "
                       f"over the successful lifts)")
    refused = [f"{r.planner} case {r.case}: {r.invalid}" for r in rows if r.invalid]
    click.echo("Claimed lifts the env's replay refused (not counted as successes): "
               + ("; ".join(refused) if refused else "none"))
    touching = [f"{r.planner} case {r.case}: {r.touching}" for r in rows if r.touching]
    click.echo("Successful lifts touching an obstacle between the swept check's samples (gap 0 at 0.02 m): "
               + ("; ".join(touching) if touching else "none"))
    untimed = [f"{r.planner} case {r.case}: {r.untimed}" for r in rows if r.untimed]
    if untimed:
        click.echo("Successful lifts the timing refused (no duration): " + "; ".join(untimed))


def _cell(value: float, digits: int) -> str:
    return "-" if math.isnan(value) else f"{value:.{digits}f}"
