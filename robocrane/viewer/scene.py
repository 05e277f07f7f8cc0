"""Drawing into a meshcat visualizer: the crane, its rigging, the camera, and their poses or animation.

The scene tree (paths below the visualizer's root):

- ``robocrane``: the whole scene, shifted so that the camera's target is the viewer's origin (meshcat's
  orbit controls turn about the origin);
- ``robocrane/crane/<part>``: the parts of :func:`robocrane.viewer.body.crane_parts`;
- ``robocrane/rigging/rope``, ``robocrane/rigging/hook``, ``robocrane/rigging/load``: the hoist rope
  (``rope_length`` under the boom tip), the hook and the hanging container (its top face centred on the
  hook, aligned with site x, as the lifting environment models it);
- ``robocrane/site/...``: the site (:mod:`robocrane.viewer.site`).

:class:`Motion` holds the moving parts' poses and scales for one or many instants; :func:`pose` shows
one instant, :func:`animate` all of them in time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.viewer.body import Part, crane_parts, part_poses

__all__ = ["Camera", "Motion", "animate", "box", "draw_crane", "motion", "pose", "set_camera", "unit_shape",
           "view_from"]

ROPE_COLOR = 0x202020
HOOK_COLOR = 0x303030
LOAD_COLOR = 0x2E86C1
ROPE_RADIUS_M = 0.04
HOOK_SIZE_M = (0.5, 0.5, 0.6)


@dataclass(frozen=True)
class Camera:
    """Where the view starts (the viewer's mouse controls move it afterwards).

    Attributes:
        eye: Camera position, site frame [m].
        target: The point looked at (and orbited), site frame [m].
        fov_deg: Vertical field of view [deg].
    """

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fov_deg: float = 45.0


@dataclass(frozen=True)
class Motion:
    """Poses of the moving parts, in the site frame, at ``N`` instants.

    Attributes:
        names: Scene paths of the moving parts (below ``robocrane/``).
        poses: ``(N, M, 4, 4)`` rigid transforms.
        scales: ``(N, M, 3)`` scales of the parts' unit shapes [m].
        tips: ``(N, 3)`` boom-tip positions [m].
    """

    names: tuple[str, ...]
    poses: FloatArray
    scales: FloatArray
    tips: FloatArray


def unit_shape(shape: str) -> Any:
    """meshcat's unit box (1 m cube) or unit cylinder (radius 1 m, 1 m high along its y)."""
    import meshcat.geometry as g

    return g.Box([1.0, 1.0, 1.0]) if shape == "box" else g.Cylinder(1.0, 1.0)


def _material(color: int, opacity: float = 1.0) -> Any:
    import meshcat.geometry as g

    return g.MeshLambertMaterial(color=color, opacity=opacity)


def box(vis: Any, path: str, lo: Any, hi: Any, color: int, opacity: float = 1.0) -> None:
    """An axis-aligned box from corner ``lo`` to corner ``hi`` [m] at ``robocrane/<path>``."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    node = vis["robocrane"][path]
    node.set_object(unit_shape("box"), _material(color, opacity))
    node.set_transform(_scaled(_translation((lo + hi) / 2), np.maximum(hi - lo, 1e-3)))


def draw_crane(vis: Any, load_size: Any | None) -> None:
    """Create the crane's parts and its rigging (the load only when ``load_size`` is given)."""
    import meshcat.geometry as g

    for part in crane_parts():
        vis["robocrane/crane"][part.name].set_object(unit_shape(part.shape), _material(part.color))
    rigging = vis["robocrane/rigging"]
    rigging["rope"].set_object(unit_shape("cylinder"), _material(ROPE_COLOR))
    rigging["hook"].set_object(g.Box(list(HOOK_SIZE_M)), _material(HOOK_COLOR))
    if load_size is not None:
        rigging["load"].set_object(g.Box([float(v) for v in load_size]), _material(LOAD_COLOR))


def motion(crane: Any, q: Any, crane2site: Any, rope_length: float, load_size: Any | None) -> Motion:
    """The moving parts' poses for configurations ``q`` ``(N, 7)`` of a crane whose base is at ``crane2site``.

    The rope hangs straight down from the boom tip, the hook at its end, the load's top face centred on
    the hook.
    """
    base = np.asarray(crane2site, dtype=float)
    part_pose, part_scale = part_poses(crane, np.atleast_2d(q))
    n = part_pose.shape[0]
    tips = (base @ crane.chain.frames(np.atleast_2d(q))[:, -1])[:, :3, 3]
    parts: list[Part] = list(crane_parts())
    names = [f"crane/{p.name}" for p in parts] + ["rigging/rope", "rigging/hook"]
    rope = np.tile(_ROT_Y_TO_Z, (n, 1, 1))
    rope[:, :3, 3] = tips - [0.0, 0.0, rope_length / 2]
    hook = np.tile(np.eye(4), (n, 1, 1))
    hook[:, :3, 3] = tips - [0.0, 0.0, rope_length]
    poses = [base @ part_pose[:, i] for i in range(len(parts))] + [rope, hook]
    scales = [part_scale[:, i] for i in range(len(parts))]
    scales += [np.tile([ROPE_RADIUS_M, rope_length, ROPE_RADIUS_M], (n, 1)), np.ones((n, 3))]
    if load_size is not None:
        load = hook.copy()
        load[:, 2, 3] -= float(load_size[2]) / 2
        names.append("rigging/load")
        poses.append(load)
        scales.append(np.ones((n, 3)))
    return Motion(tuple(names), np.stack(poses, axis=1), np.stack(scales, axis=1), tips)


def pose(vis: Any, m: Motion, i: int = 0) -> None:
    """Show instant ``i`` of ``m``."""
    for j, name in enumerate(m.names):
        vis["robocrane"][name].set_transform(_scaled(m.poses[i, j], m.scales[i, j]))


def animate(vis: Any, m: Motion, times: Any, *, play: bool = True) -> None:
    """Animate ``m`` at ``times`` [s] (one per instant); the viewer's Animations panel replays and scrubs it.

    meshcat's keyframes are interpolated linearly between instants, so the instants should be close
    (:func:`robocrane.viewer.lift.resample` makes them so).
    """
    from meshcat.animation import Animation

    pose(vis, m, 0)
    anim = Animation(default_framerate=1)  # keyframe "frames" are then seconds
    for i, t in enumerate(np.asarray(times, dtype=float).tolist()):
        with anim.at_frame(vis["robocrane"], t) as frame:
            for j, name in enumerate(m.names):
                frame[name].set_transform(m.poses[i, j])
                frame[name].set_property("scale", "vector3", m.scales[i, j].tolist())
    vis.set_animation(anim, play=play, repetitions=1)


def set_camera(vis: Any, camera: Camera) -> None:
    """Start the view at ``camera``: the scene is shifted to put its target at meshcat's origin.

    meshcat's camera sits below ``/Cameras/default/rotated``, turned +90 deg about x (its y up is the
    scene's z up), so a site-frame offset (x, y, z) from the target is (x, z, -y) in the camera's frame.
    """
    target = np.asarray(camera.target, dtype=float)
    vis["robocrane"].set_transform(_translation(-target))
    x, y, z = (np.asarray(camera.eye, dtype=float) - target).tolist()
    cam = vis["/Cameras/default/rotated/<object>"]
    cam.set_property("position", [x, z, -y])
    cam.set_property("fov", float(camera.fov_deg))
    cam.set_property("near", 0.5)
    cam.set_property("far", 2000.0)
    vis["/Grid"].set_property("visible", False)  # meshcat's 20 m grid and axes sit at the target: hide them
    vis["/Axes"].set_property("visible", False)


def view_from(target: Any, distance: float, azimuth_deg: float = -55.0, elevation_deg: float = 32.0,
              fov_deg: float = 45.0) -> Camera:
    """A camera ``distance`` [m] from ``target``, from ``azimuth_deg`` (counter-clockwise from site x)."""
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    t = np.asarray(target, dtype=float)
    eye = t + distance * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    return Camera((float(eye[0]), float(eye[1]), float(eye[2])), (float(t[0]), float(t[1]), float(t[2])), fov_deg)


def _translation(p: Any) -> FloatArray:
    t = np.eye(4)
    t[:3, 3] = p
    return t


def _scaled(pose_: FloatArray, scale: Any) -> FloatArray:
    out = np.array(pose_, dtype=float)
    out[:3, :3] = out[:3, :3] * np.asarray(scale, dtype=float)[None, :]
    return out


_ROT_Y_TO_Z = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
