"""check_urdf on sound files (the crane, the UR5 of example-robot-data) and on files broken one way each."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import robocrane
from robocrane.dh.urdf_check import check_urdf


@pytest.fixture(scope="module")
def crane_urdf_text() -> str:
    return robocrane.copma510().to_urdf_string()


def _write(tmp_path: Path, text: str, name: str = "robot.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _edit(text: str, old: str, new: str) -> str:
    assert old in text
    return text.replace(old, new, 1)


def test_crane_urdf_is_sound(crane_urdf_text: str, tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    report = check_urdf(_write(tmp_path, crane_urdf_text))
    assert report.ok and report.problems == ()
    assert report.robot_name == "copma510" and report.links == 10
    assert (report.pinocchio_nq, report.pinocchio_nv) == (7, 7)
    movable = [j for j in report.joints if j.type != "fixed"]
    assert [(j.name, j.type) for j in movable] == [("slew", "revolute"), ("luff", "revolute"), ("fold", "revolute"),
                                                   ("tele1", "prismatic"), ("tele2", "prismatic"),
                                                   ("tele3", "prismatic"), ("tele4", "prismatic")]
    assert movable[1].lower == pytest.approx(math.radians(-80), rel=1e-12)
    assert (movable[3].lower, movable[3].upper) == (3.2, 5.8)
    assert capfd.readouterr() == ("", "")


def test_ur5_from_example_robot_data_is_sound() -> None:
    from example_robot_data.robots_loader import getModelPath

    relative = "ur_description/urdf/ur5_robot.urdf"
    report = check_urdf(Path(getModelPath(relative)) / relative)
    assert report.ok, report.problems
    revolute = [j for j in report.joints if j.type == "revolute"]
    assert [j.name for j in revolute] == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                          "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    assert revolute[2].lower == pytest.approx(-math.pi, abs=1e-10)
    assert report.pinocchio_nq == 6


def test_missing_file_and_directory(tmp_path: Path) -> None:
    assert check_urdf(tmp_path / "none.urdf").problems == (f"{tmp_path / 'none.urdf'} does not exist",)
    assert check_urdf(tmp_path).problems == (f"{tmp_path} is a directory",)


def test_malformed_and_non_urdf_xml(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, '<robot name="r">\n  <link name="a">\n</robot>\n')
    assert check_urdf(path).problems == (
        f"{path} is not well-formed XML: mismatched tag (line 3, column 3)",)
    empty = _write(tmp_path, "", "empty.urdf")
    assert check_urdf(empty).problems == (f"{empty} is not well-formed XML: no element found (line 1, column 1)",)
    other = _write(tmp_path, "<sdf/>", "other.urdf")
    assert check_urdf(other).problems == (f"{other} is XML but not URDF: the root element is <sdf>, not <robot>",)
    assert capfd.readouterr() == ("", "")


def test_lower_above_upper(crane_urdf_text: str, tmp_path: Path) -> None:
    text = _edit(crane_urdf_text, 'lower="3.2" upper="5.8"', 'lower="5.8" upper="3.2"')
    report = check_urdf(_write(tmp_path, text))
    assert report.problems == ("joint 'tele1' has lower limit 5.8 m above its upper limit 3.2 m",)
    assert report.pinocchio_nq == 7  # Pinocchio accepts it: the check must not rely on Pinocchio alone


def test_missing_limit_reported_by_all_three(crane_urdf_text: str, tmp_path: Path,
                                             capfd: pytest.CaptureFixture[str]) -> None:
    text = _edit(crane_urdf_text, '<limit effort="1000000.0" velocity="10.0" lower="3.2" upper="5.8"/>', "")
    report = check_urdf(_write(tmp_path, text))
    assert report.problems[:2] == ("yourdfpy: URDFIncompleteError: The <limit> of a (prismatic, revolute) joint "
                                   "is missing.", "prismatic joint 'tele1' has no lower and upper limit")
    assert report.problems[2].startswith("Pinocchio cannot build a model: Joint [tele1] is of type PRISMATIC "
                                         "without limits")
    assert capfd.readouterr() == ("", "")  # urdfdom's C++ messages are captured into the report


def test_tree_defects(crane_urdf_text: str, tmp_path: Path) -> None:
    duplicate = _edit(crane_urdf_text, '<link name="link3"/>', '<link name="link3"/><link name="link3"/>')
    assert check_urdf(_write(tmp_path, duplicate)).problems[0] == "link name 'link3' is used 2 times"
    cycle = _edit(crane_urdf_text, '<parent link="world"/>\n    <child link="link0"/>',
                  '<parent link="link5"/>\n    <child link="link0"/>')
    assert check_urdf(_write(tmp_path, cycle)).problems == (
        "links not connected to the root 'world' (a cycle): boom_tip, link0, link1, link2, link3, link4, link5, "
        "link6, link7",)
    two_parents = _edit(crane_urdf_text, '<parent link="link3"/>\n    <child link="link4"/>',
                        '<parent link="link3"/>\n    <child link="link2"/>')
    problems = check_urdf(_write(tmp_path, two_parents)).problems
    assert problems[0] == "link 'link2' has two parent joints ('luff' and 'tele1')"
    assert "the links must form one tree with one root, found 2 roots: link4, world" in problems


# -- the whole report on every early exit, and the sentences of each defect (issue 20's mutation run) --
from robocrane.dh.urdf_check import UrdfJoint, UrdfReport  # noqa: E402


def test_early_exits_report_nothing_but_the_problem(tmp_path: Path) -> None:
    missing = tmp_path / "none.urdf"
    assert check_urdf(missing) == UrdfReport(missing, "", 0, (), (f"{missing} does not exist",))
    assert check_urdf(str(tmp_path)) == UrdfReport(tmp_path, "", 0, (), (f"{tmp_path} is a directory",))
    broken = _write(tmp_path, "<robot", "broken.urdf")
    report = check_urdf(broken)
    assert (report.path, report.robot_name, report.links, report.joints, report.pinocchio_nq) == (broken, "", 0, (),
                                                                                                   None)
    other = _write(tmp_path, '<sdf name="x"/>', "other.urdf")
    assert check_urdf(other) == UrdfReport(other, "", 0, (), (
        f"{other} is XML but not URDF: the root element is <sdf>, not <robot>",))
    assert not check_urdf(other).ok


def _urdf(joints: str, links: str = "abc", name: str = ' name="r"') -> str:
    declared = "".join(f'<link name="{link}"/>' for link in links)
    return f"<robot{name}>{declared}{joints}</robot>"


def _joint(name: str, parent: str, child: str, kind: str = "fixed", limit: str = "") -> str:
    axis = '<axis xyz="0 0 1"/>' if kind != "fixed" else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0 0 0" rpy="0 0 0"/>{axis}{limit}</joint>')


def _limit(lower: str, upper: str) -> str:
    return f'<limit effort="1" velocity="1" lower="{lower}" upper="{upper}"/>'


def test_a_sound_small_file_reports_its_joints(tmp_path: Path) -> None:
    path = _write(tmp_path, _urdf(_joint("j1", "a", "b", "revolute", _limit("-1", "1"))
                                  + _joint("j2", "b", "c", "prismatic", _limit("0.5", "0.5"))))
    report = check_urdf(path)
    assert report == UrdfReport(path, "r", 3, (UrdfJoint("j1", "revolute", "a", "b", -1.0, 1.0),
                                               UrdfJoint("j2", "prismatic", "b", "c", 0.5, 0.5)), (), 2, 2)
    assert report.ok  # lower == upper (a locked joint) is a limit, not a defect


def test_a_robot_without_a_name_reports_an_empty_name(tmp_path: Path) -> None:
    report = check_urdf(_write(tmp_path, _urdf(_joint("j1", "a", "b") + _joint("j2", "b", "c"), name="")))
    assert report.robot_name == ""


def test_duplicate_joint_names_are_counted(tmp_path: Path) -> None:
    text = _urdf(_joint("j", "a", "b") + _joint("j", "b", "c") + _joint("j", "c", "d"), links="abcd")
    assert "joint name 'j' is used 3 times" in check_urdf(_write(tmp_path, text)).problems
    text = _urdf(_joint("j", "a", "b") + _joint("j", "b", "c"))
    assert "joint name 'j' is used 2 times" in check_urdf(_write(tmp_path, text)).problems


def test_undeclared_links_name_their_role(tmp_path: Path) -> None:
    problems = check_urdf(_write(tmp_path, _urdf(_joint("j1", "a", "b") + _joint("j2", "x", "c")))).problems
    assert "joint 'j2' names the parent link 'x', which is not declared" in problems
    problems = check_urdf(_write(tmp_path, _urdf(_joint("j1", "a", "b") + _joint("j2", "b", "y")))).problems
    assert "joint 'j2' names the child link 'y', which is not declared" in problems


def test_a_ring_of_links_has_no_root(tmp_path: Path) -> None:
    text = _urdf(_joint("j1", "a", "b") + _joint("j2", "b", "c") + _joint("j3", "c", "a"))
    assert "the links must form one tree with one root, found 0 roots (a cycle)" in check_urdf(
        _write(tmp_path, text)).problems


@pytest.mark.parametrize("kind, lower, upper, unit", [("revolute", "-inf", "1", "rad"), ("prismatic", "0", "inf", "m")])
def test_a_non_finite_limit_names_its_unit(tmp_path: Path, kind: str, lower: str, upper: str, unit: str) -> None:
    text = _urdf(_joint("j1", "a", "b", kind, _limit(lower, upper)) + _joint("j2", "b", "c"))
    problems = check_urdf(_write(tmp_path, text)).problems
    assert f"joint 'j1' has a non-finite limit [{float(lower)}, {float(upper)}] {unit}" in problems


def test_a_revolute_lower_above_upper_is_in_rad(tmp_path: Path) -> None:
    text = _urdf(_joint("j1", "a", "b", "revolute", _limit("1", "-1")) + _joint("j2", "b", "c"))
    assert "joint 'j1' has lower limit 1 rad above its upper limit -1 rad" in check_urdf(
        _write(tmp_path, text)).problems


def test_one_missing_bound_is_named(tmp_path: Path) -> None:
    text = _urdf(_joint("j1", "a", "b", "prismatic", '<limit effort="1" velocity="1" upper="1"/>')
                 + _joint("j2", "b", "c"))
    report = check_urdf(_write(tmp_path, text))
    assert (report.joints[0].lower, report.joints[0].upper) == (None, 1.0)
    assert report.problems == ("yourdfpy: URDFIncompleteError: Tag <limit> of joint is missing attribute 'lower'.",
                               "prismatic joint 'j1' has no lower limit")


def test_a_file_yourdfpy_cannot_load_keeps_the_robot_name_and_says_why(tmp_path: Path) -> None:
    path = _write(tmp_path, '<robot name="r"><link/></robot>')
    assert check_urdf(path) == UrdfReport(path, "r", 0, (), ("yourdfpy cannot load robot.urdf: KeyError: 'name'",))
    nameless = _write(tmp_path, "<robot><link/></robot>", "nameless.urdf")
    assert check_urdf(nameless).robot_name == ""
    bad_number = _urdf(_joint("j1", "a", "b", "revolute", _limit("x", "1")) + _joint("j2", "b", "c"))
    assert check_urdf(_write(tmp_path, bad_number)).problems == (
        "yourdfpy cannot load robot.urdf: ValueError: could not convert string to float: 'x'",)
