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
     "unknown key(s) outerboom; the keys are name, description, representative, lengths, joints, outer_boom, "
     "load_chart"),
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


# -- motion limits and load chart ---------------------------------------------------------------
def test_builtin_motion_limits_in_si_units(crane: robocrane.Crane) -> None:
    # The file's deg/s and deg/s^2 (slew 12 deg/s = 2 rpm) and m/s, m/s^2, by hand.
    np.testing.assert_allclose(crane.velocity_limits, [12 * DEG, 6 * DEG, 10 * DEG, 0.25, 0.25, 0.25, 0.25],
                               rtol=1e-15)
    np.testing.assert_allclose(crane.acceleration_limits, [6 * DEG, 6 * DEG, 10 * DEG, 0.25, 0.25, 0.25, 0.25],
                               rtol=1e-15)
    assert crane.velocity_limits[0] * 60 / (2 * math.pi) == pytest.approx(2.0)  # rpm
    assert crane.spec.defaulted == ()
    for arr in (crane.velocity_limits, crane.acceleration_limits, crane.load_chart.radii,
                crane.load_chart.capacities):
        assert arr.dtype == np.float64 and not arr.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        crane.velocity_limits[0] = 1.0


def test_builtin_load_chart(crane: robocrane.Crane) -> None:
    chart = crane.load_chart
    assert chart.radii.tolist() == [4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 19.2]
    assert chart.capacities.tolist() == [12500.0, 8300.0, 6100.0, 4750.0, 3850.0, 3200.0, 2700.0, 2300.0, 2100.0]
    moments = chart.radii * chart.capacities / 1000.0  # [t m]
    assert moments.max() == pytest.approx(50.0) and moments.min() > 40.0
    # the last radius is the crane's horizontal reach: l3 + the largest extension
    assert chart.radii[-1] == pytest.approx(crane.l3 + crane.extension_range[1])


def test_a_crane_file_without_motion_entries_takes_the_copma510_values(crane: robocrane.Crane) -> None:
    other = robocrane.Crane.from_file(Path(__file__).parent / "data" / "telescopes_offset.toml")
    assert other.spec.defaulted == ("velocity", "acceleration", "load_chart")
    np.testing.assert_array_equal(other.velocity_limits, crane.velocity_limits)
    np.testing.assert_array_equal(other.acceleration_limits, crane.acceleration_limits)
    np.testing.assert_array_equal(other.load_chart.capacities, crane.load_chart.capacities)


def test_edited_motion_entries(tmp_path: Path, text: str) -> None:
    edited = text.replace("velocity = 12.0", "velocity = 18.0").replace(
        "velocity = 0.25      # [m/s]", "velocity = 0.4").replace(
        "radius_m =    [4.0,", "radius_m =    [3.0,")
    other = robocrane.Crane.from_file(_write(tmp_path, edited))
    assert other.velocity_limits[0] == pytest.approx(18 * DEG) and other.velocity_limits[3] == 0.4
    assert other.load_chart.radii[0] == 3.0 and other.spec.defaulted == ()
    # one joint without a velocity: that joint takes the COPMA 510's, the entry is named defaulted
    partial = robocrane.Crane.from_file(_write(tmp_path, text.replace("velocity = 10.0\n", ""), "partial.toml"))
    assert partial.velocity_limits[2] == pytest.approx(10 * DEG) and partial.spec.defaulted == ("velocity",)


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("velocity = 12.0", "velocity = 0.0", "joint 1 (slew): velocity must be a positive number of deg/s, got 0.0"),
    ("velocity = 12.0", "velocity = -12.0", "joint 1 (slew): velocity must be a positive number of deg/s"),
    ("velocity = 12.0", "velocity = inf", "joint 1 (slew): velocity must be a finite number, got inf"),
    ("velocity = 12.0", "velocity = nan", "joint 1 (slew): velocity must be a finite number, got nan"),
    ("acceleration = 6.0", "acceleration = 0", "joint 1 (slew): acceleration must be a positive number of deg/s^2"),
    ("velocity = 0.25      # [m/s]", "velocity = -0.1",
     "joint 4 (tele1): velocity must be a positive number of m/s, got -0.1"),
    ("acceleration = 0.25  # [m/s^2]", "acceleration = 0.0",
     "joint 4 (tele1): acceleration must be a positive number of m/s^2, got 0.0"),
    ("acceleration = 0.25  # [m/s^2]", 'acceleration = "fast"',
     "joint 4 (tele1): acceleration must be a finite number"),
    ("radius_m =    [4.0,     6.0,", "radius_m =    [6.0,     6.0,",
     "[load_chart]: radius_m must increase strictly, got 6 m then 6 m (indices 0 and 1)"),
    ("radius_m =    [4.0,     6.0,", "radius_m =    [7.0,     6.0,",
     "[load_chart]: radius_m must increase strictly, got 7 m then 6 m (indices 0 and 1)"),
    ("capacity_kg = [12500.0, 8300.0,", "capacity_kg = [8000.0, 8300.0,",
     "[load_chart]: capacity_kg must not rise with the radius, got 8000 kg at 4 m then 8300 kg at 6 m"),
    ("capacity_kg = [12500.0, 8300.0,", "capacity_kg = [-1.0, -2.0,",
     "[load_chart]: capacity_kg must hold finite non-negative numbers, got -1.0 at index 0"),
    ("capacity_kg = [12500.0, 8300.0,", "capacity_kg = [nan, 8300.0,",
     "[load_chart]: capacity_kg must hold finite numbers, got nan at index 0"),
    ("capacity_kg = [12500.0, 8300.0,", "capacity_kg = [8300.0,",
     "[load_chart]: radius_m and capacity_kg must be lists of the same length, got 9 radii and 8 capacities"),
    ("radius_m =    [4.0,", "radius_m =    [-4.0,",
     "[load_chart]: radius_m must hold finite non-negative numbers, got -4.0 at index 0"),
    ("radius_m =    [4.0,", "radius_m =    [true,", "[load_chart]: radius_m must hold finite numbers, got True"),
    ("radius_m =", "radii =", "[load_chart]: unknown key(s) radii; the keys are radius_m, capacity_kg"),
])
def test_malformed_motion_entries(tmp_path: Path, text: str, old: str, new: str, expected: str) -> None:
    assert old in text
    message = _error(tmp_path, text.replace(old, new, 1))
    assert message.startswith(str(tmp_path / "crane.toml")) and expected in message


def test_load_chart_not_a_table(tmp_path: Path, text: str) -> None:
    edited = "load_chart = 5\n" + text[:text.rindex("[load_chart]")]
    assert _error(tmp_path, edited).endswith("crane.toml: load_chart must be a table with radius_m and capacity_kg")


@pytest.mark.parametrize(("field", "value", "expected"), [
    ("velocity", [0.1] * 6 + [0.0], "crane 'copma510': velocity limits must be 7 positive finite numbers"),
    ("acceleration", [math.nan] * 7, "crane 'copma510': acceleration limits must be 7 positive finite numbers"),
    ("velocity", [0.1] * 6, "crane 'copma510': velocity limits must be 7 positive finite numbers"),
    ("load_chart", None, "crane 'copma510': load_chart must be a LoadChart, got None"),
])
def test_a_spec_with_bad_motion_entries_is_refused(crane: robocrane.Crane, field: str, value: object,
                                                   expected: str) -> None:
    import dataclasses

    with pytest.raises(robocrane.InvalidInputError) as err:
        robocrane.Crane(dataclasses.replace(crane.spec, **{field: value}))
    assert str(err.value).startswith(expected)
