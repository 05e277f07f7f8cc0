"""The kinematics commands of the CLI (fk, info, urdf, ik, workspace): exit codes and exact output.

Expected values are computed by hand here (trigonometry of the home pose and of simple poses), not
by the library under test.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result

import robocrane
from robocrane.cli import cli
from robocrane.kinematics.crane_file import builtin_path

L1, L3 = 3.0, 5.6
HOME_X = L3 * math.cos(math.pi / 4)
HOME_Z = L1 + L3 * math.sin(math.pi / 4) + 3.2


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), prog_name="robocrane")


def rows(text: str) -> list[list[str]]:
    """The whitespace-separated tokens of every output line."""
    return [line.split() for line in text.splitlines()]


def assert_one_line_error(result: Result, code: int, message: str) -> None:
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output
    assert result.stderr.splitlines() == [message]


# -- help ------------------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["fk", "info", "urdf", "ik", "workspace"])
def test_every_command_has_help(command: str) -> None:
    for flag in ("--help", "-h"):
        result = run(command, flag)
        assert result.exit_code == 0
        assert result.output.startswith(f"Usage: robocrane {command} ")
        assert "In Python:" in result.output or command == "workspace"


# -- fk --------------------------------------------------------------------------------------
def test_fk_home_by_hand() -> None:
    result = run("fk", "--theta", "0", "-45", "45", "--d", "3.2", "0", "0", "0")
    assert result.exit_code == 0, result.output
    lines = rows(result.stdout)
    assert ["base", "axis", "position", "[m]", "tip", "x-axis", "tip", "y-axis", "tip", "z-axis"] in lines
    # Home: outer boom vertical, so the tip axes equal the base axes.
    assert ["x", f"{HOME_X:.6f}", "1.000000", "0.000000", "0.000000"] in lines
    assert ["y", "0.000000", "0.000000", "1.000000", "0.000000"] in lines
    assert ["z", f"{HOME_Z:.6f}", "0.000000", "0.000000", "1.000000"] in lines
    assert ["x", "3.959798", "1.000000", "0.000000", "0.000000"] in lines  # the same, written out


def test_fk_without_d_is_retracted_and_radians_match_degrees() -> None:
    explicit = run("fk", "--theta", "0", "-45", "45", "--d", "3.2", "0", "0", "0")
    retracted = run("fk", "--theta", "0", "-45", "45")
    radians = run("fk", "--radians", "--theta", "0", repr(-math.pi / 4), repr(math.pi / 4))
    assert retracted.exit_code == radians.exit_code == 0
    assert explicit.stdout == retracted.stdout == radians.stdout


def test_fk_json_by_hand() -> None:
    # Slew 90 deg, inner boom horizontal, knuckle 90 deg: the outer boom points horizontally along +y.
    # Tip: y = l3 + D with D = 3.2 + 1 + 0.5 + 0.3, z = l1; tip z-axis along +y, tip x-axis along -z.
    result = run("fk", "--theta", "90", "0", "90", "--d", "3.2", "1", "0.5", "0.3", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) == {"position", "rotation", "q"}
    np.testing.assert_allclose(data["position"], [0.0, L3 + 5.0, L1], atol=1e-12)
    np.testing.assert_allclose(data["rotation"], [[0, -1, 0], [0, 0, 1], [-1, 0, 0]], atol=1e-12)
    np.testing.assert_allclose(data["q"], [math.pi / 2, 0.0, math.pi / 2, 3.2, 1.0, 0.5, 0.3], atol=0)


def test_fk_json_round_trip() -> None:
    first = json.loads(run("fk", "--theta", "30", "-20", "60", "--d", "4", "1", "0", "2", "--json").stdout)
    q = [repr(v) for v in first["q"]]
    again = run("fk", "--radians", "--theta", *q[:3], "--d", *q[3:], "--json")
    assert json.loads(again.stdout) == first


@pytest.mark.parametrize(("args", "message"), [
    (["--theta", "0", "abc", "45"], "Error: Invalid value for '--theta': value 2 of --theta must be a number, "
                                    "got 'abc' (see 'robocrane fk --help')"),
    (["--theta", "0", "nan", "45"], "Error: Invalid value for '--theta': value 2 of --theta must be a finite "
                                    "number, got 'nan' (see 'robocrane fk --help')"),
    (["--theta", "0", "-45", "45", "--d", "3.2", "inf", "0", "0"],
     "Error: Invalid value for '--d': value 2 of --d must be a finite number, got 'inf' (see 'robocrane fk --help')"),
    (["--theta", "0", "-45"], "Error: Option '--theta' requires 3 arguments. (see 'robocrane fk --help')"),
    (["--theta", "0", "-45", "--d", "3.2", "0", "0", "0"],
     "Error: Invalid value for '--theta': value 3 of --theta is missing: found the option '--d' where a number "
     "belongs (see 'robocrane fk --help')"),
    (["--theta", "0", "-45", "45", "1"], "Error: Got unexpected extra argument (1) (see 'robocrane fk --help')"),
    ([], "Error: Missing option '--theta'. (see 'robocrane fk --help')"),
])
def test_fk_bad_input_is_one_line_exit_2(args: list[str], message: str) -> None:
    assert_one_line_error(run("fk", *args), 2, message)


@pytest.mark.parametrize(("args", "message"), [
    (["--theta", "0", "20", "45"], "Error: joint luff = 20 deg is above its upper limit 10 deg by 10 deg"),
    (["--theta", "-210", "-45", "45"], "Error: joint slew = -210 deg is below its lower limit -200 deg by 10 deg"),
    (["--theta", "0", "-45", "45", "--d", "6", "0", "0", "0"],
     "Error: joint tele1 = 6 m is above its upper limit 5.8 m by 0.2 m"),
    (["--theta", "0", "-45", "45", "--d", "3.2", "0", "-0.5", "0"],
     "Error: joint tele3 = -0.5 m is below its lower limit 0 m by 0.5 m"),
])
def test_fk_refuses_out_of_limit_joints(args: list[str], message: str) -> None:
    assert_one_line_error(run("fk", *args), 2, message)
    assert run("fk", *args, "--no-limits").exit_code == 0


@pytest.fixture(scope="module")
def short_boom_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    text = builtin_path("copma510").read_text()
    assert "l3 = 5.6" in text
    path = tmp_path_factory.mktemp("cranes") / "short.toml"
    path.write_text(text.replace("l3 = 5.6", "l3 = 4.0").replace('name = "copma510"', 'name = "short"'))
    return path


def test_crane_option(short_boom_file: Path, tmp_path: Path) -> None:
    data = json.loads(run("fk", "--theta", "0", "-45", "45", "--json", "--crane", str(short_boom_file)).stdout)
    np.testing.assert_allclose(data["position"], [4.0 * math.cos(math.pi / 4), 0.0,
                                                  L1 + 4.0 * math.sin(math.pi / 4) + 3.2], atol=1e-12)
    missing = tmp_path / "none.toml"
    assert_one_line_error(run("info", "--crane", str(missing)), 2, f"Error: crane file not found: {missing}")
    broken = tmp_path / "broken.toml"
    broken.write_text(short_boom_file.read_text().replace("l1 = 3.0", "l1 = 'high'"))
    assert_one_line_error(run("ik", "1", "2", "3", "--crane", str(broken)), 2,
                          f"Error: {broken} [lengths]: l1 must be a finite number, got 'high'")


# -- info ------------------------------------------------------------------------------------
def test_info_table() -> None:
    result = run("info")
    assert result.exit_code == 0, result.output
    lines = rows(result.stdout)
    assert ["i", "joint", "kind", "alpha_{i-1}", "a_{i-1}", "theta_i", "d_i"] in lines
    # Table 2 with l1 = 3 m and l3 = 5.6 m.
    assert ["1", "slew", "revolute", "0", "0", "theta1", "3"] in lines
    assert ["2", "luff", "revolute", "-90", "0", "theta2", "0"] in lines
    assert ["3", "fold", "revolute", "0", "5.6", "theta3", "0"] in lines
    assert ["4", "tele1", "prismatic", "90", "0", "0", "d4"] in lines
    assert ["7", "tele4", "prismatic", "0", "0", "0", "d7"] in lines
    assert ["slew", "revolute", "-200", "200", "0", "deg"] in lines
    assert ["luff", "revolute", "-80", "10", "-45", "deg"] in lines
    assert ["tele1", "prismatic", "3.2", "5.8", "3.2", "m"] in lines
    assert ["tele2", "prismatic", "0", "2.6", "0", "m"] in lines
    assert "transform" not in result.stdout  # identity base and tool are not shown
    # the motion limits in the file's units and the load chart with its load moment (radius x capacity)
    assert ["joint", "velocity", "acceleration", "unit"] in lines
    assert ["slew", "12", "6", "deg/s,", "deg/s^2"] in lines
    assert ["fold", "10", "10", "deg/s,", "deg/s^2"] in lines
    assert ["tele4", "0.25", "0.25", "m/s,", "m/s^2"] in lines
    assert ["4", "12500", "50"] in lines and ["19.2", "2100", "40.32"] in lines
    assert "COPMA 510's" not in result.stdout  # the file gives every entry


def test_info_names_the_entries_a_crane_file_leaves_out() -> None:
    path = Path(__file__).parent / "kinematics" / "data" / "telescopes_offset.toml"
    result = run("info", "--crane", str(path))
    assert result.exit_code == 0, result.output
    assert ("Motion limits (largest joint speed and acceleration); velocity and acceleration (the crane file "
            "gives none: the COPMA 510's)") in result.stdout
    assert "0 beyond the last (the crane file gives none: the COPMA 510's)" in result.stdout
    assert json.loads(run("info", "--crane", str(path), "--json").stdout)["defaulted"] == [
        "velocity", "acceleration", "load_chart"]


def test_info_json() -> None:
    data = json.loads(run("info", "--json").stdout)
    assert data["joint_names"] == ["slew", "luff", "fold", "tele1", "tele2", "tele3", "tele4"]
    assert [link["alpha_prev"] for link in data["links"]] == [0.0, -math.pi / 2, 0.0, math.pi / 2, 0.0, 0.0, 0.0]
    assert [link["a_prev"] for link in data["links"]] == [0.0, 0.0, L3, 0.0, 0.0, 0.0, 0.0]
    assert data["links"][0]["d"] == L1
    np.testing.assert_allclose(data["lower"], [math.radians(-200), math.radians(-80), math.radians(-80),
                                               3.2, 0, 0, 0], rtol=1e-15)
    np.testing.assert_allclose(data["home"], [0, -math.pi / 4, math.pi / 4, 3.2, 0, 0, 0], rtol=1e-15)
    assert data["base"] == np.eye(4).tolist() and data["tool"] == np.eye(4).tolist()
    np.testing.assert_allclose(data["velocity_limits"], [math.radians(12), math.radians(6), math.radians(10),
                                                         0.25, 0.25, 0.25, 0.25], rtol=1e-15)
    np.testing.assert_allclose(data["acceleration_limits"][:3], np.radians([6, 6, 10]), rtol=1e-15)
    assert data["load_chart"]["radius_m"][-1] == 19.2 and data["load_chart"]["capacity_kg"][0] == 12500.0
    assert data["defaulted"] == []


def test_info_shows_a_non_identity_base() -> None:
    from robocrane.commands.kinematics import info
    from robocrane.dh.chain import DHChain

    crane = robocrane.copma510()
    base = np.eye(4)
    base[:3, 3] = [1.5, -2.0, 0.25]
    crane.chain = DHChain(crane.chain.links, base=base, name=crane.name, end_frame="boom_tip")
    runner = CliRunner()
    with runner.isolation() as (out, _err, _):
        assert info.callback is not None
        info.callback(as_json=False, crane=crane)
    lines = rows(out.getvalue().decode())
    i = lines.index(["Base", "transform", "(world", "to", "frame", "0)"])
    assert lines[i + 2:i + 6] == [["1.000000", "0.000000", "0.000000", "1.500000"],
                                  ["0.000000", "1.000000", "0.000000", "-2.000000"],
                                  ["0.000000", "0.000000", "1.000000", "0.250000"],
                                  ["0.000000", "0.000000", "0.000000", "1.000000"]]
    assert ["Tool", "transform", "(last", "DH", "frame", "to", "tool)"] not in lines


# -- urdf ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def written_urdf(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("urdf") / "crane.urdf"
    result = run("urdf", "-o", str(path))
    assert result.exit_code == 0, result.output
    assert result.stdout == (f"Wrote {path}: robot 'copma510', 7 joints (slew, luff, fold, tele1, tele2, tele3, "
                             "tele4), end frame 'boom_tip'\n")
    return path


def test_urdf_write_and_check(written_urdf: Path) -> None:
    result = run("urdf", "--check", str(written_urdf))
    assert result.exit_code == 0, result.output
    lines = rows(result.stdout)
    assert ["slew", "revolute", "link0", "->", "link1", "-200", "deg", "200", "deg"] in lines
    assert ["luff", "revolute", "link1", "->", "link2", "-80", "deg", "10", "deg"] in lines
    assert ["tele1", "prismatic", "link3", "->", "link4", "3.2", "m", "5.8", "m"] in lines
    assert ["base_fixed", "fixed", "world", "->", "link0", "-", "-"] in lines
    assert "Pinocchio: model built, nq = 7, nv = 7" in result.stdout.splitlines()
    assert result.stdout.splitlines()[-1] == f"OK: {written_urdf} loads in yourdfpy and Pinocchio"
    data = json.loads(run("urdf", "--check", str(written_urdf), "--json").stdout)
    assert data["ok"] is True and data["problems"] == [] and data["pinocchio_nq"] == 7
    movable = [j for j in data["joints"] if j["type"] != "fixed"]
    assert [j["name"] for j in movable] == ["slew", "luff", "fold", "tele1", "tele2", "tele3", "tele4"]
    assert movable[0]["lower"] == pytest.approx(math.radians(-200), rel=1e-12)
    assert movable[3]["upper"] == 5.8


def _broken(written: Path, tmp_path: Path, old: str, new: str) -> Path:
    text = written.read_text()
    assert old in text
    path = tmp_path / "broken.urdf"
    path.write_text(text.replace(old, new, 1))
    return path


def test_urdf_check_lower_above_upper(written_urdf: Path, tmp_path: Path) -> None:
    path = _broken(written_urdf, tmp_path, 'lower="0.0" upper="2.6"', 'lower="2.0" upper="1.0"')
    result = run("urdf", "--check", str(path))
    assert_one_line_error(result, 1, f"Error: {path} is broken (1 problem)")
    assert "problem: joint 'tele2' has lower limit 2 m above its upper limit 1 m" in result.stdout.splitlines()


def test_urdf_check_malformed_missing_and_dangling(written_urdf: Path, tmp_path: Path) -> None:
    truncated = tmp_path / "truncated.urdf"
    truncated.write_text(written_urdf.read_text()[:-40])
    result = run("urdf", "--check", str(truncated))
    assert_one_line_error(result, 1, f"Error: {truncated} is broken (1 problem)")
    assert result.stdout.startswith(f"problem: {truncated} is not well-formed XML: ")

    missing = tmp_path / "none.urdf"
    result = run("urdf", "--check", str(missing))
    assert_one_line_error(result, 1, f"Error: {missing} is broken (1 problem)")
    assert result.stdout == f"problem: {missing} does not exist\n"

    dangling = _broken(written_urdf, tmp_path, '<parent link="link2"/>', '<parent link="nowhere"/>')
    data = json.loads(run("urdf", "--check", str(dangling), "--json").stdout)
    assert data["ok"] is False and data["pinocchio_nq"] is None
    assert data["problems"][0] == "joint 'fold' names the parent link 'nowhere', which is not declared"
    assert data["problems"][1].startswith("Pinocchio cannot build a model: Failed to build tree: parent link "
                                          "[nowhere] of joint [fold] not found.")


def test_urdf_needs_exactly_one_action(written_urdf: Path) -> None:
    message = ("Error: give either -o FILE (write the URDF) or --check FILE (check a URDF) "
               "(see 'robocrane urdf --help')")
    assert_one_line_error(run("urdf"), 2, message)
    assert_one_line_error(run("urdf", "-o", "x.urdf", "--check", str(written_urdf)), 2, message)


def test_urdf_write_to_a_missing_folder(tmp_path: Path) -> None:
    target = tmp_path / "no" / "crane.urdf"
    assert_one_line_error(run("urdf", "-o", str(target)), 2,
                          f"Error: cannot write URDF to {target}: No such file or directory")


# -- ik --------------------------------------------------------------------------------------
LOWER = [math.radians(-200), math.radians(-80), math.radians(-80), 3.2, 0.0, 0.0, 0.0]
UPPER = [math.radians(200), math.radians(10), math.radians(100), 5.8, 2.6, 2.6, 2.6]
JOINTS = ["slew", "luff", "fold", "tele1", "tele2", "tele3", "tele4"]


def tip_by_hand(q: list[float]) -> list[float]:
    """Boom-tip position of the crane: the outer boom makes the angle theta2 + theta3 with the vertical."""
    t1, t2, t3 = q[:3]
    extension = sum(q[3:])
    radius = extension * math.sin(t2 + t3) + L3 * math.cos(t2)
    return [radius * math.cos(t1), radius * math.sin(t1), L1 - L3 * math.sin(t2) + extension * math.cos(t2 + t3)]


def assert_within_limits(q: list[float]) -> None:
    assert all(lo <= v <= hi for lo, v, hi in zip(LOWER, q, UPPER, strict=True)), q


@pytest.mark.parametrize("method", ["closed-form", "qp"])
def test_ik_success_json(method: str) -> None:
    target = [6.0, 2.0, 9.0]
    result = run("ik", *map(str, target), "--method", method, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert {"success", "q", "position_error", "method", "reason"} <= set(data)
    assert data["success"] is True and data["method"] == method and data["reason"] == ""
    assert data["position_error"] < 1e-6
    np.testing.assert_allclose(tip_by_hand(data["q"]), target, atol=1e-6)
    assert_within_limits(data["q"])


def test_ik_table_and_negative_coordinates() -> None:
    # The target is behind the crane (x < 0): "-4" must be read as a number, not an option.
    result = run("ik", "-4", "-3", "8")
    assert result.exit_code == 0, result.output
    lines = rows(result.stdout)
    assert [line[0] for line in lines if line and line[0] in JOINTS] == JOINTS
    assert ["target", "[m]", "(-4.000000,", "-3.000000,", "8.000000)"] in lines
    assert ["method", "closed-form"] in lines and ["success", "yes"] in lines
    slew_deg = float(next(line for line in lines if line[:1] == ["slew"])[1])
    # The slew angle faces the target: atan2(-3, -4), or the same direction one turn away within +-200 deg.
    facing = math.degrees(math.atan2(-3.0, -4.0))
    assert min(abs(slew_deg - facing), abs(slew_deg - facing - 360.0)) < 1e-5


def test_ik_from_is_degrees_and_metres() -> None:
    # Start the QP at a solution of the target: it must stay there, which it only does if --from is read
    # as degrees for the angles and metres for the extensions.
    start_deg = [25.0, -30.0, 70.0, 4.0, 0.5, 0.5, 0.5]
    start = [math.radians(v) for v in start_deg[:3]] + start_deg[3:]
    target = tip_by_hand(start)
    result = run("ik", *map(repr, target), "--method", "qp", "--from", *map(str, start_deg), "--json")
    assert result.exit_code == 0, result.output
    np.testing.assert_allclose(json.loads(result.stdout)["q"], start, atol=1e-6)
    radians = run("ik", *map(repr, target), "--method", "qp", "--radians", "--from", *map(repr, start), "--json")
    np.testing.assert_allclose(json.loads(radians.stdout)["q"], start, atol=1e-6)


@pytest.mark.parametrize("method", ["closed-form", "qp"])
def test_ik_unreachable_exits_1_with_reason_and_nearest_point(method: str) -> None:
    # Far above the longest boom: l1 + l3 + 13.6 m = 22.2 m. The nearest point is named once, by the
    # backend's reason (closed form) or by the CLI (numeric backends).
    result = run("ik", "0", "0", "60", "--method", method)
    assert result.exit_code == 1
    assert "Traceback" not in result.output
    (line,) = result.stderr.splitlines()
    assert line.startswith("Error: ") and line.lower().count("nearest reachable point") == 1
    assert ["success", "no"] in rows(result.stdout)
    data = json.loads(run("ik", "0", "0", "60", "--method", method, "--json").stdout)
    assert data["success"] is False and data["reason"]
    assert len(data["nearest_reachable"]) == 3 and data["nearest_reachable"][2] < 60.0
    assert_within_limits(data["q"])


@pytest.mark.parametrize(("args", "message"), [
    (["6", "abc", "9"], "Error: Invalid value: value 2 of X Y Z [m] must be a number, got 'abc'"),
    (["6", "nan", "9"], "Error: Invalid value: value 2 of X Y Z [m] must be a finite number, got 'nan'"),
    (["6", "2"], "Error: Invalid value: expected 3 numbers (X Y Z [m]), got 2: 6 2"),
    (["6", "2", "9", "1"], "Error: Invalid value: expected 3 numbers (X Y Z [m]), got 4: 6 2 9 1"),
    ([], "Error: give a target X Y Z [m] or --batch CSV"),
    (["6", "2", "9", "--method", "newton"],
     "Error: Invalid value for '--method': 'newton' is not one of 'closed-form', 'qp', 'pinocchio', 'placo'."),
    (["6", "2", "9", "--from", "0", "-45", "45", "3.2", "0", "0"], "Error: Option '--from' requires 7 arguments."),
    (["6", "2", "9", "--from", "0", "-45", "45", "3.2", "0", "x", "0"],
     "Error: Invalid value for '--from': value 6 of --from must be a number, got 'x'"),
    (["6", "2", "9", "-o", "out.csv"], "Error: -o/--output needs --batch CSV"),
])
def test_ik_bad_input_exit_2(args: list[str], message: str) -> None:
    assert_one_line_error(run("ik", *args), 2, f"{message} (see 'robocrane ik --help')")


# -- ik --batch ------------------------------------------------------------------------------
def _write_targets(path: Path, points: list[list[float]], header: str = "x,y,z") -> Path:
    path.write_text(header + "\n" + "".join(",".join(repr(v) for v in p) + "\n" for p in points))
    return path


def test_ik_batch_round_trip(tmp_path: Path) -> None:
    configurations = [[0.3, -0.5, 0.9, 3.5, 0.2, 0.0, 1.0], [-2.0, -1.2, 1.5, 5.0, 2.6, 2.6, 2.6],
                      [3.1, 0.1, -0.5, 3.2, 0.0, 0.0, 0.0]]
    points = [tip_by_hand(q) for q in configurations] + [[0.0, 0.0, 60.0]]
    targets = _write_targets(tmp_path / "targets.csv", points)
    solutions = tmp_path / "solutions.csv"
    result = run("ik", "--batch", str(targets), "-o", str(solutions))
    assert result.exit_code == 1  # one target is out of reach
    assert result.stderr.splitlines()[-1] == f"Solved 3 of 4 targets with closed-form; wrote {solutions}"
    with solutions.open(newline="") as handle:
        reader = csv.DictReader(handle)
        assert reader.fieldnames == ["x", "y", "z", "success", "position_error", "slew_rad", "luff_rad", "fold_rad",
                                     "tele1_m", "tele2_m", "tele3_m", "tele4_m", "reason"]
        table = list(reader)
    assert [[float(r[c]) for c in "xyz"] for r in table] == points  # exact: floats are written in full
    assert [r["success"] for r in table] == ["true", "true", "true", "false"]
    for row, point in zip(table[:3], points[:3], strict=True):
        q = [float(row[c]) for c in reader.fieldnames[5:12]]
        np.testing.assert_allclose(tip_by_hand(q), point, atol=1e-6)
        assert_within_limits(q)
        assert float(row["position_error"]) < 1e-6 and row["reason"] == ""
    assert table[3]["reason"] != ""


def test_ik_batch_large_file_to_stdout(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    q = rng.uniform(LOWER, UPPER, size=(3000, 7))
    points = [tip_by_hand(row) for row in q.tolist()]
    targets = tmp_path / "many.csv"  # columns in any order, with spaces and capitals in the header
    targets.write_text(" Z , x,y\n" + "".join(f"{p[2]!r},{p[0]!r},{p[1]!r}\n" for p in points))
    result = run("ik", "--batch", str(targets))
    assert result.exit_code == 0, result.stderr
    assert result.stderr.splitlines()[-1] == "Solved 3000 of 3000 targets with closed-form"
    table = list(csv.reader(result.stdout.splitlines()))
    assert len(table) == 3001
    np.testing.assert_array_equal(np.array([row[:3] for row in table[1:]], dtype=float), points)


@pytest.mark.parametrize(("text", "message"), [
    ("x,y,z\n1,2,3\n4,abc,6\n", "line 3, column y: 'abc' is not a number"),
    ("x,y,z\n1,2,3\n\n4,5\n", "line 4: expected 3 fields (x,y,z), got 2"),
    ("x,y,z\n1,2,inf\n", "line 2, column z: 'inf' is not a finite number"),
    ("a,b,c\n1,2,3\n", "line 1: the header must name the columns x, y, z, got 'a,b,c'"),
])
def test_ik_batch_malformed_csv(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    assert_one_line_error(run("ik", "--batch", str(path)), 2, f"Error: {path} {message}")


def test_ik_batch_empty_and_header_only(tmp_path: Path) -> None:
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    assert_one_line_error(run("ik", "--batch", str(empty)), 2,
                          f"Error: {empty} is empty: expected a header line naming the columns x, y, z")
    header = tmp_path / "header.csv"
    header.write_text("x,y,z\n")
    assert_one_line_error(run("ik", "--batch", str(header)), 2, f"Error: {header} has a header but no targets")


# -- workspace -------------------------------------------------------------------------------
def test_workspace_writes_an_image(tmp_path: Path) -> None:
    path = tmp_path / "workspace.png"
    result = run("workspace", "-o", str(path))
    assert result.exit_code == 0, result.output
    assert result.stdout == f"Wrote {path}\n"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    missing = tmp_path / "no" / "workspace.png"
    result = run("workspace", "-o", str(missing))
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert result.stderr.startswith(f"Error: cannot write the figure to {missing}: ")
    assert len(result.stderr.splitlines()) == 1


# -- issue 14 --------------------------------------------------------------------------------
def test_ik_batch_reads_a_csv_with_a_byte_order_mark_issue_14(tmp_path: Path) -> None:
    targets = tmp_path / "excel.csv"
    targets.write_bytes(b"\xef\xbb\xbfx,y,z\r\n6,2,8\r\n")  # Excel's "CSV UTF-8" export
    result = run("ik", "--batch", str(targets))
    assert result.exit_code == 0, result.output
    row = next(csv.DictReader(result.stdout.splitlines()))
    assert [float(row[c]) for c in "xyz"] == [6.0, 2.0, 8.0] and row["success"] == "true"


def test_ik_batch_output_is_atomic_and_one_line_on_failure_issue_14(tmp_path: Path) -> None:
    targets = _write_targets(tmp_path / "targets.csv", [[6.0, 2.0, 8.0]])
    old = tmp_path / "out.csv"
    old.write_text("old\n")
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    for path, reason in ((blocker / "out.csv", f"{blocker} exists and is not a folder"),
                         (Path("/dev/full"), "No space left on device")):
        assert_one_line_error(run("ik", "--batch", str(targets), "-o", str(path)), 2,
                              f"Error: cannot write the solutions to {path}: {reason}")
    assert run("ik", "--batch", str(targets), "-o", str(old)).exit_code == 0
    assert old.read_text().startswith("x,y,z,success") and sorted(p.name for p in tmp_path.iterdir()) == [
        "a-file", "out.csv", "targets.csv"]


def test_underscored_numbers_are_refused_issue_14(tmp_path: Path) -> None:
    assert_one_line_error(run("fk", "--theta", "1_0", "0", "0"), 2,
                          "Error: Invalid value for '--theta': value 1 of --theta must be a number, got '1_0' "
                          "(see 'robocrane fk --help')")
    targets = _write_targets(tmp_path / "t.csv", [[6.0, 2.0, 8.0]], header="x,y,z")
    targets.write_text("x,y,z\n6,2,8_0\n")
    assert_one_line_error(run("ik", "--batch", str(targets)), 2,
                          f"Error: {targets} line 2, column z: '8_0' is not a number")


def test_fk_prints_huge_numbers_in_exponent_form_issue_14() -> None:
    result = run("fk", "--no-limits", "--theta", "0", "0", "0", "--d", "1e308", "0", "0", "0")
    assert result.exit_code == 0, result.output
    z_row = next(r for r in rows(result.stdout) if r[:1] == ["z"])
    assert z_row[1] == "1.000000e+308" and max(len(line) for line in result.stdout.splitlines()) < 80


def test_urdf_is_indented_issue_14(tmp_path: Path) -> None:
    path = tmp_path / "crane.urdf"
    assert run("urdf", "-o", str(path)).exit_code == 0
    lines = path.read_text().splitlines()
    assert lines[0].startswith("<?xml") and lines[1] == '<robot name="copma510">'
    assert '  <link name="world"/>' in lines and lines[-1] == "</robot>"
    assert run("urdf", "--check", str(path)).exit_code == 0
