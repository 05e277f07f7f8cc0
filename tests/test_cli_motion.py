"""The motion commands of the CLI (trajectory, plot-trajectory): outputs, and one line with exit 2 on bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result

import robocrane
from robocrane.cli import cli
from robocrane.commands.motion import read_trajectory_csv
from robocrane.kinematics.crane_file import builtin_path

pytest.importorskip("toppra")

ROOT = Path(__file__).resolve().parents[1]
LIFT_PATH = ROOT / "examples" / "lift_path.csv"
HEADER = "t,q1,q2,q3,q4,q5,q6,q7,qd1,qd2,qd3,qd4,qd5,qd6,qd7"


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), prog_name="robocrane")


def assert_one_line_error(result: Result, message: str) -> None:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert result.stderr.splitlines() == [message]


@pytest.fixture(scope="module")
def traj_csv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("motion") / "traj.csv"
    result = run("trajectory", str(LIFT_PATH), "-o", str(path))
    assert result.exit_code == 0, result.output
    return path


def test_trajectory_writes_the_timed_path(traj_csv: Path, crane: robocrane.Crane) -> None:
    lines = traj_csv.read_text().splitlines()
    assert lines[0] == HEADER
    values = np.loadtxt(traj_csv, delimiter=",", skiprows=1)
    assert values.shape[1] == 15
    t, q, qd = values[:, 0], values[:, 1:8], values[:, 8:]
    expected = robocrane.motion.time_parametrize(crane, np.loadtxt(LIFT_PATH, delimiter=",", skiprows=1))
    np.testing.assert_array_equal(t, expected.t)  # shortest round-trip text: the floats read back equal
    np.testing.assert_array_equal(q, expected.q)
    np.testing.assert_array_equal(qd, expected.qd)
    assert np.all(np.abs(qd) <= crane.velocity_limits * (1 + 1e-12))


def test_trajectory_summary(tmp_path: Path) -> None:
    result = run("trajectory", str(LIFT_PATH), "-o", str(tmp_path / "t.csv"))
    assert result.exit_code == 0, result.output
    first = result.stdout.splitlines()[0]
    assert first.startswith("20 waypoints -> ") and first.endswith(f"wrote {tmp_path / 't.csv'}")
    assert "slew" in result.stdout and "largest |qd| / limit" in result.stdout
    data = json.loads(run("trajectory", str(LIFT_PATH), "-o", str(tmp_path / "t.csv"), "--json").stdout)
    assert data["waypoints"] == 20 and data["rate_hz"] == 50.0 and data["max_velocity_ratio"] <= 1 + 1e-12
    assert data["samples"] == len((tmp_path / "t.csv").read_text().splitlines()) - 1


def test_trajectory_to_stdout_keeps_the_summary_on_stderr() -> None:
    result = run("trajectory", str(LIFT_PATH), "--rate", "5")
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[0] == HEADER
    assert result.stderr.startswith("20 waypoints -> ") and "at 5 Hz" in result.stderr


def _path(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "path.csv"
    path.write_text(text)
    return path


GOOD = "0,-0.7,0.7,3.2,0,0,0\n1,-0.7,0.7,3.2,0,0,0\n"


@pytest.mark.parametrize(("text", "message"), [
    ("q1,q2,q3,q4,q5,q6,q7\n0,-0.7,0.7,3.2,0,0,0\nnan,-0.7,0.7,3.2,0,0,0\n",
     "line 3, column q1: 'nan' is not a finite number"),
    ("q1,q2,q3,q4,q5,q6,q7,q8\n" + GOOD.replace("\n", ",0\n"),
     "unknown column(s) 'q8'; a path has the columns q1, q2, q3, q4, q5, q6, q7"),
    ("q1,q2,q3,q4,q5,q6\n0,0,0,3.2,0,0\n", "the header must name the columns q1, q2, q3, q4, q5, q6, q7"),
    ("q1,q2,q3,q4,q5,q6,q7\n0,-0.7,0.7,3.2,0,0,0\n", "path_q needs at least 2 distinct waypoints"),
    ("q1,q2,q3,q4,q5,q6,q7\n0,-0.7,0.7,3.2,0,0,0\n0,-0.7,0.7,9.0,0,0,0\n", "joint tele1 = 9 m is above its upper"),
    ("", "is empty: expected a header line naming the columns q1, q2, q3, q4, q5, q6, q7"),
])
def test_bad_paths_are_one_line_and_exit_2(tmp_path: Path, text: str, message: str) -> None:
    path = _path(tmp_path, text)
    result = run("trajectory", str(path), "-o", str(tmp_path / "out.csv"))
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and len(result.stderr.splitlines()) == 1
    assert result.stderr.startswith("Error: ") and message in result.stderr
    assert not (tmp_path / "out.csv").exists()


def test_limits_of_zero_in_the_crane_file_are_one_line(tmp_path: Path) -> None:
    crane_file = tmp_path / "crane.toml"
    crane_file.write_text(builtin_path("copma510").read_text().replace("velocity = 12.0", "velocity = 0.0"))
    result = run("trajectory", str(LIFT_PATH), "-o", str(tmp_path / "out.csv"), "--crane", str(crane_file))
    assert_one_line_error(result, f"Error: {crane_file} joint 1 (slew): velocity must be a positive number of "
                                  "deg/s, got 0.0")


@pytest.mark.parametrize("rate", ["0", "-5", "nan"])
def test_a_bad_rate_is_one_line(rate: str) -> None:
    result = run("trajectory", str(LIFT_PATH), "--rate", rate)
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert f"Invalid value for '--rate': must be a positive number of Hz, got {float(rate)!r}" in result.stderr


def test_plot_trajectory_draws_and_summarizes(traj_csv: Path, tmp_path: Path) -> None:
    image = tmp_path / "traj.png"
    result = run("plot-trajectory", str(traj_csv), "-o", str(image))
    assert result.exit_code == 0, result.output
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and image.stat().st_size > 50_000
    assert result.stdout.endswith(f"of the chart; wrote {image}\n")
    data = json.loads(run("plot-trajectory", str(traj_csv), "-o", str(image), "--json").stdout)
    assert set(data) == {"duration_s", "max_swing_deg", "residual_swing_deg", "max_utilization", "output"}
    assert 0 < data["max_swing_deg"] < 45 and 0 < data["max_utilization"] < 1
    # the utilization is the chart's by hand at the largest radius of the path
    crane = robocrane.copma510()
    traj = read_trajectory_csv(traj_csv, crane)
    p = crane.position(traj.q)
    r = np.hypot(p[:, 0], p[:, 1])
    assert data["max_utilization"] == pytest.approx(2700.0 / crane.load_chart.capacity(r.max()), rel=1e-12)


def _traj(tmp_path: Path, rows: list[str], header: str = HEADER) -> Path:
    path = tmp_path / "traj.csv"
    path.write_text("\n".join([header, *rows]) + "\n")
    return path


REST = "-0.7,0.7,3.2,0,0,0"


@pytest.mark.parametrize(("header", "rows", "message"), [
    (HEADER, [f"0,0,{REST},0,0,0,0,0,0,0", f"0,0.1,{REST},0,0,0,0,0,0,0"],
     "t must increase strictly, got 0.0 s then 0.0 s (data rows 1 and 2)"),
    (HEADER, [f"0,0,{REST},0,0,0,0,0,0,0", f"1,nan,{REST},0,0,0,0,0,0,0"], "line 3, column q1: 'nan' is not a finite"),
    (HEADER + ",x", [f"0,0,{REST},0,0,0,0,0,0,0,1", f"1,0.1,{REST},0,0,0,0,0,0,0,1"],
     "unknown column(s) 'x'; a trajectory has the columns t, q1"),
    (HEADER + ",qdd1", [f"0,0,{REST},0,0,0,0,0,0,0,0", f"1,0.1,{REST},0,0,0,0,0,0,0,0"],
     "give all of qdd1..qdd7 or none, got qdd1"),
    (HEADER, [f"0,0,{REST},0,0,0,0,0,0,0"], "a trajectory needs at least 2 samples, got 1"),
    (HEADER, [f"0,0,{REST},0,0,0,0,0,0,0", f"1,4.0,{REST},0,0,0,0,0,0,0"], "joint slew = 229.2 deg is above"),
])
def test_bad_trajectories_are_one_line_and_exit_2(tmp_path: Path, header: str, rows: list[str], message: str) -> None:
    path = _traj(tmp_path, rows, header)
    result = run("plot-trajectory", str(path), "-o", str(tmp_path / "out.png"))
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and len(result.stderr.splitlines()) == 1
    assert result.stderr.startswith("Error: ") and message in result.stderr, result.stderr
    assert not (tmp_path / "out.png").exists()


def test_a_trajectory_csv_with_accelerations_reads_them(tmp_path: Path, crane: robocrane.Crane) -> None:
    rows = [f"{t},{0.01 * t * t},{REST},{0.02 * t},0,0,0,0,0,0,{0.02 + k},0,0,0,0,0,0" for k, t in enumerate((0, 1, 2))]
    header = HEADER + "," + ",".join(f"qdd{i}" for i in range(1, 8))
    traj = read_trajectory_csv(_traj(tmp_path, rows, header), crane)
    np.testing.assert_array_equal(traj.qdd[:, 0], [0.02, 1.02, 2.02])
    without = read_trajectory_csv(_traj(tmp_path, [r.rsplit(",", 7)[0] for r in rows]), crane)
    np.testing.assert_allclose(without.qdd[:, 0], [0.02, 0.02, 0.02])  # d/dt of qd1 = 0.02 t
    assert math.isclose(without.duration, 2.0)
