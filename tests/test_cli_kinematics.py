"""The kinematics commands of the CLI (fk, info, urdf, ik, workspace): exit codes and exact output.

Expected values are computed by hand here (trigonometry of the home pose and of simple poses), not
by the library under test.
"""

from __future__ import annotations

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
