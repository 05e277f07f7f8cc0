"""CLI commands of the IK layer: ``ik`` (single target or ``--batch`` CSV) and ``workspace``.

Each command parses its arguments, makes one library call (``Crane.ik``, ``Crane.ik_batch``,
``plotting.plot_crane``) and renders the answer. Angles are degrees unless ``--radians``; positions
and extensions are metres; ``--json`` output is SI.
"""

from __future__ import annotations

import contextlib
import sys
import time
from pathlib import Path
from typing import IO

import click
import numpy as np

from robocrane._files import open_output
from robocrane.commands._common import (
    EXIT_FAILURE,
    crane_option,
    fmt_joint,
    fmt_point,
    json_option,
    numbers_callback,
    parse_numbers,
    print_json,
    print_table,
    q_si,
    radians_option,
    simple_table,
    stderr_console,
)
from robocrane.commands.compiling import compile_notice, interpret_kernels
from robocrane.commands.csv_text import csv_field, number_lines, read_columns
from robocrane.kinematics.backends import BACKENDS
from robocrane.kinematics.crane import Crane

#: Rows per ``Crane.ik_batch`` call in ``ik --batch``: the progress bar advances once per block.
BATCH_BLOCK = {"closed-form": 65536}
BATCH_BLOCK_DEFAULT = 128
#: Files with at least this many targets get a progress bar.
PROGRESS_MIN_ROWS = 1000
#: Rows formatted at a time when writing the solutions (keeps the strings of one block in memory, not all).
WRITE_BLOCK = 65536


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    for command in (ik, workspace):
        group.add_command(command)


# -- ik ----------------------------------------------------------------------------------------
@click.command("ik", context_settings={"ignore_unknown_options": True})
@click.argument("target", nargs=-1, metavar="X Y Z")
@click.option("--method", type=click.Choice(list(BACKENDS)), default="closed-form", show_default=True,
              help="IK backend.")
@click.option("--from", "q_from", nargs=7, default=None, metavar="T1 T2 T3 D4 D5 D6 D7",
              callback=numbers_callback,
              help="Current configuration: solutions stay close to it [deg, m]. Default: home.")
@radians_option
@click.option("--batch", type=click.Path(exists=True, dir_okay=False, path_type=Path), metavar="CSV",
              help="Solve every row of a CSV file with the header x,y,z [m].")
@click.option("-o", "--output", type=click.Path(dir_okay=False, allow_dash=True, path_type=Path), metavar="CSV",
              help="With --batch: where to write the solutions (default: stdout).")
@json_option
@crane_option
def ik(target: tuple[str, ...], method: str, q_from: tuple[float, ...] | None, radians: bool,
       batch: Path | None, output: Path | None, as_json: bool, crane: Crane) -> None:
    """Inverse kinematics: joint values that put the boom tip at X Y Z [m].

    Exit 0 on success, 1 when the target cannot be reached (the reason and the nearest reachable
    point are printed), 2 on bad input. With --batch, the output CSV has the columns x, y, z,
    success, position_error, the 7 joints in SI units ([rad], [m]) and reason; the exit code is 1
    when any row was not solved.

    \b
    Examples:  robocrane ik 6 2 9 --method qp
               robocrane ik --batch targets.csv -o solutions.csv
    In Python: crane.ik([6, 2, 9], method="qp", q0=q)   /   crane.ik_batch(points)
    """
    q0 = None if q_from is None else q_si(crane, q_from, radians)
    if batch is not None:
        if target:
            raise click.UsageError("give either a target X Y Z or --batch CSV, not both")
        if as_json:
            raise click.UsageError("--json does not apply to --batch (the output is CSV)")
        _ik_batch(crane, batch, output, method, q0)
        return
    if output is not None:
        raise click.UsageError("-o/--output needs --batch CSV")
    if not target:
        raise click.UsageError("give a target X Y Z [m] or --batch CSV")
    point = parse_numbers(target, "X Y Z [m]", count=3)
    interpret_kernels()  # one target: numba's start would cost more than the solve (robocrane.commands.compiling)
    _ik_single(crane, point, method, q0, as_json)


def _ik_single(crane: Crane, point: tuple[float, ...], method: str, q0: list[float] | None, as_json: bool) -> None:
    # Backends import their solvers and build their models on first use (0.3-0.5 s for qp and
    # pinocchio); a solve of the home position first keeps that setup out of the time printed below.
    with compile_notice():
        crane.ik(crane.position(crane.home), method=method)
    start = time.perf_counter()
    result = crane.ik(point, method=method, q0=q0)
    elapsed_s = time.perf_counter() - start
    nearest = None if result.success else crane.nearest_reachable(point)
    if as_json:
        print_json({"success": result.success, "q": result.q, "position_error": result.position_error,
                    "method": result.method, "reason": result.reason, "iterations": result.iterations,
                    "target": list(point), "solve_time_s": elapsed_s, "nearest_reachable": nearest})
    else:
        if result.success:
            title = "Joints"
        elif "the returned configuration reaches that point" in result.reason:
            title = "Joints (reaching the nearest reachable point, not a solution)"
        else:
            title = "Joints (best configuration found, not a solution)"
        joints = simple_table("joint", "value", "unit")
        for name, kind, value in zip(crane.joint_names, crane.joint_kinds, result.q.tolist(), strict=True):
            joints.add_row(name, *fmt_joint(value, kind))
        print_table(joints, title)
        summary = simple_table("", "", show_header=False)
        summary.add_row("target [m]", fmt_point(point))
        summary.add_row("method", result.method)
        summary.add_row("success", "yes" if result.success else "no")
        summary.add_row("position error [m]", f"{result.position_error:.3g}")
        summary.add_row("iterations", str(result.iterations))
        summary.add_row("solve time [ms]", f"{elapsed_s * 1e3:.3f}")
        print_table(summary)
    if not result.success:
        assert nearest is not None
        reason = result.reason.rstrip(". ") or "not solved"
        if "nearest reachable point" not in reason.lower():  # the closed form names it, the numeric backends do not
            reason += f". Nearest reachable point: {fmt_point(nearest)} m"
        click.echo(f"Error: {reason}.", err=True)
        raise click.exceptions.Exit(EXIT_FAILURE)


def _ik_batch(crane: Crane, batch: Path, output: Path | None, method: str, q0: list[float] | None) -> None:
    points = read_columns(batch, ("x", "y", "z"), rows="targets")
    to_stdout = output is None or str(output) == "-"
    sink: contextlib.AbstractContextManager[IO[str]]
    # The file is opened (as a temporary beside it) before solving, so a bad path fails fast; it replaces
    # the old file only once complete (issue 14: Ctrl-C during a long write used to leave half a file).
    if output is None or to_stdout:
        sink = contextlib.nullcontext(sys.stdout)
    else:
        sink = open_output(output, "the solutions", newline="")
    with sink as handle:
        q, success, error, reasons = _solve_in_blocks(crane, points, method, q0)
        units = ["m" if kind == "prismatic" else "rad" for kind in crane.joint_kinds]
        handle.write(",".join(["x", "y", "z", "success", "position_error",
                               *(f"{n}_{u}" for n, u in zip(crane.joint_names, units, strict=True)), "reason"]))
        handle.write("\n")
        for start in range(0, len(points), WRITE_BLOCK):
            stop = start + WRITE_BLOCK
            targets = number_lines(points[start:stop])
            answers = number_lines(np.column_stack((error[start:stop], q[start:stop])))
            verdicts = ["true" if ok else "false" for ok in success[start:stop].tolist()]
            notes = [csv_field(text) for text in reasons[start:stop]]
            handle.write("\n".join(f"{p},{v},{a},{n}" for p, v, a, n in zip(targets, verdicts, answers, notes,
                                                                            strict=True)))
            handle.write("\n")
        handle.flush()  # a closed or full stdout fails here, before the summary below
    solved = int(success.sum())
    where = "" if to_stdout else f"; wrote {output}"
    click.echo(f"Solved {solved} of {len(points)} targets with {method}{where}", err=True)
    if solved < len(points):
        raise click.exceptions.Exit(EXIT_FAILURE)


def _solve_in_blocks(crane: Crane, points: np.ndarray, method: str,
                     q0: list[float] | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """``Crane.ik_batch`` block by block, with a progress bar on stderr for large files."""
    from rich.progress import Progress

    block = BATCH_BLOCK.get(method, BATCH_BLOCK_DEFAULT)
    results = []
    console = stderr_console()  # no bar into a file or pipe: rich would leave an empty line there
    with Progress(console=console, transient=True,
                  disable=len(points) < PROGRESS_MIN_ROWS or not console.is_terminal) as progress:
        task = progress.add_task(f"IK ({method})", total=len(points))
        with compile_notice():
            crane.ik_batch(points[:1], method=method, q0=q0)
        for start in range(0, len(points), block):
            results.append(crane.ik_batch(points[start:start + block], method=method, q0=q0))
            progress.advance(task, len(results[-1]))
    return (np.concatenate([r.q for r in results]), np.concatenate([r.success for r in results]),
            np.concatenate([r.position_error for r in results]), [text for r in results for text in r.reasons])


# -- workspace ---------------------------------------------------------------------------------
@click.command("workspace")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True, metavar="FILE",
              help="Image file to write (.png, .svg or .pdf).")
@crane_option
def workspace(output: Path, crane: Crane) -> None:
    """Draw the reach envelope of the boom tip over every slew angle: side view (R, z) and top view.

    The side view is the vertical plane through the slew axis: it fills the exact region reached at
    the home slew angle (R > 0 in front of the slew axis, R < 0 over the top) and, lighter, the region
    reached after slewing 180 degrees. The top view shades the horizontal reach. The crane is drawn at
    home for scale.

    \b
    Example:   robocrane workspace -o workspace.png
    In Python: robocrane.plotting.plot_workspace(crane, "workspace.png")
    """
    from robocrane import plotting

    path = plotting.plot_workspace(crane, output)
    click.echo(f"Wrote {path}")
