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
    cycle = _edit(crane_urdf_text, '<parent link="world"/><child link="link0"/>',
                  '<parent link="link5"/><child link="link0"/>')
    assert check_urdf(_write(tmp_path, cycle)).problems == (
        "links not connected to the root 'world' (a cycle): boom_tip, link0, link1, link2, link3, link4, link5, "
        "link6, link7",)
    two_parents = _edit(crane_urdf_text, '<parent link="link3"/><child link="link4"/>',
                        '<parent link="link3"/><child link="link2"/>')
    problems = check_urdf(_write(tmp_path, two_parents)).problems
    assert problems[0] == "link 'link2' has two parent joints ('luff' and 'tele1')"
    assert "the links must form one tree with one root, found 2 roots: link4, world" in problems
