"""Bad input to the localization layer: one InvalidInputError (arguments) or ModelFileError (files), no crash."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.localization import (
    BasePose,
    Camera,
    PickupZone,
    SetupPosition,
    Site,
    bbox_center,
    intrinsic_matrix,
    plan_pick,
)
from robocrane.localization.files import camera_from_dict, read_camera, read_site, site_from_dict

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "site.toml"
K = intrinsic_matrix(900.0, 900.0, 640.0, 360.0)
I3 = np.eye(3)
BOX = (600.0, 300.0, 700.0, 420.0)
# Straight down from 10 m above the origin: x_cam = world x, y_cam = world -y, z_cam = world -z.
DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
K_HAND = intrinsic_matrix(800.0, 600.0, 320.0, 240.0)

SITE = """
name = "t"
[[setups]]
id = 3
base = { x = 10.0, y = -2.0, heading_deg = 90.0 }
zone = { x_min = 0.0, x_max = 4.0, y_min = -3.0, y_max = 1.0, z = 0.5 }
[setups.camera]
fx = 800.0
fy = 800.0
cx = 320.0
cy = 240.0
POSE
"""
CAMERA = "[camera]\nfx = 800.0\nfy = 800.0\ncx = 320.0\ncy = 240.0\nPOSE\n"
LOOK = "position = [2.0, -8.0, 9.0]\nlook_at = [2.0, -1.0, 0.5]"


@pytest.fixture(scope="module")
def site() -> Site:
    return Site.from_file(EXAMPLE)


@pytest.fixture(scope="module")
def cam() -> Camera:
    return Camera.from_pose(K, [-7.5, -30.5, 10.0], look_at=[-6.0, -23.5, 0.0], image_size=(1280, 720))


# -- 1. malformed rotations in files and in code ---------------------------------------------------
@pytest.mark.parametrize(("pose", "key"), [
    ('R = [["a","b","c"],["d","e","f"],["g","h","i"]]\nt = [0.0, 0.0, 0.0]', "camera R"),
    ('R = [["1","0","0"],["0","1","0"],["0","0","1"]]\nt = [0.0, 0.0, 0.0]', "camera R"),
    ("R = [[1.0, 0.0], [0.0]]\nt = [0.0, 0.0, 0.0]", "camera R"),
    ("R = 5\nt = [0.0, 0.0, 0.0]", "camera R"),
    ('position = [0.0, 0.0, 10.0]\nrotation = "down"', "camera rotation"),
    ('position = [0.0, 0.0, 10.0]\nrotation = [["a","b","c"],["d","e","f"],["g","h","i"]]', "camera rotation"),
    ('K = [["800","0","320"],["0","800","240"],["0","0","1"]]\n' + LOOK, "K must be"),
    ("K = [[800, 0], [0]]\n" + LOOK, "K must be"),
])
def test_malformed_camera_matrix_in_a_file(tmp_path: Path, pose: str, key: str) -> None:
    site_path, camera_path = tmp_path / "site.toml", tmp_path / "camera.toml"
    site_path.write_text(SITE.replace("POSE", pose))
    camera_path.write_text(CAMERA.replace("POSE", pose))
    for path, load in ((site_path, Site.from_file), (camera_path, Camera.from_file)):
        with pytest.raises(ModelFileError, match=key) as info:
            load(path)
        assert str(path) in str(info.value)


@pytest.mark.parametrize(("call", "message"), [
    (lambda: Camera(K, "abc", [0, 0, 0]), "camera R must be a 3x3 rotation matrix of numbers, got text"),
    (lambda: Camera(K, [[1, 0, 0], [0, 1]], [0, 0, 0]), "camera R must be a 3x3 rotation matrix of numbers"),
    (lambda: Camera(K, [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "1"]], [0, 0, 0]), "camera R .* got text"),
    (lambda: Camera.from_pose(K, [0, 0, 10], rotation="x"), r"camera rotation \(camera-to-world\) must be"),
    (lambda: Camera(K + 1j, I3, [0, 0, 0]), "K must be a 3x3 intrinsic matrix of real numbers"),
    (lambda: Camera([["900", "0", "640"], ["0", "900", "360"], ["0", "0", "1"]], I3, [0, 0, 0]), "K .* got text"),
    (lambda: Camera(K, I3, [0, 0, 0], image_size=1280), r"image_size must be \(width, height\)"),  # type: ignore
    (lambda: Camera(K, I3, [0, 0, 0], image_size=np.array([[1280, 720]])), "image_size must be"),  # type: ignore
    (lambda: intrinsic_matrix(True, 900, 640, 360), "not booleans"),
])
def test_malformed_camera_arguments(call: Any, message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        call()


def test_valid_image_size_forms_still_accepted() -> None:
    for size in [(1280, 720), [1280, 720], np.array([1280, 720]), (np.int64(1280), np.int64(720))]:
        assert Camera(K, I3, [0, 0, 0], image_size=size).image_size == (1280, 720)  # type: ignore[arg-type]


# -- 2. wrong object types ---------------------------------------------------------------------------
def test_site_refuses_what_is_not_a_list_of_setups(site: Site) -> None:
    with pytest.raises(InvalidInputError, match="setups must be a list of SetupPosition, got None"):
        Site(None)
    with pytest.raises(InvalidInputError, match="setups must be a list of SetupPosition, got 1 at index 0"):
        Site([1, 2])
    with pytest.raises(InvalidInputError, match=r"crane must be a robocrane.Crane or None, got 'copma510' .*\(\)"):
        Site(site.setups, crane="copma510")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="site name must be a string"):
        Site(site.setups, name=5)  # type: ignore[arg-type]


def test_site_methods_refuse_bad_arguments(site: Site) -> None:
    with pytest.raises(InvalidInputError, match="crane must be a robocrane.Crane or None, got 'x'"):
        site.reachable_setups([0.0, 0.0, 0.0], crane="x")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="setup_id must be a setup number, got True"):
        site.setup(True)


def test_setup_position_checks_its_parts(site: Site) -> None:
    good = site.setup(1)
    for kwargs, message in [({"base": None}, "SetupPosition.base must be BasePose"),
                            ({"zone": None}, "SetupPosition.zone must be PickupZone"),
                            ({"camera": None}, "SetupPosition.camera must be a Camera"),
                            ({"base": 5}, "SetupPosition.base must be BasePose"),
                            ({"id": "x"}, "SetupPosition.id must be a whole number"),
                            ({"name": 3}, "SetupPosition.name must be a string")]:
        parts = {"id": 1, "base": good.base, "zone": good.zone, "camera": good.camera, "name": ""} | kwargs
        with pytest.raises(InvalidInputError, match=message):
            SetupPosition(**parts)
    rebuilt = SetupPosition(np.int64(2), BasePose(0.0, 0.0, 0.0), PickupZone(0.0, 1.0, 0.0, 1.0), good.camera)
    assert rebuilt.id == 2


def test_plan_pick_refuses_what_is_not_a_site_or_a_crane(site: Site) -> None:
    with pytest.raises(InvalidInputError, match=r"site must be a robocrane Site, got None$"):
        plan_pick(None, 1, BOX, 2.6)  # type: ignore[arg-type]
    for path in (str(EXAMPLE), EXAMPLE):
        with pytest.raises(InvalidInputError, match=r"pass Site.from_file\(path\)"):
            plan_pick(path, 1, BOX, 2.6)  # type: ignore[arg-type]
    crane_before = site.crane
    with pytest.raises(InvalidInputError, match="crane must be a robocrane.Crane or None, got 'x'"):
        plan_pick(site, 1, BOX, 2.6, crane="x")  # type: ignore[arg-type]
    assert site.crane is crane_before


def test_numbers_not_text_or_booleans(cam: Camera, site: Site) -> None:
    for z in ("0", True, np.array([True])):
        with pytest.raises(InvalidInputError, match="z_world must be a number of metres"):
            cam.back_project([640.0, 360.0], z)
    with pytest.raises(InvalidInputError, match="depth must be a number of metres"):
        cam.back_project_depth([640.0, 360.0], "5")
    with pytest.raises(InvalidInputError, match="z_world must be a number of metres"):
        plan_pick(site, 1, BOX, "2.6")  # type: ignore[arg-type]
    for corners in (("1", "2", "3", "4"), (False, False, True, True)):
        with pytest.raises(InvalidInputError, match="bounding box corners must be numbers of pixels"):
            bbox_center(*corners)
    with pytest.raises(InvalidInputError, match="bounding box corners must be numbers"):
        bbox_center([1, 2], [1, 2, 3], 5, 5)


def test_numpy_scalars_are_numbers(site: Site) -> None:
    plain = plan_pick(site, 1, BOX, 2.6, clearance=1.0)
    numpy_ = plan_pick(site, 1, BOX, 2.6, clearance=np.float32(1.0))
    np.testing.assert_array_equal(numpy_.approach_site, plain.approach_site)


# -- 3. paths that are not paths ---------------------------------------------------------------------
@pytest.mark.parametrize("bad", [None, 123, str(EXAMPLE).encode(), [str(EXAMPLE)]])
def test_path_arguments_must_be_paths(bad: Any) -> None:
    for load, what in ((Site.from_file, "site file path"), (read_site, "site file path"),
                       (Camera.from_file, "camera file path"), (read_camera, "camera file path")):
        with pytest.raises(InvalidInputError, match=f"{what} must be a str or path-like object"):
            load(bad)


def test_parsed_tables_must_be_dicts() -> None:
    with pytest.raises(InvalidInputError, match="data must be a dict"):
        site_from_dict([])  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="data must be a dict"):
        camera_from_dict("fx = 1")  # type: ignore[arg-type]


# -- 4. overflowing and underflowing view directions -------------------------------------------------
def test_overflowing_view_direction_says_so() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow RuntimeWarning either
        with pytest.raises(InvalidInputError, match="the view direction look_at - position overflows"):
            Camera.from_pose(K, [1e308, 0.0, 0.0], look_at=[-1e308, 0.0, 0.0])


def test_tiny_view_direction_is_a_direction() -> None:
    # By hand: z_cam = +x; x_cam = z_cam x up = (1,0,0) x (0,0,1) = (0,-1,0); y_cam = z_cam x x_cam = (0,0,-1).
    # R (world-to-camera) has these as rows. |forward| = 1e-320 underflows when squared.
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no underflow or overflow RuntimeWarning
        cam = Camera.from_pose(K, [0.0, 0.0, 0.0], look_at=[1e-320, 0.0, 0.0])
        huge_up = Camera.from_pose(K, [0.0, 0.0, 0.0], look_at=[1.0, 0.0, 0.0], up=[0.0, 0.0, 1e300])
    np.testing.assert_array_equal(cam.R, [[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    np.testing.assert_array_equal(huge_up.R, cam.R)


# -- 5. a plane through the camera centre -------------------------------------------------------------
def test_plane_through_the_camera_centre_has_no_image_point() -> None:
    down = Camera.from_pose(K_HAND, [0.0, 0.0, 10.0], rotation=DOWN)
    with pytest.raises(InvalidInputError, match=r"plane z = 10 m passes through the camera centre"):
        down.back_project([480.0, 60.0], 10.0)
    with pytest.raises(InvalidInputError, match="passes through the camera centre"):
        down.back_project([[480.0, 60.0], [320.0, 240.0]], [0.0, 10.0])
    # Horizontal camera at z = 0: the row v = cy lies in the plane z = 0, the other rows cross it at the camera.
    horizontal = Camera.from_pose(K_HAND, [-10.0, 0.0, 0.0], look_at=[0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"parallel to the plane z = 0 m; lies in it"):
        horizontal.back_project([100.0, 240.0], 0.0)
    with pytest.raises(InvalidInputError, match="passes through the camera centre"):
        horizontal.back_project([100.0, 100.0], 0.0)


def test_plane_just_below_the_camera_is_still_met() -> None:
    # By hand: pixel (480, 60) of the down camera has camera ray (0.2, -0.3, 1), world ray (0.2, 0.3, -1);
    # the plane z = 10 - h is met at depth h: (0.2 h, 0.3 h, 10 - h).
    down = Camera.from_pose(K_HAND, [0.0, 0.0, 10.0], rotation=DOWN)
    h = 1e-6
    np.testing.assert_allclose(down.back_project([480.0, 60.0], 10.0 - h), [0.2 * h, 0.3 * h, 10.0 - h],
                               rtol=0, atol=1e-15)

