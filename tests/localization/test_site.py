"""Site files: setup positions with base poses, pick-up zones and cameras."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.localization import PickupZone, Site

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "site.toml"

SITE = """
name = "t"
[[setups]]
id = 3
base = {{ x = 10.0, y = -2.0, heading_deg = 90.0 }}
zone = {{ x_min = 0.0, x_max = 4.0, y_min = -3.0, y_max = 1.0, z = 0.5 }}
[setups.camera]
fx = 800.0
fy = 800.0
cx = 320.0
cy = 240.0
position = [2.0, -8.0, 9.0]
look_at = [2.0, -1.0, 0.5]
{extra}
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "site.toml"
    path.write_text(text)
    return path


def test_example_site_has_eight_setups_whose_cameras_see_their_zones() -> None:
    site = Site.from_file(EXAMPLE)
    assert site.ids == (1, 2, 3, 4, 5, 6, 7, 8)
    assert site.crane.name == "copma510"
    for setup in site.setups:
        corners = setup.zone.corners()
        uv = setup.camera.project(np.concatenate([corners, corners + [0, 0, 2.6]]))
        assert setup.camera.in_image(uv).all(), setup.id
        # The zone centre is 6-13 m behind the crane (negative crane x), as the file's comment says.
        centre = setup.crane_from_site(setup.zone.center)
        assert -13.0 < centre[0] < -6.0 and abs(centre[1]) < 1e-9


def test_setup_frames_round_trip(tmp_path: Path, rng: np.random.Generator) -> None:
    setup = Site.from_file(write(tmp_path, SITE.format(extra=""))).setup(3)
    assert setup.base.heading == pytest.approx(math.pi / 2)
    pts = rng.uniform(-30, 30, (100, 3))
    np.testing.assert_allclose(setup.site_from_crane(setup.crane_from_site(pts)), pts, atol=1e-12)
    # Heading 90 deg at (10, -2): site (10, 3, 1) is 5 m along the crane's x axis.
    np.testing.assert_allclose(setup.crane_from_site([10.0, 3.0, 1.0]), [5.0, 0.0, 1.0], atol=1e-12)


def test_zone_contains_and_validation() -> None:
    zone = PickupZone(0.0, 4.0, -3.0, 1.0, 0.5)
    assert zone.contains([[1.0, 0.0, 9.0], [5.0, 0.0, 0.0], [4.0, 1.0, 0.0]]).tolist() == [True, False, True]
    np.testing.assert_allclose(zone.center, [2.0, -1.0, 0.5])
    with pytest.raises(InvalidInputError, match="x_min < x_max"):
        PickupZone(4.0, 0.0, 0.0, 1.0)


def test_unknown_setup_lists_the_ids(tmp_path: Path) -> None:
    site = Site.from_file(write(tmp_path, SITE.format(extra="")))
    with pytest.raises(InvalidInputError, match="site 't' has no setup position 9; its setups are 3"):
        site.setup(9)


@pytest.mark.parametrize(("text", "message"), [
    ("name = 'x'", r"missing \[\[setups\]\] entries"),
    (SITE.format(extra="").replace("id = 3", "id = 'a'"), "id must be a whole number"),
    (SITE.format(extra="").replace("x = 10.0, ", ""), r"setup #1 \(id 3\) base: missing key 'x'"),
    (SITE.format(extra="").replace("heading_deg = 90.0", "heading_deg = nan"), "heading_deg must be a finite"),
    (SITE.format(extra="").replace("x_max = 4.0", "x_max = -1.0"), r"setup #1 \(id 3\): PickupZone needs x_min"),
    (SITE.format(extra="").replace("zone = ", "zonx = "), r"missing table \[zone\]"),
    (SITE.format(extra="").replace("heading_deg = 90.0", "heading_deg = 90.0, headng = 1.0"),
     r"setup #1 \(id 3\) base: unknown key\(s\) headng; the keys are x, y, heading_deg"),
    ("crain = 'copma510'\n" + SITE.format(extra=""), r"unknown key\(s\) crain; the keys are name, crane, setups"),
    (SITE.format(extra="").replace("look_at = [2.0, -1.0, 0.5]", "look_at = [2.0, -1.0, 0.5]\nlookat = [0, 0, 0]"),
     r"setup #1 \(id 3\) camera: unknown key\(s\) lookat"),
    (SITE.format(extra="").replace("look_at = [2.0, -1.0, 0.5]", "rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 3]]"),
     r"setup #1 \(id 3\) camera: camera rotation .* is not a rotation matrix"),
    ("crane = 'nope'\n" + SITE.format(extra=""), "crane 'nope' is neither a built-in crane nor a file"),
    (SITE.format(extra="") + SITE.format(extra="").replace("name = \"t\"", ""),
     r"setup ids must be unique, got \[3, 3\]"),
])
def test_site_file_errors(tmp_path: Path, text: str, message: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ModelFileError, match=message) as info:
        Site.from_file(path)
    assert str(path) in str(info.value)


def test_site_file_missing_or_not_toml(tmp_path: Path) -> None:
    with pytest.raises(ModelFileError, match="site file not found"):
        Site.from_file(tmp_path / "missing.toml")
    with pytest.raises(ModelFileError, match="is not valid TOML"):
        Site.from_file(write(tmp_path, "[[setups]\n"))


def test_crane_reference_relative_to_the_site_file(tmp_path: Path) -> None:
    from robocrane.kinematics.crane_file import builtin_path

    text = builtin_path("copma510").read_text().replace('name = "copma510"', 'name = "mine"')
    (tmp_path / "cranes").mkdir()
    (tmp_path / "cranes" / "mine.toml").write_text(text)
    site = Site.from_file(write(tmp_path, "crane = 'cranes/mine.toml'\n" + SITE.format(extra="")))
    assert site.crane.name == "mine"


def test_container_mass() -> None:
    assert Site.from_file(EXAMPLE).container_mass == 2700.0  # the env sites' module (docs/paper-notes.md)


def test_container_mass_is_optional_and_checked(tmp_path: Path) -> None:
    assert Site.from_file(write(tmp_path, SITE.format(extra=""))).container_mass is None
    for value, shown in (("-1.0", "-1.0"), ("nan", "nan"), ("inf", "inf"), ("'heavy'", "'heavy'"), ("true", "True")):
        path = write(tmp_path, SITE.format(extra="[container]\nmass_kg = " + value))
        with pytest.raises(ModelFileError) as info:
            Site.from_file(path)
        assert str(info.value) == (f"{path} [container]: mass_kg must be a finite non-negative number of "
                                   f"kilograms, got {shown}")
    path = write(tmp_path, SITE.format(extra="[container]\nmass = 1.0"))
    with pytest.raises(ModelFileError, match=r"\[container\]: unknown key\(s\) mass; the keys are mass_kg"):
        Site.from_file(path)
    with pytest.raises(InvalidInputError, match="container_mass must be None or a finite non-negative number"):
        Site(Site.from_file(EXAMPLE).setups, container_mass=-3.0)
