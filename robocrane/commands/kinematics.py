"""CLI commands of the kinematics layer: ``fk``, ``info`` and ``urdf`` (``ik`` lives in ik.py).

Each command parses its arguments, makes one library call and renders the answer; the kinematics
lives in :mod:`robocrane.kinematics` and :mod:`robocrane.dh`. Angles are degrees on the command line
unless ``--radians`` is given; extensions and positions are metres; ``--json`` output is SI.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import click
import numpy as np

from robocrane.commands._common import (
    EXIT_FAILURE,
    crane_option,
    fmt_float,
    fmt_short,
    joint_options,
    json_option,
    print_json,
    print_table,
    q_from_theta_d,
    radians_option,
    simple_table,
)
from robocrane.kinematics.crane import Crane


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    for command in (fk, info, urdf):
        group.add_command(command)



# -- fk ----------------------------------------------------------------------------------------
@click.command("fk")
@joint_options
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
    q = q_from_theta_d(crane, theta, d, radians)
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
    """The crane's DH table (Craig's convention), joint limits, home, motion limits and load chart.

    Angles in degrees and lengths in metres; --json gives the same in SI units ([rad], [m], [rad/s],
    [rad/s^2], [m/s], [m/s^2]). The load chart rates the capacity [kg] against the radius [m], the
    horizontal distance from the slew axis to the boom tip.

    \b
    Example:   robocrane info --json
    In Python: crane = robocrane.copma510(); crane.chain.links, crane.limits, crane.home,
               crane.velocity_limits, crane.acceleration_limits, crane.load_chart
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
            "velocity_limits": crane.velocity_limits, "acceleration_limits": crane.acceleration_limits,
            "load_chart": {"radius_m": crane.load_chart.radii, "capacity_kg": crane.load_chart.capacities},
            "defaulted": list(crane.spec.defaulted),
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
    _print_motion(crane)


def _print_motion(crane: Crane) -> None:
    """The motion limits and the load chart, naming the entries the crane file left to the COPMA 510's."""
    defaulted = set(crane.spec.defaulted)
    note = " (the crane file gives none: the COPMA 510's)"
    motion = simple_table("joint", "velocity", "acceleration", "unit", left=1)
    for i, name in enumerate(crane.joint_names):
        prismatic = crane.joint_kinds[i] == "prismatic"
        scale = 1.0 if prismatic else 180.0 / math.pi
        motion.add_row(name, fmt_short(float(crane.velocity_limits[i]) * scale),
                       fmt_short(float(crane.acceleration_limits[i]) * scale),
                       "m/s, m/s^2" if prismatic else "deg/s, deg/s^2")
    rates = [key for key in ("velocity", "acceleration") if key in defaulted]
    print_table(motion, "Motion limits (largest joint speed and acceleration)"
                + (f"; {' and '.join(rates)}{note}" if rates else ""))
    chart = simple_table("radius [m]", "capacity [kg]", "load moment [t m]", left=0)
    for r, c in zip(crane.load_chart.radii, crane.load_chart.capacities, strict=True):
        chart.add_row(fmt_short(float(r)), fmt_short(float(c)), fmt_short(round(float(r * c) / 1000.0, 2)))
    print_table(chart, "Load chart: rated capacity against radius (slew axis to boom tip), linear between the "
                       "points, 0 beyond the last" + (note if "load_chart" in defaulted else ""))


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
    Examples:  robocrane urdf -o crane.urdf
               robocrane urdf --check crane.urdf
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
