"""CLI commands of the kinematics layer: ``fk``, ``info``, ``urdf``, ``ik`` and ``workspace``.

Each command parses its arguments, makes one library call and renders the answer; the kinematics
lives in :mod:`robocrane.kinematics` and :mod:`robocrane.dh`. Angles are degrees on the command line
unless ``--radians`` is given; extensions and positions are metres; ``--json`` output is SI.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click
import numpy as np

from robocrane.commands._common import (
    EXIT_FAILURE,
    crane_option,
    fmt_float,
    fmt_joint,
    fmt_point,
    fmt_short,
    json_option,
    numbers_callback,
    parse_numbers,
    print_json,
    print_table,
    radians_option,
    simple_table,
    stderr_console,
)
from robocrane.errors import InvalidInputError
from robocrane.kinematics.crane import Crane
from robocrane.kinematics.ik import BACKENDS

#: Rows per ``Crane.ik_batch`` call in ``ik --batch``: the progress bar advances once per block.
BATCH_BLOCK = {"closed-form": 4096}
BATCH_BLOCK_DEFAULT = 128
#: Files with at least this many targets get a progress bar.
PROGRESS_MIN_ROWS = 1000


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    for command in (fk, info, urdf, ik, workspace):
        group.add_command(command)


def _q_si(crane: Crane, values: Sequence[float], radians: bool) -> list[float]:
    """Joint values as typed (degrees unless ``radians``, metres) -> SI, using the crane's joint kinds."""
    return [v if radians or kind == "prismatic" else math.radians(v)
            for v, kind in zip(values, crane.joint_kinds, strict=True)]


# -- fk ----------------------------------------------------------------------------------------
@click.command("fk")
@click.option("--theta", nargs=3, required=True, metavar="T1 T2 T3", callback=numbers_callback,
              help="Slew, luff and fold angles theta1 theta2 theta3 [deg, or rad with --radians].")
@click.option("--d", "d", nargs=4, default=None, metavar="D4 D5 D6 D7", callback=numbers_callback,
              help="Telescope extensions d4 d5 d6 d7 [m]. Default: retracted (the lower limits).")
@radians_option
@click.option("--no-limits", is_flag=True, help="Accept joint values outside the limits.")
@json_option
@crane_option
def fk(theta: tuple[float, ...], d: tuple[float, ...] | None, radians: bool, no_limits: bool,
       as_json: bool, crane: Crane) -> None:
    """Forward kinematics: the boom-tip pose for the given joint values.

    Prints the boom-tip position [m] and rotation in the crane's base frame. Joint values outside
    the limits are refused (exit 2) unless --no-limits is given.

    \b
    Example:   robocrane fk --theta 0 -45 45 --d 3.2 0 0 0
    In Python: robocrane.copma510().fk(q)   # q in [rad] and [m]
    """
    extensions = list(d) if d is not None else crane.limits.lower[3:].tolist()
    q = _q_si(crane, [*theta, *extensions], radians)
    if not no_limits:
        crane.check_limits(q)
    pose = crane.fk(q)
    if as_json:
        print_json({"position": pose[:3, 3], "rotation": pose[:3, :3], "q": q})
        return
    table = simple_table("base axis", "position [m]", "tip x-axis", "tip y-axis", "tip z-axis")
    for row, axis in enumerate("xyz"):
        table.add_row(axis, fmt_float(pose[row, 3]), *(fmt_float(pose[row, col]) for col in range(3)))
    print_table(table, f"Boom tip of {crane.name} in the base frame (rotation columns: the tip axes)")


# -- info --------------------------------------------------------------------------------------
def _with_offset(variable: str, offset: float) -> str:
    if offset == 0.0:
        return variable
    return f"{variable} {'-' if offset < 0 else '+'} {fmt_short(abs(offset))}"


def _dh_cells(i: int, link: Any) -> list[str]:
    """One DH row as strings: alpha_{i-1} [deg], a_{i-1} [m], theta_i [deg], d_i [m]."""
    theta_deg = math.degrees(link.theta)
    theta = _with_offset(f"theta{i}", theta_deg) if link.joint == "revolute" else fmt_short(theta_deg)
    d = _with_offset(f"d{i}", link.d) if link.joint == "prismatic" else fmt_short(link.d)
    return [fmt_short(math.degrees(link.alpha)), fmt_short(link.a), theta, d]


@click.command("info")
@json_option
@crane_option
def info(as_json: bool, crane: Crane) -> None:
    """The crane's DH table (Craig's convention), joint limits and home configuration.

    Angles in degrees and lengths in metres; --json gives the same in SI units ([rad], [m]).

    \b
    In Python: crane = robocrane.copma510(); crane.chain.links, crane.limits, crane.home
    """
    chain = crane.chain
    if as_json:
        print_json({
            "name": crane.name, "description": crane.spec.description,
            "representative": crane.spec.representative,
            "convention": "Craig (modified DH): T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)",
            "links": [{"i": i, "joint": link.name, "kind": link.joint, "alpha_prev": link.alpha, "a_prev": link.a,
                       "theta": link.theta, "d": link.d} for i, link in enumerate(chain.links, start=1)],
            "base": chain.base, "tool": chain.tool, "joint_names": crane.joint_names,
            "lower": crane.limits.lower, "upper": crane.limits.upper, "home": crane.home,
        })
        return
    table = simple_table("i", "joint", "kind", "alpha_{i-1}", "a_{i-1}", "theta_i", "d_i", left=3)
    for i, link in enumerate(chain.links, start=1):
        table.add_row(str(i), link.name, link.joint, *_dh_cells(i, link))
    heading = f"{crane.name}: {crane.spec.description}" if crane.spec.description else crane.name
    print_table(table, f"{heading}\nDH table in Craig's convention, "
                       "T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)\n"
                       "(angles in deg, lengths in m; theta1.. and d4.. are the joint variables)")
    for label, matrix in (("Base transform (world to frame 0)", chain.base),
                          ("Tool transform (last DH frame to tool)", chain.tool)):
        if not np.array_equal(matrix, np.eye(4)):
            transform = simple_table("", "", "", "", show_header=False, left=0)
            for row in matrix:
                transform.add_row(*(fmt_float(v) for v in row))
            print_table(transform, label)
    limits = simple_table("joint", "kind", "lower", "upper", "home", "unit", left=2)
    for i, name in enumerate(crane.joint_names):
        kind = crane.joint_kinds[i]
        values = (crane.limits.lower[i], crane.limits.upper[i], crane.home[i])
        scale = 1.0 if kind == "prismatic" else 180.0 / math.pi
        limits.add_row(name, kind, *(fmt_short(float(v) * scale) for v in values),
                       "m" if kind == "prismatic" else "deg")
    print_table(limits, "Joint limits and home configuration")


# -- urdf --------------------------------------------------------------------------------------
def _limit_text(value: float | None, joint_type: str) -> str:
    if value is None:
        return "-"
    if joint_type == "prismatic":
        return f"{fmt_short(value)} m"
    return f"{fmt_short(math.degrees(value))} deg"


@click.command("urdf")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), metavar="FILE",
              help="Write the crane's URDF to FILE.")
@click.option("--check", "check_path", type=click.Path(path_type=Path), metavar="FILE",
              help="Check any URDF FILE with yourdfpy and Pinocchio instead; exit 1 when it is broken.")
@json_option
@crane_option
def urdf(output: Path | None, check_path: Path | None, as_json: bool, crane: Crane) -> None:
    """Write the crane as URDF, or check a URDF file.

    --check loads FILE with a strict XML parser, yourdfpy and Pinocchio, lists its joints (type,
    parent and child links, limits) and every problem found: malformed XML, a missing file, links that
    do not form one tree, a joint with lower > upper or without limits, a model Pinocchio cannot build.

    \b
    In Python: crane.to_urdf("crane.urdf")
               robocrane.dh.urdf_check.check_urdf("crane.urdf")
    """
    if (output is None) == (check_path is None):
        raise click.UsageError("give either -o FILE (write the URDF) or --check FILE (check a URDF)")
    if output is not None:
        path = crane.to_urdf(output)
        click.echo(f"Wrote {path}: robot {crane.name!r}, {crane.chain.dof} joints "
                   f"({', '.join(crane.joint_names)}), end frame {crane.chain.end_frame!r}")
        return
    from robocrane.dh.urdf_check import check_urdf

    assert check_path is not None  # for mypy: exactly one of output, check_path is set
    report = check_urdf(check_path)
    if as_json:
        print_json({**dataclasses.asdict(report), "ok": report.ok})
    else:
        _print_urdf_report(report)
    if not report.ok:
        click.echo(f"Error: {report.path} is broken ({len(report.problems)} problem"
                   f"{'s' if len(report.problems) != 1 else ''})", err=True)
        raise click.exceptions.Exit(EXIT_FAILURE)


def _print_urdf_report(report: Any) -> None:
    if report.joints:
        table = simple_table("joint", "type", "parent -> child", "lower", "upper", left=3)
        for joint in report.joints:
            table.add_row(joint.name, joint.type, f"{joint.parent} -> {joint.child}",
                          _limit_text(joint.lower, joint.type), _limit_text(joint.upper, joint.type))
        print_table(table, f"{report.path}: robot {report.robot_name!r}, {report.links} links, "
                           f"{len(report.joints)} joints")
    if report.pinocchio_nq is not None:
        click.echo(f"Pinocchio: model built, nq = {report.pinocchio_nq}, nv = {report.pinocchio_nv}")
    for problem in report.problems:
        click.echo(f"problem: {problem}")
    if report.ok:
        click.echo(f"OK: {report.path} loads in yourdfpy and Pinocchio")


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
    q0 = None if q_from is None else _q_si(crane, q_from, radians)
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
    _ik_single(crane, point, method, q0, as_json)


def _ik_single(crane: Crane, point: tuple[float, ...], method: str, q0: list[float] | None, as_json: bool) -> None:
    # Backends import their solvers and build their models on first use (0.3-0.5 s for qp and
    # pinocchio); a solve of the home position first keeps that setup out of the time printed below.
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
        title = "Joints" if result.success else "Joints (best configuration found, not a solution)"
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


def read_targets_csv(path: Path) -> np.ndarray:
    """The ``(N, 3)`` targets [m] of a CSV file whose header names the columns x, y, z (any order).

    Raises:
        InvalidInputError: Naming the line (and column) of the first malformed entry.
    """
    points: list[tuple[float, ...]] = []
    try:
        with path.open(newline="") as handle:
            reader = csv.reader(handle)
            header = next((row for row in reader if any(cell.strip() for cell in row)), None)
            if header is None:
                raise InvalidInputError(f"{path} is empty: expected a header line naming the columns x, y, z")
            names = [cell.strip().lower() for cell in header]
            if not {"x", "y", "z"} <= set(names):
                raise InvalidInputError(f"{path} line {reader.line_num}: the header must name the columns x, y, z, "
                                        f"got {','.join(header)!r}")
            columns = [names.index(axis) for axis in "xyz"]
            for row in reader:
                if not any(cell.strip() for cell in row):
                    continue
                if len(row) != len(names):
                    raise InvalidInputError(f"{path} line {reader.line_num}: expected {len(names)} fields "
                                            f"({','.join(names)}), got {len(row)}")
                points.append(tuple(_csv_number(row[c], path, reader.line_num, axis)
                                    for c, axis in zip(columns, "xyz", strict=True)))
    except csv.Error as exc:
        raise InvalidInputError(f"{path}: malformed CSV: {exc}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"cannot read {path}: {exc}") from exc
    if not points:
        raise InvalidInputError(f"{path} has a header but no targets")
    return np.array(points)


def _csv_number(cell: str, path: Path, line: int, column: str) -> float:
    try:
        value = float(cell)
    except ValueError:
        raise InvalidInputError(f"{path} line {line}, column {column}: {cell.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise InvalidInputError(f"{path} line {line}, column {column}: {cell.strip()!r} is not a finite number")
    return value


def _ik_batch(crane: Crane, batch: Path, output: Path | None, method: str, q0: list[float] | None) -> None:
    points = read_targets_csv(batch)
    destination = "-" if output is None else str(output)
    name = "stdout" if destination == "-" else destination
    try:
        handle = click.open_file(destination, "w")  # opened before solving: a bad path fails fast
    except OSError as exc:
        raise click.ClickException(f"cannot write {name}: {exc.strerror}") from exc
    with handle:
        q, success, error, reasons = _solve_in_blocks(crane, points, method, q0)
        units = ["m" if kind == "prismatic" else "rad" for kind in crane.joint_kinds]
        writer = csv.writer(handle, lineterminator="\n")
        try:
            writer.writerow(["x", "y", "z", "success", "position_error",
                             *(f"{n}_{u}" for n, u in zip(crane.joint_names, units, strict=True)), "reason"])
            for i in range(len(points)):
                writer.writerow([*map(repr, points[i].tolist()), "true" if success[i] else "false",
                                 repr(float(error[i])), *map(repr, q[i].tolist()), reasons[i]])
        except OSError as exc:
            raise click.ClickException(f"cannot write {name}: {exc.strerror}") from exc
    solved = int(success.sum())
    where = "" if destination == "-" else f"; wrote {destination}"
    click.echo(f"Solved {solved} of {len(points)} targets with {method}{where}", err=True)
    if solved < len(points):
        raise click.exceptions.Exit(EXIT_FAILURE)


def _solve_in_blocks(crane: Crane, points: np.ndarray, method: str,
                     q0: list[float] | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """``Crane.ik_batch`` block by block, with a progress bar on stderr for large files."""
    from rich.progress import Progress

    block = BATCH_BLOCK.get(method, BATCH_BLOCK_DEFAULT)
    results = []
    with Progress(console=stderr_console(), transient=True, disable=len(points) < PROGRESS_MIN_ROWS) as progress:
        task = progress.add_task(f"IK ({method})", total=len(points))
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
    """Draw the reach envelope of the boom tip: side view (r, z) and top view.

    The envelope is the exact workspace test (Crane.reachable) within the joint limits, drawn behind
    the crane at its home configuration.

    \b
    Example:   robocrane workspace -o workspace.png
    In Python: robocrane.plotting.plot_crane(crane, crane.home, "workspace.png")
    """
    from robocrane import plotting

    path = plotting.plot_crane(crane, crane.home, output, labels=["home"],
                               title=f"{crane.name}: reach envelope of the boom tip, crane at home [m]")
    click.echo(f"Wrote {path}")
