"""The crane's body as boxes and cylinders sized from its DH model, posed by its frames (numpy only).

Every part is a unit shape (a 1 m cube or a cylinder 1 m high and 1 m in radius, centred on its
origin) placed by a pose and stretched by a scale: one drawing serves every configuration, and an
animation only changes poses and scales. The lengths come from the crane (``l1``, ``l3`` and the
telescope extensions of ``q``), the poses from :meth:`robocrane.dh.DHChain.frames` (equation 2, the same
frames as the kinematics); the widths are representative, the booms' equal to the lifting
environment's collision model (a square section of half width 0.3 m, docs/env.md).

Frames of Table 2 used here (docs/model.md): frame 1 turns with the slew at height l1; frame 2 is the
luff pivot with x2 along the inner boom; frame 3 is the knuckle; frames 4..7 lie along the outer boom
(z4), at d4, d4 + d5, d4 + d5 + d6 and D = d4 + ... + d7 (the boom tip) from the knuckle.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane._checks import FloatArray

__all__ = ["BOOM_HALF_WIDTH_M", "MIN_LENGTH_M", "Part", "crane_parts", "part_poses"]

#: Half width of the booms' square section [m], as the lifting environment's boom model.
BOOM_HALF_WIDTH_M = 0.3
#: Shortest drawn length [m]: a retracted telescope (d = 0) is drawn this long, not flat (a zero scale
#: makes the shape's matrix singular).
MIN_LENGTH_M = 1e-3
# Each telescope is a little narrower than the one it slides out of [m].
_TELESCOPE_HALF_WIDTHS = (0.3, 0.26, 0.22, 0.18)


@dataclass(frozen=True)
class Part:
    """One shape of the crane.

    Attributes:
        name: Scene path below the crane ("inner_boom").
        shape: "box" (unit cube) or "cylinder" (unit cylinder, its axis along its local y, three.js's way).
        color: RGB as 0xRRGGBB.
    """

    name: str
    shape: str
    color: int


#: Crane yellow (the tests look for it in screenshots) and a dark grey for the turret.
CRANE_COLOR = 0xF2B600
TURRET_COLOR = 0x4A4A4A


def crane_parts() -> tuple[Part, ...]:
    """The crane's parts, in the order :func:`part_poses` poses them."""
    return (
        Part("turret", "cylinder", TURRET_COLOR),
        Part("inner_boom", "box", CRANE_COLOR),
        Part("knuckle", "cylinder", TURRET_COLOR),
        Part("tele1", "box", CRANE_COLOR),
        Part("tele2", "box", CRANE_COLOR),
        Part("tele3", "box", CRANE_COLOR),
        Part("tele4", "box", CRANE_COLOR),
    )


def part_poses(crane: Any, q: Any) -> tuple[FloatArray, FloatArray]:
    """Poses and scales of :func:`crane_parts` for the configurations ``q``.

    Args:
        crane: The crane (its ``chain`` gives the frames, ``l1`` and ``l3`` the lengths).
        q: Joint configurations ``(..., 7)`` [rad, m].

    Returns:
        ``(poses, scales)``: ``(..., P, 4, 4)`` rigid transforms in the crane's base frame and
        ``(..., P, 3)`` scales of the unit shapes [m], for the ``P`` parts.
    """
    q = crane.check_q(q)
    frames = crane.chain.frames(q)  # (..., 9, 4, 4): base, DH frames 1..7, tool
    batch = q.shape[:-1]
    poses = np.empty(batch + (7, 4, 4))
    scales = np.empty(batch + (7, 3))
    w = BOOM_HALF_WIDTH_M
    # Turret: a vertical cylinder on the slew axis from the ground to the luff pivot, turning with the slew.
    turret_radius = 1.5 * w
    poses[..., 0, :, :] = frames[..., 1, :, :] @ _translate(0.0, 0.0, -crane.l1 / 2) @ _ROT_Y_TO_Z
    scales[..., 0, :] = (turret_radius, crane.l1, turret_radius)
    # Inner boom: l3 along x2 from the pivot.
    poses[..., 1, :, :] = frames[..., 2, :, :] @ _translate(crane.l3 / 2, 0.0, 0.0)
    scales[..., 1, :] = (crane.l3, 2 * w, 2 * w)
    # Knuckle: a cylinder along the fold axis z3, a little wider than the booms.
    poses[..., 2, :, :] = frames[..., 3, :, :] @ _ROT_Y_TO_Z
    scales[..., 2, :] = (1.2 * w, 2.4 * w, 1.2 * w)
    # Telescopes: section k (joint d_{4+k}) from frame 3 + k to frame 4 + k along z4 (frame 3: the knuckle).
    axis = frames[..., 4, :, :]
    for k, half in enumerate(_TELESCOPE_HALF_WIDTHS):
        start = q[..., 3:3 + k].sum(axis=-1)  # the sections before this one
        length = q[..., 3 + k]
        pose = axis.copy()
        pose[..., :3, 3] = frames[..., 3, :3, 3] + axis[..., :3, 2] * (start + length / 2)[..., None]
        poses[..., 3 + k, :, :] = pose
        scales[..., 3 + k, :] = np.stack([np.full(batch, 2 * half), np.full(batch, 2 * half),
                                          np.maximum(length, MIN_LENGTH_M)], axis=-1)
    return poses, scales


def _translate(x: float, y: float, z: float) -> FloatArray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


# A three.js cylinder's axis is its local y; this turns it onto z (rotation of +90 deg about x).
_ROT_Y_TO_Z = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
