"""Domain randomization of the renders: light, colours, textures, noise and camera jitter, within stated bounds.

Every draw comes from one ``numpy.random.Generator``, so a seed fixes the picture. Two lighting sets
keep training and evaluation apart: ``"train"`` (a high sun) and ``"test"`` (a low, harsher sun with
less ambient light, none of its values inside the training ranges), so that the detector's figures
are measured on lighting it never saw (docs/vision.md).
"""

from __future__ import annotations

import colorsys
import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import zoom
from scipy.spatial.transform import Rotation

from robocrane._checks import FloatArray
from robocrane.errors import InvalidInputError
from robocrane.localization import Camera

__all__ = ["CAMERA_JITTER", "LIGHTING", "NOISE", "Appearance", "draw_appearance", "jitter_camera", "texture"]

#: Sun elevation [deg], sunlight and ambient light (a lit face shows ``texture * (ambient + sun * cos(incidence))``),
#: per lighting set.
LIGHTING = {
    "train": {"elevation_deg": (30.0, 80.0), "sun": (0.45, 0.85), "ambient": (0.25, 0.5)},
    "test": {"elevation_deg": (12.0, 28.0), "sun": (0.9, 1.1), "ambient": (0.1, 0.2)},
}
#: Camera jitter: the rendering camera turns by at most this angle [deg] and moves by at most this distance
#: [m] per axis from the site file's camera (a pole that sways, a calibration a little off).
CAMERA_JITTER = {"angle_deg": 0.3, "shift_m": 0.05}
#: Image noise: Gaussian pixel noise sigma [grey levels of 255], blur radius [px], gamma.
NOISE = {"sigma": (0.0, 6.0), "blur_px": (0.0, 1.0), "gamma": (0.8, 1.25)}


@dataclass(frozen=True)
class Appearance:
    """The drawn look of one render (every field inside the bounds of this module's tables).

    Attributes:
        sun_direction: Unit vector from the sun towards the ground (site frame).
        sun: Sunlight level (a face facing the sun gets ``ambient + sun``).
        sun_color: RGB of the sunlight, each in [0.85, 1].
        ambient: Ambient light level.
        sky_top: RGB in [0, 1] of the sky at the top of the image.
        sky_horizon: RGB of the sky at the horizon.
        noise_sigma: Pixel noise [grey levels].
        blur_px: Gaussian blur radius [px].
        gamma: Output gamma.
    """

    sun_direction: FloatArray
    sun: float
    sun_color: FloatArray
    ambient: float
    sky_top: FloatArray
    sky_horizon: FloatArray
    noise_sigma: float
    blur_px: float
    gamma: float


def draw_appearance(rng: np.random.Generator, lighting: str = "train") -> Appearance:
    """Draw an appearance from the bounds of ``lighting`` ("train" or "test").

    Raises:
        InvalidInputError: On an unknown lighting set.
    """
    if lighting not in LIGHTING:
        raise InvalidInputError(f"lighting must be one of {', '.join(LIGHTING)}, got {lighting!r}")
    bounds = LIGHTING[lighting]
    elevation = math.radians(rng.uniform(*bounds["elevation_deg"]))
    azimuth = rng.uniform(0.0, 2 * math.pi)
    direction = -np.array([math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth),
                           math.sin(elevation)])
    top = np.array(colorsys.hsv_to_rgb(rng.uniform(0.55, 0.63), rng.uniform(0.05, 0.6), rng.uniform(0.55, 0.95)))
    horizon = np.clip(top + rng.uniform(0.1, 0.3), 0.0, 1.0)
    return Appearance(
        sun_direction=direction, sun=float(rng.uniform(*bounds["sun"])),
        sun_color=rng.uniform(0.85, 1.0, size=3), ambient=float(rng.uniform(*bounds["ambient"])),
        sky_top=top, sky_horizon=horizon, noise_sigma=float(rng.uniform(*NOISE["sigma"])),
        blur_px=float(rng.uniform(*NOISE["blur_px"])), gamma=float(rng.uniform(*NOISE["gamma"])))


def jitter_camera(camera: Camera, rng: np.random.Generator) -> Camera:
    """The camera turned by a random rotation of at most ``CAMERA_JITTER['angle_deg']`` and moved by at most
    ``CAMERA_JITTER['shift_m']`` per axis; the intrinsics and image size are kept."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = math.radians(rng.uniform(0.0, CAMERA_JITTER["angle_deg"]))
    turn = Rotation.from_rotvec(axis * angle).as_matrix()
    camera2world = camera.R.T @ turn  # a turn about the camera's own axes
    position = camera.position + rng.uniform(-CAMERA_JITTER["shift_m"], CAMERA_JITTER["shift_m"], size=3)
    return Camera.from_pose(camera.K, position, rotation=camera2world, image_size=camera.image_size)


#: Hue, saturation and value ranges of the surfaces' base colours.
PALETTES = {
    "container": [((0.0, 0.03), (0.6, 0.9), (0.35, 0.75)),   # red
                  ((0.55, 0.65), (0.5, 0.9), (0.3, 0.7)),    # blue
                  ((0.25, 0.4), (0.4, 0.8), (0.25, 0.6)),    # green
                  ((0.05, 0.12), (0.6, 0.95), (0.55, 0.95)),  # orange
                  ((0.0, 1.0), (0.0, 0.1), (0.45, 0.95)),    # grey to white
                  ((0.03, 0.08), (0.4, 0.7), (0.2, 0.45))],  # brown
    "ground": [((0.0, 1.0), (0.0, 0.1), (0.3, 0.6)),         # gravel, concrete
               ((0.06, 0.11), (0.25, 0.5), (0.25, 0.5)),     # dirt
               ((0.2, 0.33), (0.3, 0.6), (0.25, 0.5)),       # grass
               ((0.0, 1.0), (0.0, 0.05), (0.12, 0.25))],     # asphalt
    "building": [((0.07, 0.12), (0.3, 0.6), (0.45, 0.85)),   # timber
                 ((0.0, 1.0), (0.0, 0.08), (0.5, 0.9))],     # concrete, render
    "stack": [((0.07, 0.12), (0.35, 0.7), (0.3, 0.8)),       # timber
              ((0.0, 1.0), (0.0, 0.15), (0.2, 0.6))],        # steel
    "carrier": [((0.12, 0.16), (0.7, 1.0), (0.7, 1.0)),      # yellow
                ((0.0, 1.0), (0.0, 0.05), (0.7, 0.95)),      # white
                ((0.0, 0.03), (0.6, 0.9), (0.5, 0.8))],      # red
}


def _color(rng: np.random.Generator, kind: str) -> FloatArray:
    palette = PALETTES[kind]
    h, s, v = palette[int(rng.integers(len(palette)))]
    return np.array(colorsys.hsv_to_rgb(rng.uniform(*h) % 1.0, rng.uniform(*s), rng.uniform(*v)))


def texture(rng: np.random.Generator, kind: str, size: int = 128) -> np.ndarray:
    """A procedural texture ``(size, size, 3)`` uint8 for a surface kind.

    Containers get corrugation (stripes of random period along u), dark corner posts and rust;
    timber gets plank lines; the ground gets patchy noise. Every kind gets a random base colour
    from ``PALETTES`` and fine noise.
    """
    if kind not in PALETTES:
        raise InvalidInputError(f"texture kind must be one of {', '.join(PALETTES)}, got {kind!r}")
    base = _color(rng, kind)
    u = np.linspace(0.0, 1.0, size, endpoint=False)[None, :]
    v = np.linspace(0.0, 1.0, size, endpoint=False)[:, None]
    shade = np.ones((size, size))
    if kind == "container":
        period = rng.uniform(0.04, 0.1)
        shade = shade + rng.uniform(0.08, 0.25) * np.sin(2 * np.pi * u / period) * np.ones_like(v)
        border = rng.uniform(0.02, 0.05)
        frame = (u < border) | (u > 1 - border) | (v < border) | (v > 1 - border)
        shade = np.where(frame, shade * rng.uniform(0.5, 0.8), shade)
    elif kind in ("building", "stack"):
        lines = int(rng.integers(3, 12))
        shade = shade - 0.3 * ((v * lines) % 1.0 < 0.06)
    coarse = rng.normal(0.0, 1.0, size=(9, 9))
    patches = zoom(coarse, size / 9, order=1)[:size, :size]  # smooth patches, not blocks
    strength = 0.12 if kind == "ground" else 0.05
    shade = shade * (1.0 + strength * patches) + rng.normal(0.0, 0.04, size=(size, size))
    image = np.clip(base[None, None, :] * shade[..., None], 0.0, 1.0)
    if kind == "container" and rng.random() < 0.5:  # rust blotches
        rust = np.kron(rng.random((16, 16)) > 0.85, np.ones((size // 16, size // 16)))[..., None]
        image = np.where(rust, image * 0.6 + np.array([0.45, 0.22, 0.1]) * 0.4, image)
    out: np.ndarray = (image * 255).astype(np.uint8)
    return out
