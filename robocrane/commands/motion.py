"""CLI commands of the motion layer: ``trajectory`` (time a joint path) and ``plot-trajectory`` (draw one).

The CSV formats, SI units ([s], [rad], [m], [rad/s], [m/s]), a header line naming the columns in any order:

- a path: ``q1..q7``, one joint waypoint per row;
- a trajectory: ``t, q1..q7, qd1..qd7`` (and optionally ``qdd1..qdd7``; without them the accelerations are
  the time derivative of ``qd``, central differences). :func:`write_trajectory_csv` writes one,
  :func:`read_trajectory_csv` reads and checks one.

A column the format does not have, a missing column, a field that is not a finite number, times that do not
increase or a joint outside its limits is one error (exit 2).
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import click
import numpy as np

from robocrane.commands._common import crane_option, json_option, print_json, print_table, simple_table
from robocrane.commands.csv_text import number_lines, read_columns
from robocrane.errors import InvalidInputError
from robocrane.kinematics.crane import Crane
from robocrane.motion import Trajectory, swing, time_parametrize, utilization
from robocrane.motion.trajectory import BLEND, RATE_HZ

__all__ = ["PATH_COLUMNS", "TRAJECTORY_COLUMNS", "read_path_csv", "read_trajectory_csv", "register",
           "write_trajectory_csv"]

Q = tuple(f"q{i}" for i in range(1, 8))
QD = tuple(f"qd{i}" for i in range(1, 8))
QDD = tuple(f"qdd{i}" for i in range(1, 8))
#: The columns of a path CSV and of a trajectory CSV (``qdd1..qdd7`` may follow in a trajectory).
PATH_COLUMNS = Q
TRAJECTORY_COLUMNS = ("t", *Q, *QD)
#: Default pendulum length of plot-trajectory [m]: the env's 5 m of rope and rigging plus half the module's 3 m.
ROPE_LENGTH_M = 6.5
#: Default load of plot-trajectory [kg]: the module of the sites (docs/paper-notes.md, entry 21).
MASS_KG = 2700.0


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    for command in (trajectory, plot_trajectory):
        group.add_command(command)


# -- CSV ----------------------------------------------------------------------------------------
def _header(path: Path, allowed: tuple[str, ...], what: str) -> list[str]:
    """The header's column names (lower case), refusing a name outside ``allowed``."""
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            header = next((row for row in csv.reader(handle) if any(cell.strip() for cell in row)), None)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InvalidInputError(f"cannot read {path}: {exc}") from exc
    if header is None:
        raise InvalidInputError(f"{path} is empty: expected a header line naming the columns {', '.join(allowed)}")
    names = [cell.strip().lower() for cell in header]
    unknown = [name for name in names if name not in allowed]
    if unknown:
        raise InvalidInputError(f"{path}: unknown column(s) {', '.join(map(repr, unknown))}; a {what} has the "
                                f"columns {', '.join(allowed)}")
    return names


def read_path_csv(path: Path) -> np.ndarray:
    """The joint waypoints ``(N, 7)`` [rad, m] of a path CSV (columns ``q1..q7``).

    Raises:
        InvalidInputError: On an unreadable file, an unknown or missing column, or a field that is not a number.
    """
    _header(path, PATH_COLUMNS, "path")
    return read_columns(path, PATH_COLUMNS, "waypoints")


def read_trajectory_csv(path: Path, crane: Crane) -> Trajectory:
    """The :class:`~robocrane.motion.Trajectory` of a trajectory CSV, checked against ``crane``'s joints.

    Raises:
        InvalidInputError: On an unreadable file, an unknown or missing column, a field that is not a finite
            number, times that do not increase strictly, or joints outside their limits.
    """
    names = _header(path, (*TRAJECTORY_COLUMNS, *QDD), "trajectory")
    given = [name for name in QDD if name in names]
    if given and len(given) != len(QDD):
        raise InvalidInputError(f"{path}: give all of qdd1..qdd7 or none, got {', '.join(given)}")
    values = read_columns(path, (*TRAJECTORY_COLUMNS, *given), "samples")
    t, q, qd = values[:, 0], values[:, 1:8], values[:, 8:15]
    if len(t) < 2:
        raise InvalidInputError(f"{path}: a trajectory needs at least 2 samples, got {len(t)}")
    step = np.flatnonzero(np.diff(t) <= 0)
    if step.size:
        i = int(step[0])
        raise InvalidInputError(f"{path}: t must increase strictly, got {float(t[i])!r} s then {float(t[i + 1])!r} s "
                                f"(data rows {i + 1} and {i + 2})")
    qdd = values[:, 15:22] if given else np.gradient(qd, t, axis=0)
    return Trajectory(t, q, qd, qdd, crane)


def write_trajectory_csv(path: Path, traj: Trajectory) -> None:
    """Write ``traj`` as a trajectory CSV (``t, q1..q7, qd1..qd7``), atomically; ``-`` writes to stdout.

    Raises:
        ModelFileError: When the file cannot be written.
    """
    from robocrane._files import open_output

    lines = [",".join(TRAJECTORY_COLUMNS), *number_lines(np.column_stack([traj.t, traj.q, traj.qd]))]
    text = "\n".join(lines) + "\n"
    if str(path) == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    with open_output(path, "the trajectory", newline="") as handle:
        handle.write(text)


# -- trajectory ----------------------------------------------------------------------------------
@click.command("trajectory")
@click.argument("path_csv", type=click.Path(dir_okay=False, path_type=Path), metavar="PATH.csv")
@click.option("-o", "--output", type=click.Path(dir_okay=False, allow_dash=True, path_type=Path), metavar="CSV",
              help="Where to write the trajectory (t, q1..q7, qd1..qd7). Default: stdout.")
@click.option("--rate", "rate_hz", type=float, default=RATE_HZ, show_default=True, metavar="HZ",
              help="Sample rate of the trajectory [Hz].")
@click.option("--blend", type=float, default=BLEND, show_default=True, metavar="SHARE",
              help="Share of each segment, at either end, where the path may round a corner (1: anywhere).")
@json_option
@crane_option
def trajectory(path_csv: Path, output: Path | None, rate_hz: float, blend: float, as_json: bool,
               crane: Crane) -> None:
    """Time a joint path: the fastest rest-to-rest motion through its waypoints within the joint limits.

    PATH.csv holds the waypoints, columns q1..q7 in SI units ([rad], [m]). The path is the straight
    joint-space line between two waypoints, its corners rounded within --blend of each segment; the motion
    stays within the crane's velocity and acceleration limits (robocrane info) at every sample; the CSV has the
    columns t, q1..q7, qd1..qd7 ([s], [rad], [m], [rad/s], [m/s]). A summary goes to stdout (to stderr when
    the CSV does). The waypoints come with no site: nothing is checked against obstacles (robocrane lift
    --trajectory checks a lift against its site). Exit 2 on bad input: NaN, unknown columns, joints
    outside their limits, fewer than 2 distinct waypoints.

    \b
    Example:   robocrane trajectory examples/lift_path.csv -o traj.csv
    In Python: robocrane.motion.time_parametrize(crane, path_q)
    """
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise click.BadParameter(f"must be a positive number of Hz, got {rate_hz!r}", param_hint="'--rate'")
    to_stdout = output is None or str(output) == "-"
    if as_json and to_stdout:
        raise click.UsageError("--json needs -o/--output (the trajectory CSV would share stdout)")
    path_q = read_path_csv(path_csv)
    traj = time_parametrize(crane, path_q, rate_hz=rate_hz, blend=blend)
    write_trajectory_csv(Path("-") if to_stdout else Path(output or "-"), traj)
    v_ratio, a_ratio = traj.limit_ratios()
    summary = {"waypoints": len(path_q), "duration_s": traj.duration, "samples": len(traj.t), "rate_hz": rate_hz,
               "time_scale": traj.time_scale, "max_velocity_ratio": float(v_ratio.max()),
               "max_acceleration_ratio": float(a_ratio.max())}
    if as_json:
        print_json({**summary, "output": str(output)})
        return
    line = (f"{len(path_q)} waypoints -> {traj.duration:.2f} s, {len(traj.t)} samples at {rate_hz:g} Hz; "
            f"largest speed {v_ratio.max():.3f} and acceleration {a_ratio.max():.3f} of their limits")
    if to_stdout:
        click.echo(line, err=True)
        return
    table = simple_table("joint", "largest |qd| / limit", "largest |qdd| / limit")
    for name, v, a in zip(crane.joint_names, v_ratio, a_ratio, strict=True):
        table.add_row(name, f"{v:.3f}", f"{a:.3f}")
    print_table(table, f"{line}; wrote {output}")


# -- plot-trajectory -----------------------------------------------------------------------------
@click.command("plot-trajectory")
@click.argument("trajectory_csv", type=click.Path(dir_okay=False, path_type=Path), metavar="TRAJ.csv")
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False, path_type=Path), metavar="IMAGE",
              help="Where to draw the figure (.png, .svg or .pdf).")
@click.option("--rope-length", type=float, default=ROPE_LENGTH_M, show_default=True, metavar="M",
              help="Boom tip to the load's centre of mass [m] (the env's 5 m rope plus half the 3 m module).")
@click.option("--mass", "mass_kg", type=float, default=MASS_KG, show_default=True, metavar="KG",
              help="The load [kg] for the load chart's utilization (the sites' module).")
@json_option
@crane_option
def plot_trajectory(trajectory_csv: Path, output: Path, rope_length: float, mass_kg: float, as_json: bool,
                    crane: Crane) -> None:
    """Draw a trajectory CSV: q(t) and qd(t) against their limits, the load's swing, the chart's utilization.

    TRAJ.csv has the columns t, q1..q7, qd1..qd7 (robocrane trajectory writes it). The swing is the load
    as a spherical pendulum of --rope-length under the boom tip (docs/motion.md); the utilization is
    --mass over the rated capacity at the tip's radius. Prints the duration, the peak and residual swing
    and the peak utilization. Exit 2 on bad input: NaN, times that do not increase, unknown columns.

    \b
    Example:   robocrane plot-trajectory traj.csv -o traj.png
    In Python: robocrane.motion.swing(traj, 6.5); robocrane.motion.utilization(crane, traj.q, 2700)
    """
    from robocrane.motion.plot import plot_trajectory as draw

    for value, hint in ((rope_length, "'--rope-length'"), (mass_kg, "'--mass'")):
        if not (math.isfinite(value) and value > 0):
            raise click.BadParameter(f"must be a positive finite number, got {value!r}", param_hint=hint)
    traj = read_trajectory_csv(trajectory_csv, crane)
    load = swing(traj, rope_length)
    util = utilization(crane, traj.q, mass_kg)
    draw(traj, output, swing=load, utilization=util, mass_kg=mass_kg)
    summary = {"duration_s": traj.duration, "max_swing_deg": math.degrees(load.peak),
               "residual_swing_deg": math.degrees(load.residual), "max_utilization": float(util.max()),
               "output": str(output)}
    if as_json:
        print_json(summary)
        return
    click.echo(f"{traj.duration:.2f} s: swing up to {summary['max_swing_deg']:.1f} deg "
               f"({summary['residual_swing_deg']:.1f} deg after the motion), utilization up to "
               f"{summary['max_utilization']:.2f} of the chart; wrote {output}")
