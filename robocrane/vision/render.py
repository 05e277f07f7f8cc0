"""Renders of a zone camera's view with pyrender (headless OpenGL through Mesa's EGL), with exact boxes.

:func:`render` draws a :class:`~robocrane.vision.scene.Scene` as the setup's camera sees it: the
containers (corrugated, coloured, rusty), the building, the crane's carrier, material stacks, the
ground and the sky, under a randomized sun (:mod:`robocrane.vision.randomization`). The rendering
camera is the site camera with a small random jitter; the same jittered :class:`~robocrane.localization.Camera`
(equation 7) gives the boxes, so the boxes are exact for the picture. pyrender's camera takes the
intrinsics fx, fy, cx, cy with pixel (u, v) covering ``[0, width] x [0, height]``, the convention of
docs/localization.md; ``tests/vision/test_render.py`` checks the drawn silhouettes against the boxes.

Headless rendering needs ``PYOPENGL_PLATFORM=egl`` before OpenGL loads: this module sets it when it is
unset (``osmesa`` works too where Debian's libosmesa6 and a PyOpenGL that knows it are installed).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import BackendUnavailableError, InvalidInputError
from robocrane.localization import Camera, Site
from robocrane.vision.randomization import Appearance, draw_appearance, jitter_camera, texture
from robocrane.vision.scene import Scene, container_boxes

__all__ = ["Render", "render"]

#: The ground plane is a square of this half side around the camera [m].
GROUND_HALF = 300.0


@dataclass(frozen=True, eq=False)
class Render:
    """One rendered picture and its truth.

    Attributes:
        image: ``(height, width, 3)`` uint8 RGB.
        boxes: Boxes ``(k, 4)`` [x1, y1, x2, y2] px of the containers in view.
        indices: Which of the scene's containers each box is, ``(k,)``.
        camera: The (jittered) camera that took the picture.
        appearance: The drawn light, sky and noise.
        depth: ``(height, width)`` float32 depth of each pixel along the optical axis [m], 0 for the sky.
    """

    image: np.ndarray
    boxes: FloatArray
    indices: np.ndarray
    camera: Camera
    appearance: Appearance
    depth: np.ndarray


def _pyrender() -> Any:
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    try:
        import pyrender
    except ImportError as exc:  # pragma: no cover - the extra is installed in CI
        raise BackendUnavailableError('rendering needs pyrender: pip install "robocrane[vision]"') from exc
    return pyrender


_RENDERERS: dict[tuple[int, int], Any] = {}


def _renderer(width: int, height: int) -> Any:
    pyrender = _pyrender()
    key = (width, height)
    if key not in _RENDERERS:
        try:
            _RENDERERS[key] = pyrender.OffscreenRenderer(width, height)
        except Exception as exc:  # EGL or OSMesa missing: one clear line
            raise BackendUnavailableError(
                f"cannot open a headless OpenGL context ({type(exc).__name__}: {exc}); install Debian's "
                "libegl1 libegl-mesa0 libgl1-mesa-dri (or set PYOPENGL_PLATFORM=osmesa with libosmesa6)") from exc
    return _RENDERERS[key]


def _cuboid(center: FloatArray, yaw: float, size: FloatArray, repeat: tuple[float, float] = (1.0, 1.0)
            ) -> tuple[FloatArray, FloatArray, FloatArray, np.ndarray]:
    """Positions, normals, texture coordinates (24 each) and triangles (12) of a box turned by ``yaw`` about z."""
    half = np.asarray(size, dtype=np.float64) / 2
    positions: list[FloatArray] = []
    normals: list[FloatArray] = []
    uvs: list[list[float]] = []
    faces: list[list[int]] = []
    for axis in range(3):
        u_axis, v_axis = ((1, 2) if axis == 0 else (0, 2)) if axis != 2 else (0, 1)
        for sign in (-1.0, 1.0):
            start = len(positions)
            for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[u_axis], p[v_axis] = sign * half[axis], du * half[u_axis], dv * half[v_axis]
                positions.append(p)
                n = np.zeros(3)
                n[axis] = sign
                normals.append(n)
                uvs.append([(du + 1) / 2 * repeat[0], (dv + 1) / 2 * repeat[1]])
            faces += [[start, start + 1, start + 2], [start, start + 2, start + 3]]
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    pos = np.array(positions) @ rot.T + center
    return pos, np.array(normals) @ rot.T, np.array(uvs), np.array(faces, dtype=np.uint32)


def _mesh(pyrender: Any, part: tuple[FloatArray, FloatArray, FloatArray, np.ndarray], image: np.ndarray,
          appearance: Appearance) -> Any:
    """One box as six flat-shaded faces sharing a texture, each lit by Lambert's law (ambient + sun * cos)."""
    positions, normals, uvs, faces = part
    tex = pyrender.Texture(source=image, source_channels="RGB")
    primitives = []
    for face in range(6):
        rows = slice(4 * face, 4 * face + 4)
        cosine = max(0.0, float(-normals[4 * face] @ appearance.sun_direction))
        light = np.clip((appearance.ambient + appearance.sun * cosine) * appearance.sun_color, 0.0, 1.0)
        material = pyrender.MetallicRoughnessMaterial(baseColorTexture=tex, baseColorFactor=[*light.tolist(), 1.0],
                                                      metallicFactor=0.0, roughnessFactor=1.0, doubleSided=True)
        primitives.append(pyrender.Primitive(positions=positions[rows], normals=normals[rows], texcoord_0=uvs[rows],
                                             indices=faces[2 * face:2 * face + 2] - 4 * face, material=material))
    return pyrender.Mesh(primitives)


def _opengl_pose(camera: Camera) -> FloatArray:
    """Camera-to-world in OpenGL's convention (y up, looking along -z) from the vision convention (y down, +z)."""
    pose: FloatArray = camera.camera2world() @ np.diag([1.0, -1.0, -1.0, 1.0])
    return pose


def render(site: Site, setup_id: int, scene: Scene, seed: int, *, lighting: str = "train",
           jitter: bool = True, scale: float = 1.0) -> Render:
    """Draw the view of setup ``setup_id``'s camera of ``scene``, randomized by ``seed``.

    Args:
        site: A localization site (its setups carry the cameras), e.g. ``Site.from_file("examples/site.toml")``.
        setup_id: Whose camera takes the picture.
        scene: What stands there (:func:`robocrane.vision.sample_scene`).
        seed: Fixes the light, colours, textures, noise and camera jitter.
        lighting: "train" or "test": the lighting set of :data:`robocrane.vision.randomization.LIGHTING`.
        jitter: Turn and move the camera within ``CAMERA_JITTER`` (False: the site file's camera exactly).
        scale: Draw the picture this many times the camera's size (0.5: half the width and height; the
            intrinsics scaled with it, ``K' = diag(scale, scale, 1) K``, so the boxes scale too).

    Returns:
        The picture, the boxes of the containers in view and the camera that took it.

    Raises:
        InvalidInputError: For an unknown setup, a camera without an image size or with skew.
        BackendUnavailableError: Without pyrender or a headless OpenGL.
    """
    if not isinstance(scene, Scene):
        raise InvalidInputError(f"scene must be a robocrane.vision.Scene, got {scene!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidInputError(f"seed must be a whole number >= 0, got {seed!r}")
    base_camera = site.setup(setup_id).camera
    if base_camera.image_size is None:
        raise InvalidInputError(f"the camera of setup {setup_id} has no image size (width, height): it cannot render")
    if base_camera.K[0, 1] != 0.0:
        raise InvalidInputError(f"the camera of setup {setup_id} has skew {base_camera.K[0, 1]}; the renderer "
                                "needs skew 0")
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not 0.05 <= scale <= 1.0:
        raise InvalidInputError(f"scale must be a number in [0.05, 1], got {scale!r}")
    rng = np.random.default_rng(int(seed))
    appearance = draw_appearance(rng, lighting)
    camera = jitter_camera(base_camera, rng) if jitter else base_camera
    if scale != 1.0:
        size = base_camera.image_size or (0, 0)
        camera = Camera(np.diag([scale, scale, 1.0]) @ camera.K, camera.R, camera.t,
                        (max(1, round(size[0] * scale)), max(1, round(size[1] * scale))))
    width, height = camera.image_size or (0, 0)
    pyrender = _pyrender()
    view = pyrender.Scene(bg_color=[0.0, 0.0, 0.0, 0.0])
    ground_z = site.setup(setup_id).zone.z
    # A 0.1 m slab whose top lies 1 mm under the zone's ground: the containers' bottoms do not flicker through it.
    centre = np.array([camera.position[0], camera.position[1], ground_z - 0.001 - 0.05])
    ground = _cuboid(centre, 0.0, np.array([2 * GROUND_HALF, 2 * GROUND_HALF, 0.1]), (60.0, 60.0))
    view.add(_mesh(pyrender, ground, texture(rng, "ground"), appearance))
    for c, yaw in zip(scene.centers, scene.yaws, strict=True):
        view.add(_mesh(pyrender, _cuboid(c, float(yaw), scene.size), texture(rng, "container"), appearance))
    for lo, hi, kind in zip(scene.box_lo, scene.box_hi, scene.box_kinds, strict=True):
        tex_kind = kind if kind in ("building", "stack", "carrier") else "stack"
        repeat = (max(1.0, (hi[0] - lo[0]) / 6.0), max(1.0, (hi[2] - lo[2]) / 3.0)) if kind == "building" else (1, 1)
        view.add(_mesh(pyrender, _cuboid((lo + hi) / 2, 0.0, hi - lo, repeat), texture(rng, tex_kind), appearance))
    K = camera.K
    view.add(pyrender.IntrinsicsCamera(K[0, 0], K[1, 1], K[0, 2], K[1, 2], znear=0.5, zfar=4 * GROUND_HALF),
             pose=_opengl_pose(camera))
    color, depth = _renderer(width, height).render(view, flags=pyrender.RenderFlags.FLAT)
    image = _finish(np.asarray(color), np.asarray(depth), appearance, rng)
    boxes, visible = container_boxes(camera, scene)
    indices = np.flatnonzero(visible)
    return Render(image=image, boxes=boxes[indices], indices=indices, camera=camera, appearance=appearance,
                  depth=np.asarray(depth, dtype=np.float32))


def _finish(color: np.ndarray, depth: np.ndarray, appearance: Appearance, rng: np.random.Generator) -> np.ndarray:
    """Sky behind the scene, gamma, blur and noise (float32: the picture is 8 bits in the end)."""
    height = color.shape[0]
    rows = np.linspace(0.0, 1.0, height, dtype=np.float32)[:, None, None]
    sky = ((1 - rows) * appearance.sky_top.astype(np.float32) + rows * appearance.sky_horizon.astype(np.float32))
    image = np.where((depth <= 0)[..., None], sky * np.float32(255.0), color.astype(np.float32))
    lut = (255.0 * (np.arange(256) / 255.0) ** (1.0 / appearance.gamma)).astype(np.float32)
    image = lut[np.clip(image, 0, 255).astype(np.uint8)]
    if appearance.blur_px > 0.05:
        from scipy.ndimage import gaussian_filter

        image = gaussian_filter(image, sigma=(appearance.blur_px, appearance.blur_px, 0.0))
    image += appearance.noise_sigma * rng.standard_normal(size=image.shape, dtype=np.float32)
    out: np.ndarray = np.clip(np.rint(image), 0, 255).astype(np.uint8)
    return out
