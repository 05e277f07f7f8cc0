"""What a zone camera sees: containers in the pick-up zone, the structure, obstacles; and their exact boxes.

A :class:`Scene` is geometry only, in site coordinates (x, y on the ground, z up, metres): the
containers (centre, yaw, one size), and other boxes (the building, the crane's carrier, material
stacks). :func:`sample_scene` draws one as the lifting environment does (three containers whose
centres lie in the setup's pick-up zone, apart from each other); :func:`container_boxes` gives each
container's bounding box in the image by projecting its 8 corners with robocrane's own
:class:`~robocrane.localization.Camera` (equation 7): a cuboid in front of a pinhole camera images to
the convex hull of its projected corners, so their extremes are the exact box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robocrane._checks import FloatArray, check_vector
from robocrane.errors import InvalidInputError
from robocrane.localization import Camera, PickupZone, Site

__all__ = ["CONTAINER_SIZE", "Scene", "container_boxes", "container_corners", "sample_scene", "structure_boxes"]

#: The container's length, width and height [m]: a 20-foot ISO container rounded (6.06 x 2.44 x 2.59 m),
#: the size of the bias study of docs/localization.md.
CONTAINER_SIZE = (6.0, 2.5, 2.6)
#: Smallest gap between two containers' footprints [m].
CONTAINER_GAP = 0.3
#: The building stands this far inside the rectangle of the setup bases [m] (examples/site.toml's layout).
BUILDING_INSET = 6.0


@dataclass(frozen=True, eq=False)
class Scene:
    """The geometry of one view.

    Attributes:
        centers: Container centres ``(n, 3)`` [m, site frame]; z is the centre's height (ground + half height).
        yaws: Container yaws ``(n,)`` [rad], the long side's direction counter-clockwise from site x.
        size: Container length, width, height [m] (all containers).
        box_lo: Lower corners of the other boxes (building, carrier, stacks) ``(m, 3)`` [m], axis-aligned.
        box_hi: Upper corners ``(m, 3)`` [m].
        box_kinds: What each other box is ("building", "carrier", "stack").
    """

    centers: FloatArray
    yaws: FloatArray
    size: FloatArray
    box_lo: FloatArray
    box_hi: FloatArray
    box_kinds: tuple[str, ...]

    def __post_init__(self) -> None:
        centers = check_vector(self.centers, 3, "scene centers", hint="x, y, z in metres").reshape(-1, 3)
        yaws = np.asarray(self.yaws, dtype=np.float64).reshape(-1)
        if len(yaws) != len(centers) or not np.all(np.isfinite(yaws)):
            raise InvalidInputError(f"scene yaws must be {len(centers)} finite angles [rad], got {self.yaws!r}")
        size = check_vector(self.size, 3, "container size", hint="length, width, height in metres")
        if size.ndim != 1 or np.any(size <= 0):
            raise InvalidInputError(f"container size must be 3 positive lengths [m], got {self.size!r}")
        lo = check_vector(self.box_lo, 3, "scene box_lo").reshape(-1, 3)
        hi = check_vector(self.box_hi, 3, "scene box_hi").reshape(-1, 3)
        if lo.shape != hi.shape or np.any(hi <= lo) or len(self.box_kinds) != len(lo):
            raise InvalidInputError("scene boxes need box_lo < box_hi and one kind each")
        for name, value in (("centers", centers), ("yaws", yaws), ("size", size), ("box_lo", lo), ("box_hi", hi)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "box_kinds", tuple(str(k) for k in self.box_kinds))


def container_corners(scene: Scene) -> FloatArray:
    """The 8 corners of each container, ``(n, 8, 3)`` [m, site frame]."""
    half = scene.size / 2
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
    local = signs * half  # (8, 3)
    c, s = np.cos(scene.yaws), np.sin(scene.yaws)
    rot = np.zeros((len(c), 3, 3))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, -s, s, c, 1.0
    out: FloatArray = np.einsum("nij,kj->nki", rot, local) + scene.centers[:, None, :]
    return out


def container_boxes(camera: Camera, scene: Scene) -> tuple[FloatArray, np.ndarray]:
    """Each container's bounding box in the camera's image, and whether it is in view.

    The box is the extent of the 8 projected corners (equation 7), clipped to the image
    ``[0, width] x [0, height]`` when the camera knows its size. A container is in view when it lies
    wholly in front of the camera and its clipped box has an area of at least 16 px^2.

    Returns:
        ``(boxes (n, 4) [x1, y1, x2, y2] px, visible (n,) bool)``; a box out of view is all zeros.
    """
    corners = container_corners(scene)
    depth = (corners @ camera.R.T + camera.t)[..., 2]
    front = np.all(depth > 1e-6, axis=1)
    boxes = np.zeros((len(corners), 4))
    if np.any(front):
        uv = camera.project(corners[front])
        boxes[front] = np.concatenate([uv.min(axis=1), uv.max(axis=1)], axis=1)
    if camera.image_size is not None:
        width, height = camera.image_size
        boxes = np.clip(boxes, 0.0, [width, height, width, height])
    area = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    visible = front & (area >= 16.0)
    boxes[~visible] = 0.0
    return boxes, visible


def structure_boxes(site: Site, setup_id: int) -> tuple[FloatArray, FloatArray, tuple[str, ...]]:
    """The fixed boxes of a setup's view: the building and the crane's carrier (truck and slewing column).

    The building is the rectangle of the setup bases, ``BUILDING_INSET`` metres inside it (in
    ``examples/site.toml`` that is the 24 x 16 m footprint), 9 m high; a site whose bases span less has
    none. The carrier is an 8 x 2.6 x 1.5 m truck along the crane's heading under a 1.2 m column.
    """
    bases = np.array([[s.base.x, s.base.y] for s in site.setups])
    lo_list, hi_list, kinds = [], [], []
    b_lo, b_hi = bases.min(axis=0) + BUILDING_INSET, bases.max(axis=0) - BUILDING_INSET
    if np.all(b_hi - b_lo > 1.0):
        lo_list.append([b_lo[0], b_lo[1], 0.0])
        hi_list.append([b_hi[0], b_hi[1], 9.0])
        kinds.append("building")
    setup = site.setup(setup_id)
    ground = setup.zone.z
    along = abs(math.cos(setup.base.heading)) >= abs(math.sin(setup.base.heading))
    truck = np.array([8.0, 2.6] if along else [2.6, 8.0])
    centre = np.array([setup.base.x, setup.base.y])
    lo_list += [[*(centre - truck / 2), ground], [*(centre - 0.6), ground + 1.5]]
    hi_list += [[*(centre + truck / 2), ground + 1.5], [*(centre + 0.6), ground + 3.0]]
    kinds += ["carrier", "carrier"]
    return np.array(lo_list, dtype=np.float64), np.array(hi_list, dtype=np.float64), tuple(kinds)


def _footprints_apart(c1: FloatArray, yaw1: float, c2: FloatArray, yaw2: float, half: FloatArray,
                      gap: float) -> bool:
    """Whether two container footprints (rectangles) are at least ``gap`` apart along some separating axis."""
    axes = [np.array([math.cos(a), math.sin(a)]) for a in (yaw1, yaw1 + math.pi / 2, yaw2, yaw2 + math.pi / 2)]
    d = c2[:2] - c1[:2]
    for axis in axes:
        r1 = half[0] * abs(math.cos(yaw1) * axis[0] + math.sin(yaw1) * axis[1]) + \
            half[1] * abs(-math.sin(yaw1) * axis[0] + math.cos(yaw1) * axis[1])
        r2 = half[0] * abs(math.cos(yaw2) * axis[0] + math.sin(yaw2) * axis[1]) + \
            half[1] * abs(-math.sin(yaw2) * axis[0] + math.cos(yaw2) * axis[1])
        if abs(float(d @ axis)) >= r1 + r2 + gap:
            return True
    return False


def _place(zone: PickupZone, half: FloatArray, n: int, rng: np.random.Generator) -> tuple[list[FloatArray],
                                                                                     list[float]]:
    """Up to ``n`` containers placed one after the other, each drawn up to 50 times until it is clear of the others."""
    centers: list[FloatArray] = []
    yaws: list[float] = []
    for _ in range(n):
        for _try in range(50):
            c = np.array([rng.uniform(zone.x_min, zone.x_max), rng.uniform(zone.y_min, zone.y_max), zone.z + half[2]])
            yaw = float(rng.uniform(0.0, math.pi))
            if all(_footprints_apart(c, yaw, o, oy, half, CONTAINER_GAP) for o, oy in zip(centers, yaws, strict=True)):
                centers.append(c)
                yaws.append(yaw)
                break
        else:
            break
    return centers, yaws


def sample_scene(site: Site, setup_id: int, rng: np.random.Generator, n_containers: int = 3,
                 n_stacks: int | None = None, size: tuple[float, float, float] = CONTAINER_SIZE) -> Scene:
    """Draw a scene of a setup's zone: ``n_containers`` containers and a few material stacks.

    Container centres are uniform over the pick-up zone and yaws uniform in [0, pi); a container is
    redrawn (up to 50 times) until its footprint is ``CONTAINER_GAP`` clear of the others, and
    a layout with no room left is drawn again (up to 100 times). Stacks
    (timber or steel, 1-4 m long, 0.4-1.6 m high) stand on the ground around the zone, clear of the containers.

    Raises:
        InvalidInputError: If the containers cannot be placed apart in the zone.
    """
    if isinstance(n_containers, bool) or not isinstance(n_containers, int) or n_containers < 0:
        raise InvalidInputError(f"n_containers must be a whole number >= 0, got {n_containers!r}")
    setup = site.setup(setup_id)
    zone = setup.zone
    dims = np.array(size, dtype=np.float64)
    half = dims / 2
    for _attempt in range(100):  # a layout that leaves no room for the next container is drawn again
        centers, yaws = _place(zone, half, n_containers, rng)
        if len(centers) == n_containers:
            break
    else:
        raise InvalidInputError(f"cannot place {n_containers} containers {CONTAINER_GAP} m apart in the zone of "
                                f"setup {setup_id}")
    lo, hi, kinds = structure_boxes(site, setup_id)
    lo_list, hi_list, kind_list = list(lo), list(hi), list(kinds)
    count = int(rng.integers(0, 5)) if n_stacks is None else n_stacks
    span = np.array([zone.x_max - zone.x_min, zone.y_max - zone.y_min])
    for _ in range(count):
        for _try in range(50):
            footprint = rng.uniform(0.8, 4.0, size=2)
            h = rng.uniform(0.4, 1.6)
            centre = np.array([zone.x_min, zone.y_min]) + rng.uniform(-0.4, 1.4, size=2) * span
            reach = float(np.hypot(*half[:2]) + np.hypot(*(footprint / 2)) + CONTAINER_GAP)
            if all(float(np.hypot(*(centre - o[:2]))) >= reach for o in centers):
                lo_list.append([*(centre - footprint / 2), zone.z])
                hi_list.append([*(centre + footprint / 2), zone.z + h])
                kind_list.append("stack")
                break
    return Scene(centers=np.array(centers, dtype=np.float64).reshape(-1, 3), yaws=np.array(yaws), size=dims,
                 box_lo=np.array(lo_list, dtype=np.float64).reshape(-1, 3),
                 box_hi=np.array(hi_list, dtype=np.float64).reshape(-1, 3), box_kinds=tuple(kind_list))
