"""Crane.from_file: the shipped TOML, an edited copy, and every way a crane file can be wrong."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.errors import ModelFileError
from robocrane.kinematics.crane_file import builtin_path

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def text() -> str:
    return builtin_path("copma510").read_text()


def _write(tmp_path: Path, content: str, name: str = "crane.toml") -> Path:
    path = tmp_path / name
    path.write_text(content)
    return path


def test_builtin_values_in_si_units(crane: robocrane.Crane) -> None:
    assert crane.name == "copma510" and crane.spec.representative
    assert "representative" in crane.spec.description
    assert (crane.l1, crane.l3) == (3.0, 5.6)
    assert crane.joint_names == ("slew", "luff", "fold", "tele1", "tele2", "tele3", "tele4")
    np.testing.assert_allclose(crane.limits.lower, [-200 * DEG, -80 * DEG, -80 * DEG, 3.2, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(crane.limits.upper, [200 * DEG, 10 * DEG, 100 * DEG, 5.8, 2.6, 2.6, 2.6], atol=1e-15)
    np.testing.assert_allclose(crane.home, [0, -45 * DEG, 45 * DEG, 3.2, 0, 0, 0], atol=1e-15)
    assert crane.extension_range == pytest.approx((3.2, 13.6))
    assert repr(crane) == "Crane('copma510', l1=3.0 m, l3=5.6 m)"


def test_edited_copy_with_other_lengths(tmp_path: Path, text: str, crane: robocrane.Crane) -> None:
    edited = text.replace("l1 = 3.0", "l1 = 2.5").replace("l3 = 5.6", "l3 = 7.25").replace(
        'name = "copma510"', 'name = "my_crane"')
    other = robocrane.Crane.from_file(_write(tmp_path, edited))
    assert (other.name, other.l1, other.l3) == ("my_crane", 2.5, 7.25)
    q = crane.random_configurations(100, np.random.default_rng(4))
    # By equations 4-6: l1 shifts the height, l3 scales the inner-boom term.
    delta = other.position(q) - crane.position(q)
    radial = (7.25 - 5.6) * np.cos(q[:, 1])
    expected = np.stack([np.cos(q[:, 0]) * radial, np.sin(q[:, 0]) * radial,
                         -0.5 - (7.25 - 5.6) * np.sin(q[:, 1])], axis=1)
    np.testing.assert_allclose(delta, expected, atol=1e-12)
    np.testing.assert_allclose(other.fk(q), other.chain.fk(q), atol=1e-12)


def test_edited_limits_and_home(tmp_path: Path, text: str) -> None:
    edited = text.replace("lower = -80.0\nupper = 10.0\nhome = -45.0", "lower = -70.0\nupper = 5.0\nhome = -30.0")
    other = robocrane.Crane.from_file(_write(tmp_path, edited))
    assert other.limits.lower[1] == pytest.approx(-70 * DEG) and other.home[1] == pytest.approx(-30 * DEG)


def _error(tmp_path: Path, content: str) -> str:
    with pytest.raises(ModelFileError) as err:
        robocrane.Crane.from_file(_write(tmp_path, content))
    return str(err.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ModelFileError) as err:
        robocrane.Crane.from_file(tmp_path / "nope.toml")
    assert str(err.value) == f"crane file not found: {tmp_path / 'nope.toml'}"


def test_directory_instead_of_file(tmp_path: Path) -> None:
    with pytest.raises(ModelFileError, match="cannot read crane file"):
        robocrane.Crane.from_file(tmp_path)


def test_bad_toml(tmp_path: Path, text: str) -> None:
    assert "is not valid TOML" in _error(tmp_path, text + "\n[[joints]\n")
    assert "is not valid TOML" in _error(tmp_path, "l1 = = 3")


def test_binary_file(tmp_path: Path) -> None:
    path = tmp_path / "crane.toml"
    path.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(ModelFileError, match="cannot read crane file"):
        robocrane.Crane.from_file(path)


def test_wrong_joint_count(tmp_path: Path, text: str) -> None:
    last = text.rindex("[[joints]]")
    message = _error(tmp_path, text[:last])
    assert message.endswith("expected 7 [[joints]] entries (theta1, theta2, theta3, d4, d5, d6, d7 of Table 2), "
                            "found 6")


def test_wrong_kind(tmp_path: Path, text: str) -> None:
    edited = text.replace('name = "fold"       # theta3, knuckle between inner and outer boom\nkind = "revolute"',
                          'name = "fold"\nkind = "prismatic"')
    assert edited != text
    assert _error(tmp_path, edited).endswith("joint 3: kind must be 'revolute' (Table 2), got 'prismatic'")


def test_lower_above_upper(tmp_path: Path, text: str) -> None:
    edited = text.replace("lower = 3.2         # [m]\nupper = 5.8", "lower = 6.0\nupper = 5.8")
    assert edited != text
    assert _error(tmp_path, edited).endswith("joint 4 (tele1): lower limit 6.0 exceeds upper 5.8")


def test_home_outside_limits(tmp_path: Path, text: str) -> None:
    edited = text.replace("home = -45.0", "home = 20.0")
    assert _error(tmp_path, edited).endswith("joint 2 (luff): home 20.0 is outside [-80.0, 10.0]")


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("l3 = 5.6", 'l3 = "long"', "[lengths]: l3 must be a finite number, got 'long'"),
    ("l3 = 5.6", "l3 = -5.6", "l3 (inner boom) must be positive, got -5.6"),
    ("l1 = 3.0", "l1 = nan", "l1 must be a finite number, got nan"),
    ("l1 = 3.0", "", "[lengths]: missing key 'l1'"),
    ("[lengths]", "[sizes]", "missing [lengths] table with l1 and l3"),
    ('name = "tele3"', 'name = "tele2"', "joint names must be unique"),
    ('name = "slew"', "title = 'x'", "joint 1: missing name"),
    ("upper = 200.0", "upper = true", "joint 1: upper must be a finite number, got True"),
    ("lower = 0.0", "lower = -1.0", "telescope extensions d4..d7 must have non-negative lower limits"),
    # misspelt keys are refused, not ignored (a misspelt [outer_boom] would silently drop the window)
    ("[lengths]", "[outerboom]\nmin_angle_deg = 0.0\n\n[lengths]",
     "unknown key(s) outerboom; the keys are name, description, representative, lengths, joints, outer_boom"),
    ("upper = 200.0", "uper = 200.0\nupper = 200.0", "joint 1 (slew): unknown key(s) uper"),
    ("l3 = 5.6", "l3 = 5.6\nl2 = 1.0", "[lengths]: unknown key(s) l2; the keys are l1, l3"),
    ("representative = true", 'representative = "no"', "representative must be a boolean (true or false)"),
    ('name = "copma510"', "name = 5", "name must be a string, got 5"),
])
def test_malformed_entries(tmp_path: Path, text: str, old: str, new: str, expected: str) -> None:
    assert old in text
    assert expected in _error(tmp_path, text.replace(old, new, 1))


def test_messages_name_the_file(tmp_path: Path, text: str) -> None:
    message = _error(tmp_path, text.replace("home = -45.0", "home = 20.0"))
    assert re.match(re.escape(str(tmp_path / "crane.toml")), message)
