"""What depends only on the site, the crane and the load: built once, shared by every environment.

:class:`LiftWorld` holds two read-only numpy records that the compiled kernels take as arguments:

- ``world.params`` (dtype :data:`WORLD`, shape (1,)): the load (rope length, container size, the container
  grown by the booms' half width relative to the hook), the lidar range, the working box, the observation's
  frame, which booms count and the luff grid of the load-aware IK;
- ``world.setups`` (dtype :func:`setup_dtype`, one row per setup): the base pose (slew axis, heading and its
  cosine and sine) and the static obstacles of the setup (the site's merged boxes and the crane's carrier)
  grown by the container's half size, so the clearance of the container is a point-to-box distance.

The load model: the hook sits ``rope_length`` below the boom tip and the container hangs from it, its top
face centred on the hook; the container is a box of the site's container size aligned with the site axes
(the load rotator, joints 8 and 9, holds its yaw). The rope is not checked on its own: every obstacle stands
on the ground, so an obstacle reaching the rope above the container's top also covers the container below.
The booms are the segments pivot -> knuckle (inner boom) and knuckle -> tip (outer boom).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numba
import numpy as np
from numba import njit

from robocrane.env.distances import (
    FloatArray,
    nearest_box_distance,
    overhead_segment_box_distance,
    segment_box_distance,
)
from robocrane.env.sites import LiftSite
from robocrane.errors import InvalidInputError
from robocrane.kinematics.closed_form import unpack

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["BOOM_MARGIN_M", "BOOM_MODES", "CONTACT_TOL", "LUFF_GRID_STEP_DEG", "MAX_GRID", "MIN_START_DISTANCE",
           "OBSERVATIONS",
           "WORLD",
           "LiftWorld", "boom_distance", "boom_distances", "boom_gaps", "box_clearance", "clearance", "clearances",
           "luff_grid", "records", "setup_dtype", "slew_direction", "tip_in_crane"]

#: Smallest start-to-target distance of a scenario [m]; it bounds the distance ratio (state 5).
MIN_START_DISTANCE = 1.0

#: Boom-to-load distances up to this [m] count as contact (rounding of the distance, about 1e-15 m, never
#: decides a collision).
CONTACT_TOL = 1e-9

#: Values of ``LiftWorld(booms=...)``, in the order of their codes in ``WORLD.booms``.
BOOM_MODES = ("none", "inner", "all")

#: The booms' distance to the load [m] below which the load-aware IK looks for another luff (its second
#: stage), so that the motion between two poses, not only the poses, keeps the booms off the load.
BOOM_MARGIN_M = 0.5

#: Observation kinds and their lengths: the paper's 14 states, or those and eleven states of the crane
#: (docs/env.md, "Spaces").
OBSERVATIONS = {"paper": 14, "crane": 25}

#: Spacing of the candidate luff angles of the load-aware IK's second stage [deg].
LUFF_GRID_STEP_DEG = 5.0

#: Most candidate luffs a world's grid holds (the record field's size).
MAX_GRID = 256

WORLD = np.dtype([
    ("rope_length", np.float64), ("lidar_range", np.float64), ("booms", np.int64), ("clear_booms", np.bool_),
    ("half", np.float64, 3), ("height", np.float64),
    ("boom_lo", np.float64, 3), ("boom_hi", np.float64, 3),  # the container grown by the booms, from the hook
    ("tip_height", np.float64),  # the boom tip above the grown container's top face [m]
    ("ws_lo", np.float64, 3), ("ws_hi", np.float64, 3), ("obs_center", np.float64, 3),
    ("obs_inv_scale", np.float64, 3), ("n_grid", np.int64), ("luff_grid", np.float64, MAX_GRID),
    ("velocity", np.float64, 7),  # the crane's joint velocity limits [rad/s, m/s]
    ("max_radius", np.float64),  # the load chart's radius for the load's mass [m] (DR6 beyond)
    ("boom_margin", np.float64),  # the booms' distance to the load the load-aware IK keeps when it can [m]
    ("n_obs", np.int64),  # the observation's length (OBSERVATIONS)
    ("joint_lo", np.float64, 7), ("joint_inv_span", np.float64, 7),  # the joints' limits, for the "booms" states
    ("ext_lo", np.float64), ("ext_inv_span", np.float64),  # the telescopes' total extension range [m]
], align=True)


def records(dtype: np.dtype, n: int) -> np.ndarray:
    """``n`` zeroed records of ``dtype``: a structured array, whose fields compiled kernels read as attributes.

    With ``NUMBA_DISABLE_JIT=1`` it is a :class:`numpy.recarray` view, so that the same kernels run as plain
    Python (a recarray's Python-level attribute access would slow the compiled calls' argument checks).
    """
    out = np.zeros(n, dtype)
    return out.view(np.recarray) if numba.config.DISABLE_JIT else out  # type: ignore[attr-defined]


def setup_dtype(boxes: int) -> np.dtype:
    """The record of one setup with room for ``boxes`` grown static boxes (axis-aligned, [m])."""
    return np.dtype([("slew_axis", np.float64, 2), ("heading", np.float64), ("cos_h", np.float64),
                     ("sin_h", np.float64), ("n_boxes", np.int64), ("box_lo", np.float64, (boxes, 3)),
                     ("box_hi", np.float64, (boxes, 3))], align=True)


def luff_grid(lower: float, upper: float, step_deg: float = LUFF_GRID_STEP_DEG) -> tuple[float, ...]:
    """Candidate luff angles [rad] from ``lower`` to ``upper`` (both included), about ``step_deg`` apart."""
    if upper <= lower:
        return (lower,)
    count = math.ceil((upper - lower) / math.radians(step_deg))
    return tuple(lower + (upper - lower) * i / count for i in range(count + 1))


class LiftWorld:
    """The static part of a lifting task.

    Args:
        site: The site.
        crane: The crane.
        rope_length: Boom tip to hook [m]: the hoist rope, the hook block and the module's rigging
            (5 m by default; docs/env.md).
        boom_half_width: Half width of the booms' square section [m] (the booms are segments swept by
            an axis-aligned cube of this half width).
        lidar_range: Range of the hook's virtual lidar [m] (6 m in the paper).
        booms: Which booms count as obstacles of the container: "all" (default: the inner boom, pivot to
            knuckle, and the outer boom, knuckle to tip), "inner" or "none". The crane's carrier and
            column are always obstacles (site boxes of the setup). Moves keep the booms clear of the
            load when a configuration allows it (:mod:`robocrane.env.load_ik`).
        clear_booms: Whether the IK looks for a configuration whose booms clear the load when the
            crane's "nearest" one does not (the second stage of :mod:`robocrane.env.load_ik`).
        load_mass: Mass of the carried container [kg] (None: the site's ``container_mass``); the load
            chart's radius for it (``crane.load_chart.max_radius``) bounds the hook's radius (DR6).
        boom_margin: The booms' distance to the load [m] that the load-aware IK keeps when it can.
        observation: "paper" (the 14 states of section 3.4) or "crane" (those and eleven states of the
            crane: the booms' distances to the load, the container's own clearance, luff, fold, extension,
            the hook and the target from the slew axis, the hook's radius over the load chart's; docs/env.md,
            "Spaces").
    """

    def __init__(self, site: LiftSite, crane: Crane, *, rope_length: float = 5.0, boom_half_width: float = 0.3,
                 lidar_range: float = 6.0, booms: str = "all", clear_booms: bool = True,
                 load_mass: float | None = None, boom_margin: float = BOOM_MARGIN_M,
                 observation: str = "paper") -> None:
        for name, value in (("rope_length", rope_length), ("boom_half_width", boom_half_width),
                            ("lidar_range", lidar_range)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise InvalidInputError(f"{name} must be a positive number of metres, got {value!r}")
        if load_mass is None:
            load_mass = float(site.container_mass)
        elif isinstance(load_mass, bool) or not isinstance(load_mass, (int, float)) or not math.isfinite(load_mass) \
                or load_mass < 0:
            raise InvalidInputError(f"load_mass must be a non-negative number of kilograms, got {load_mass!r}")
        if observation not in OBSERVATIONS:
            raise InvalidInputError(f"observation must be 'paper' or 'crane', got {observation!r}")
        if booms not in BOOM_MODES:
            raise InvalidInputError(f"booms must be one of 'inner', 'all', 'none', got {booms!r}")
        if boom_half_width >= rope_length:
            raise InvalidInputError(f"boom_half_width ({boom_half_width} m) must be below rope_length "
                                    f"({rope_length} m): the outer boom ends at the tip, above the container")
        self.site = site
        self.crane = crane
        #: the crane's geometry value (``crane.geometry``), the kernels' first argument
        self.geometry = crane.geometry
        self.rope_length = float(rope_length)
        self.boom_half_width = float(boom_half_width)
        self.lidar_range = float(lidar_range)
        self.booms = booms
        self.clear_booms = bool(clear_booms)
        self.boom_margin = float(boom_margin)
        #: the observation's kind ("paper": the 14 states of section 3.4; "crane": and the crane's eleven)
        self.observation = observation
        #: the observation's length
        self.obs_size = OBSERVATIONS[observation]
        self.size = site.container_size.copy()
        self.half = self.size / 2.0
        self.height = float(self.size[2])
        self.setup_ids = tuple(s.id for s in site.setups)
        #: mass of the carried container [kg]
        self.load_mass = float(load_mass)
        #: the load chart's radius for the load [m]: a hook farther from the slew axis is outside the working
        #: space (DR6)
        self.max_radius = float(crane.load_chart.max_radius(self.load_mass))
        #: the crane's joint velocity limits (7,) [rad/s, m/s]
        self.velocity_limits = np.array(crane.velocity_limits, dtype=np.float64)
        #: candidate luffs [rad] of the load-aware IK's second stage
        self.luff_grid = luff_grid(float(crane.limits.lower[1]), float(crane.limits.upper[1]))
        if len(self.luff_grid) > MAX_GRID:  # pragma: no cover (a luff range over 1000 deg)
            raise InvalidInputError(f"the luff range needs {len(self.luff_grid)} grid luffs, at most {MAX_GRID}")
        self.params = self._params(site)
        self.setups = self._setups(site)

    def _params(self, site: LiftSite) -> np.ndarray:
        p = records(WORLD, 1)
        r = self.boom_half_width
        a_x, a_y = self.half[0] + r, self.half[1] + r
        p["rope_length"], p["lidar_range"] = self.rope_length, self.lidar_range
        p["booms"], p["clear_booms"] = BOOM_MODES.index(self.booms), self.clear_booms
        p["half"], p["height"] = self.half, self.height
        p["boom_lo"] = (-a_x, -a_y, -self.height - r)
        p["boom_hi"] = (a_x, a_y, r)
        p["tip_height"] = self.rope_length - r
        p["ws_lo"], p["ws_hi"] = site.workspace_lo, site.workspace_hi
        p["obs_center"], p["obs_inv_scale"] = site.obs_center, 1.0 / site.obs_scale
        p["n_grid"] = len(self.luff_grid)
        p["luff_grid"][0, :len(self.luff_grid)] = self.luff_grid
        p["velocity"], p["max_radius"] = self.velocity_limits, self.max_radius
        p["boom_margin"] = self.boom_margin
        limits = self.crane.limits
        lo, hi = np.asarray(limits.lower, dtype=np.float64), np.asarray(limits.upper, dtype=np.float64)
        p["n_obs"], p["joint_lo"] = self.obs_size, lo
        p["joint_inv_span"] = np.where(hi > lo, 1.0 / np.maximum(hi - lo, 1e-300), 0.0)
        p["ext_lo"] = float(np.sum(lo[3:]))
        span = float(np.sum(hi[3:] - lo[3:]))
        p["ext_inv_span"] = 1.0 / span if span > 0.0 else 0.0
        p.flags.writeable = False
        return p

    def _setups(self, site: LiftSite) -> np.ndarray:
        count = max(len(site.merged_lo) + len(s.carrier_lo) for s in site.setups)
        out = records(setup_dtype(count), len(site.setups))
        for k, s in enumerate(site.setups):
            lo = np.concatenate([site.merged_lo, s.carrier_lo]) - self.half
            hi = np.concatenate([site.merged_hi, s.carrier_hi]) + self.half
            row = out[k]
            row["slew_axis"] = (s.base.x, s.base.y)
            row["heading"], row["cos_h"], row["sin_h"] = s.base.heading, math.cos(s.base.heading), \
                math.sin(s.base.heading)
            row["n_boxes"] = len(lo)
            row["box_lo"][:len(lo)], row["box_hi"][:len(hi)] = lo, hi
        out.flags.writeable = False
        return out

    def setup_index(self, setup_id: int) -> int:
        """Row of setup ``setup_id`` in :attr:`setups`.

        Raises:
            InvalidInputError: For an unknown id.
        """
        if setup_id not in self.setup_ids:
            raise InvalidInputError(f"site {self.site.name!r} has no setup {setup_id!r}; "
                                    f"its setups are {', '.join(map(str, self.setup_ids))}")
        return self.setup_ids.index(setup_id)

    def in_workspace(self, hook: FloatArray) -> np.ndarray:
        """Whether hooks ``(..., 3)`` [m] lie in the site's working box."""
        inside = (hook >= self.site.workspace_lo) & (hook <= self.site.workspace_hi)
        return np.asarray(inside.all(axis=-1))

    def tips_in_crane(self, k: np.ndarray, hook: FloatArray) -> FloatArray:
        """The boom tips for hooks ``(N, 3)`` [m, site] in the crane frames of setup rows ``k``, ``(N, 3)``."""
        out = np.empty((len(hook), 3))
        for i in range(len(hook)):
            out[i] = tip_in_crane(self.setups[k[i]], self.rope_length, hook[i, 0], hook[i, 1], hook[i, 2])
        return out


@njit(cache=True)
def slew_direction(setup, slew):
    """The unit vector, in the site frame, of the booms' direction at slew angle ``slew`` [rad] of ``setup``: the
    slew turned by the setup's heading."""
    c, s = math.cos(slew), math.sin(slew)
    return setup.cos_h * c - setup.sin_h * s, setup.sin_h * c + setup.cos_h * s


@njit(cache=True)
def tip_in_crane(setup, rope_length, hx, hy, hz):
    """The boom tip for the hook (hx, hy, hz) [m, site] in the crane frame of ``setup`` [m]."""
    dx, dy = hx - setup.slew_axis[0], hy - setup.slew_axis[1]
    return setup.cos_h * dx + setup.sin_h * dy, setup.cos_h * dy - setup.sin_h * dx, hz + rope_length


@njit(cache=True)
def box_clearance(setup, others_lo, others_hi, x, y, z, bound):
    """Distance [m] from the point (x, y, z) to the setup's static boxes and the boxes ``others_lo/hi (m, 3)``
    when it is below ``bound`` [m], else ``bound`` (:func:`~robocrane.env.distances.nearest_box_distance`)."""
    best = nearest_box_distance(x, y, z, setup.box_lo, setup.box_hi, setup.n_boxes, bound)
    return nearest_box_distance(x, y, z, others_lo, others_hi, others_lo.shape[0], best)


@njit(cache=True)
def clearance(world, setup, others_lo, others_hi, hx, hy, hz):
    """Distance [m] from the container under the hook (hx, hy, hz) [m] to the nearest object, 0 on contact.

    The objects: the ground, the setup's static boxes and the other containers (rows of ``others_lo``,
    ``others_hi``), all grown by the container's half size, so the container is its centre.
    """
    w = world[0]
    ground = hz - w.height  # the container's bottom height
    if ground <= 0.0:
        return 0.0
    return box_clearance(setup, others_lo, others_hi, hx, hy, hz - w.half[2], ground)


@njit(cache=True)
def boom_gaps(k, world, setup, q, hx, hy, hz):
    """Distances [m] of the inner and of the outer boom of configuration ``q`` to the container under the hook.

    ``k`` is the crane's geometry as the kinematics kernels read it (``closed_form.unpack(crane.geometry)``).

    Relative to the hook: the inner boom from the pivot to the knuckle by :func:`segment_box_distance`
    against the container grown by the booms' half width, the outer boom (from the tip, right above that
    box's top face, to the knuckle) by :func:`overhead_segment_box_distance`; each 0 up to
    :data:`CONTACT_TOL`, inf for a boom that is not counted.

    Returns:
        ``(inner, outer)`` [m].
    """
    w = world[0]
    if w.booms == 0:
        return math.inf, math.inf
    l1, l3 = k.l1, k.l3
    # the booms' direction as the hook's position takes it, so a caller that computed the hook shares its sine
    # and cosine of the slew (compiled in, LLVM computes them once)
    ux, uy = slew_direction(setup, q[0])
    radial = math.cos(q[1]) * l3
    sx, sy, sz = setup.slew_axis[0] - hx, setup.slew_axis[1] - hy, l1 - hz  # the pivot
    kx, ky, kz = ux * radial, uy * radial, math.sin(q[1]) * -l3  # pivot -> knuckle
    inner = segment_box_distance(sx, sy, sz, kx, ky, kz, w.boom_lo, w.boom_hi)
    outer = math.inf
    if w.booms == 2:
        outer = overhead_segment_box_distance(sx + kx, sy + ky, sz + kz - w.rope_length, w.boom_hi[0],
                                              w.boom_hi[1], w.tip_height)
    return (inner if inner > CONTACT_TOL else 0.0), (outer if outer > CONTACT_TOL else 0.0)


@njit(cache=True)
def boom_distance(k, world, setup, q, hx, hy, hz):
    """Distance [m] from the counted booms of configuration ``q`` to the container under the hook (inf: none):
    the lesser of :func:`boom_gaps`, 0 up to :data:`CONTACT_TOL`."""
    inner, outer = boom_gaps(k, world, setup, q, hx, hy, hz)
    return min(inner, outer)


@njit(cache=True)
def clearances(world, setups, k, others_lo, others_hi, hook, ground, out):
    """:func:`clearance` of rows ``i`` (setups ``k (N,)``, others ``(N, m, 3)``, hooks ``(N, 3)``) into ``out``.

    With ``ground`` False, the distance to the boxes only (:func:`box_clearance` of the container's centre).
    """
    for i in range(hook.shape[0]):
        setup, hx, hy, hz = setups[k[i]], hook[i, 0], hook[i, 1], hook[i, 2]
        if ground:
            out[i] = clearance(world, setup, others_lo[i], others_hi[i], hx, hy, hz)
        else:
            out[i] = box_clearance(setup, others_lo[i], others_hi[i], hx, hy, hz - world[0].half[2], math.inf)
    return out


@njit(cache=True)
def boom_distances(g, world, setups, rows, q, hook, out):
    """:func:`boom_distance` of rows ``i``: the crane's geometry ``g`` (``crane.geometry``), setup rows
    ``rows (N,)``, configurations ``(N, 7)``, hooks ``(N, 3)``."""
    k = unpack(g)
    for i in range(hook.shape[0]):
        out[i] = boom_distance(k, world, setups[rows[i]], q[i], hook[i, 0], hook[i, 1], hook[i, 2])
    return out
