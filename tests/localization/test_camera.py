"""The pinhole camera of equation 7: hand-computed pixels, round trips, and every degenerate case."""

from __future__ import annotations

import numpy as np
import pytest

from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.localization import Camera, bbox_center, intrinsic_matrix, look_at_rotation

# A camera 10 m above the world origin looking straight down, image x along world +x and image y
# along world -y: camera-to-world columns x_cam = (1, 0, 0), y_cam = (0, -1, 0), z_cam = (0, 0, -1).
DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
K_HAND = intrinsic_matrix(800.0, 600.0, 320.0, 240.0)


def down_camera(**kwargs: object) -> Camera:
    return Camera.from_pose(K_HAND, [0.0, 0.0, 10.0], rotation=DOWN, **kwargs)  # type: ignore[arg-type]


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def random_camera(rng: np.random.Generator) -> Camera:
    K = intrinsic_matrix(*rng.uniform(300, 1500, 2), *rng.uniform(200, 800, 2), rng.uniform(-5, 5))
    return Camera(K, random_rotation(rng), rng.uniform(-30, 30, 3))


def test_hand_computed_down_looking_camera() -> None:
    # By hand: R = DOWN^T = DOWN, t = -R (0, 0, 10) = (0, 0, 10). The point (2, 3, 0) has camera
    # coordinates R p + t = (2, -3, 0) + (0, 0, 10) = (2, -3, 10), so s = 10 and
    # u = 800 * 2 / 10 + 320 = 480, v = 600 * (-3) / 10 + 240 = 60.
    cam = down_camera()
    np.testing.assert_allclose(cam.t, [0.0, 0.0, 10.0], atol=1e-15)
    np.testing.assert_allclose(cam.project([2.0, 3.0, 0.0]), [480.0, 60.0], atol=1e-12)
    np.testing.assert_allclose(cam.back_project([480.0, 60.0], 0.0), [2.0, 3.0, 0.0], atol=1e-12)
    # Pixel (480, 60): camera ray (0.2, -0.3, 1), world ray (0.2, 0.3, -1); the plane z = 4 lies
    # 6 m below the camera, so s = 6 and the point is (1.2, 1.8, 4).
    np.testing.assert_allclose(cam.back_project([480.0, 60.0], 4.0), [1.2, 1.8, 4.0], atol=1e-12)
    # Depth 6 along the optical axis gives the same point; range 6 * |(0.2, 0.3, -1)| as well.
    np.testing.assert_allclose(cam.back_project_depth([480.0, 60.0], 6.0), [1.2, 1.8, 4.0], atol=1e-12)
    np.testing.assert_allclose(cam.back_project_depth([480.0, 60.0], 6.0 * np.sqrt(1.13), kind="range"),
                               [1.2, 1.8, 4.0], atol=1e-12)


def test_hand_computed_skew() -> None:
    # With skew 50: u = (800 * 2 + 50 * (-3)) / 10 + 320 = 145 + 320 = 465; v is unchanged (60).
    cam = Camera.from_pose(intrinsic_matrix(800.0, 600.0, 320.0, 240.0, 50.0), [0, 0, 10], rotation=DOWN)
    np.testing.assert_allclose(cam.project([2.0, 3.0, 0.0]), [465.0, 60.0], atol=1e-12)
    np.testing.assert_allclose(cam.back_project([465.0, 60.0], 0.0), [2.0, 3.0, 0.0], atol=1e-12)


def test_hand_computed_look_at() -> None:
    # A camera at (-10, 0, 0) looking at the origin with up = z: z_cam = (1, 0, 0),
    # x_cam = z_cam x up = (0, -1, 0), y_cam = z_cam x x_cam = (0, 0, -1). The point (0, -1, 2) is
    # (10, -1, 2) from the camera: x = 1, y = -2, depth 10, so u = 80 + 320 = 400, v = -120 + 240 = 120.
    cam = Camera.from_pose(K_HAND, [-10.0, 0.0, 0.0], look_at=[0.0, 0.0, 0.0])
    np.testing.assert_allclose(look_at_rotation([-10, 0, 0], [0, 0, 0]), [[0, 0, 1], [-1, 0, 0], [0, -1, 0]],
                               atol=1e-15)
    np.testing.assert_allclose(cam.project([0.0, -1.0, 2.0]), [400.0, 120.0], atol=1e-12)
    np.testing.assert_allclose(cam.position, [-10.0, 0.0, 0.0], atol=1e-15)


def test_project_matches_the_3x4_matrix_of_equation_7(rng: np.random.Generator) -> None:
    for _ in range(20):
        cam = random_camera(rng)
        pts_cam = np.column_stack([rng.uniform(-5, 5, (30, 2)), rng.uniform(1, 60, 30)])
        pts = (pts_cam - cam.t) @ cam.R  # x_world = R^T (x_cam - t)
        P = cam.K @ np.hstack([cam.R, cam.t[:, None]])  # written out here, not taken from the code
        homog = np.hstack([pts, np.ones((30, 1))]) @ P.T
        np.testing.assert_allclose(cam.project(pts), homog[:, :2] / homog[:, 2:], rtol=0, atol=1e-9)
        np.testing.assert_allclose(homog[:, 2], pts_cam[:, 2], rtol=1e-12)  # s is the depth


def test_round_trip_random_points_and_cameras(rng: np.random.Generator) -> None:
    worst = 0.0
    for _ in range(200):
        cam = random_camera(rng)
        pts_cam = np.column_stack([rng.uniform(-10, 10, (50, 2)), rng.uniform(1, 60, 50)])
        pts = (pts_cam - cam.t) @ cam.R
        # Keep rays that meet the plane z = const at a reasonable angle (not grazing).
        rays = cam.ray_directions(cam.project(pts))
        keep = np.abs(rays[:, 2]) > 0.1 * np.linalg.norm(rays, axis=1)
        uv = cam.project(pts[keep])
        back = cam.back_project(uv, pts[keep, 2])
        worst = max(worst, float(np.abs(back - pts[keep]).max()))
        np.testing.assert_allclose(cam.back_project_depth(uv, pts_cam[keep, 2]), pts[keep], rtol=0, atol=1e-9)
        np.testing.assert_allclose(cam.project(back), uv, rtol=0, atol=1e-9)
    assert worst < 1e-9


def test_batched_shapes() -> None:
    cam = down_camera()
    pts = np.zeros((4, 5, 3))
    pts[..., 0] = np.arange(5.0)
    assert cam.project(pts).shape == (4, 5, 2)
    uv = cam.project(pts)
    assert cam.back_project(uv, 0.0).shape == (4, 5, 3)
    assert cam.back_project(uv, np.zeros((4, 5))).shape == (4, 5, 3)
    np.testing.assert_allclose(cam.back_project(uv, 0.0), pts, atol=1e-12)


def test_bbox_center() -> None:
    np.testing.assert_allclose(bbox_center(100, 50, 300, 150), [200.0, 100.0])
    np.testing.assert_allclose(bbox_center([0, 10], [0, 20], [2, 30], [4, 40]), [[1, 2], [20, 30]])
    with pytest.raises(InvalidInputError, match="x1 <= x2 and y1 <= y2"):
        bbox_center(300, 50, 100, 150)
    with pytest.raises(InvalidInputError, match="non-finite"):
        bbox_center(0, 0, float("nan"), 1)


def test_point_behind_the_camera() -> None:
    with pytest.raises(InvalidInputError, match=r"point \[0.0, 0.0, 20.0\] is behind the camera \(depth -10 m"):
        down_camera().project([[0.0, 0.0, 0.0], [0.0, 0.0, 20.0]])
    with pytest.raises(InvalidInputError, match="behind the camera"):
        down_camera().project([5.0, 0.0, 10.0])  # on the camera's plane: depth 0


def test_ray_parallel_to_the_plane() -> None:
    # The horizontal camera of test_hand_computed_look_at: the image row v = cy holds horizontal rays.
    cam = Camera.from_pose(K_HAND, [-10.0, 0.0, 0.0], look_at=[0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"ray of pixel \[100.0, 240.0\] is parallel to the plane z = 0 m"):
        cam.back_project([100.0, 240.0], 0.0)


def test_intersection_behind_the_camera() -> None:
    with pytest.raises(InvalidInputError, match=r"meets the plane z = 12 m behind the camera \(camera at z = 10 m\)"):
        down_camera().back_project([480.0, 60.0], 12.0)
    with pytest.raises(InvalidInputError, match="depth must be positive"):
        down_camera().back_project_depth([480.0, 60.0], -1.0)


def test_pixel_outside_the_image() -> None:
    cam = down_camera(image_size=(640, 480))
    assert cam.in_image([[0, 0], [640, 480], [641, 0]]).tolist() == [True, True, False]
    with pytest.raises(InvalidInputError, match=r"pixel \[700.0, 10.0\] is outside the 640x480 image"):
        cam.back_project([[10.0, 10.0], [700.0, 10.0]], 0.0)
    with pytest.raises(InvalidInputError, match="outside the 640x480 image"):
        cam.back_project_depth([-1.0, 10.0], 3.0)


def test_invalid_construction() -> None:
    with pytest.raises(InvalidInputError, match="camera R is not a rotation matrix"):
        Camera(K_HAND, np.diag([1.0, 1.0, -1.0]), [0, 0, 0])
    with pytest.raises(InvalidInputError, match="focal lengths fx and fy must be positive"):
        intrinsic_matrix(-800, 600, 320, 240)
    with pytest.raises(InvalidInputError, match=r"K must be \[\[fx, skew, cx\]"):
        Camera(np.ones((3, 3)), np.eye(3), [0, 0, 0])
    with pytest.raises(InvalidInputError, match="exactly one of rotation"):
        Camera.from_pose(K_HAND, [0, 0, 10])
    with pytest.raises(InvalidInputError, match="parallel to up"):
        Camera.from_pose(K_HAND, [0, 0, 10], look_at=[0, 0, 0])
    with pytest.raises(InvalidInputError, match="image_size must be"):
        Camera(K_HAND, np.eye(3), [0, 0, 0], image_size=(640, 0))
    # Looking straight down works with another up vector; world +y then shows at the image top.
    cam = Camera.from_pose(K_HAND, [0, 0, 10], look_at=[0, 0, 0], up=[0, 1, 0])
    np.testing.assert_allclose(cam.R, DOWN.T, atol=1e-15)


CAMERA_TOML = """
[camera]
fx = 800.0
fy = 600.0
cx = 320.0
cy = 240.0
width = 640
height = 480
{pose}
"""


def test_from_file(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "cam.toml"
    path.write_text(CAMERA_TOML.format(pose="R = [[1, 0, 0], [0, -1, 0], [0, 0, -1]]\nt = [0, 0, 10]"))
    cam = Camera.from_file(path)
    np.testing.assert_allclose(cam.project([2.0, 3.0, 0.0]), [480.0, 60.0], atol=1e-12)
    assert cam.image_size == (640, 480)
    path.write_text(CAMERA_TOML.format(pose="position = [-10, 0, 0]\nlook_at = [0, 0, 0]"))
    np.testing.assert_allclose(Camera.from_file(path).project([0.0, -1.0, 2.0]), [400.0, 120.0], atol=1e-12)


@pytest.mark.parametrize(("pose", "message"), [
    ("R = [[1, 0, 0], [0, 1, 0], [0, 0, 2]]\nt = [0, 0, 10]", "camera R is not a rotation matrix"),
    ("R = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]\nt = [0, 0, 10]", r"not a rotation matrix .*det = -1"),
    ("position = [0, 0, 10]\nrotation = [[2, 0, 0], [0, 1, 0], [0, 0, 1]]", "rotation .* is not a rotation matrix"),
    ("R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "give R and t together"),
    ("", "missing the pose"),
    ("position = [0, 0]\nlook_at = [1, 0, 0]", "camera position has 2 values"),
])
def test_from_file_errors(tmp_path, pose: str, message: str) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "cam.toml"
    path.write_text(CAMERA_TOML.format(pose=pose))
    with pytest.raises(ModelFileError, match=message) as info:
        Camera.from_file(path)
    assert str(path) in str(info.value)


def test_from_file_missing_and_malformed(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ModelFileError, match="camera file not found"):
        Camera.from_file(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[camera\nfx = 1")
    with pytest.raises(ModelFileError, match="is not valid TOML"):
        Camera.from_file(bad)
    bad.write_text("fx = 1.0")
    with pytest.raises(ModelFileError, match=r"missing table \[camera\]"):
        Camera.from_file(bad)
    bad.write_text(CAMERA_TOML.replace("fy = 600.0", "fy = -1.0").format(pose="position = [0, 0, 1]"))
    with pytest.raises(ModelFileError, match="focal lengths"):
        Camera.from_file(bad)
