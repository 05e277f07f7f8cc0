"""What depends only on the site, the crane and the load: precomputed once, shared by every environment.

:class:`LiftWorld` holds, per setup, the static obstacles (the site's merged boxes and the crane's own
carrier) grown by the container's half size, so the clearance of the container is a point-to-box
distance; the base pose as cosine and sine; and the crane's kinematics. It evaluates the clearance, the
boom check and the site-to-crane conversion for one environment (plain Python floats) and for many
(numpy arrays); the two give the same numbers.

The load model: the hook sits ``rope_length`` below the boom tip and the container hangs from it, its top
face centred on the hook; the container is a box of the site's container size aligned with the site
axes (the load rotator, joints 8 and 9, holds its yaw). The rope is not checked on its own: every
obstacle stands on the ground, so an obstacle reaching the rope above the container's top also covers
the container below it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from robocrane.env._kinematics import CraneKinematics
from robocrane.env.geometry import BoolArray, FloatArray, points_boxes_min_distance
from robocrane.env.load_ik import luff_grid
from robocrane.env.segment_distance import (
    overhead_bound,
    overhead_segment_box_distance_scalar,
    overhead_segment_box_gap,
    segment_box_distance_axis_major,
    segment_box_distance_scalar,
    segment_box_gap,
)
from robocrane.env.sites import LiftSite
from robocrane.errors import InvalidInputError

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["BOOM_MODES", "MIN_START_DISTANCE", "LiftWorld"]

_FAR = 1.0e6  # corner of the padding box: farther than any lidar range

#: Smallest start-to-target distance of a scenario [m]; it bounds the distance ratio (state 5).
MIN_START_DISTANCE = 1.0

#: Boom-to-load distances up to this [m] count as contact: the scalar and the batched distance differ by
#: rounding (about 1e-15 m), and both must call the same poses a collision.
CONTACT_TOL = 1e-9

#: Values of ``LiftWorld(booms=...)``.
BOOM_MODES = ("inner", "all", "none")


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
    """

    def __init__(self, site: LiftSite, crane: Crane, *, rope_length: float = 5.0, boom_half_width: float = 0.3,
                 lidar_range: float = 6.0, booms: str = "all", clear_booms: bool = True) -> None:
        for name, value in (("rope_length", rope_length), ("boom_half_width", boom_half_width),
                            ("lidar_range", lidar_range)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise InvalidInputError(f"{name} must be a positive number of metres, got {value!r}")
        if booms not in BOOM_MODES:
            raise InvalidInputError(f"booms must be one of {', '.join(map(repr, BOOM_MODES))}, got {booms!r}")
        if boom_half_width >= rope_length:
            raise InvalidInputError(f"boom_half_width ({boom_half_width} m) must be below rope_length "
                                    f"({rope_length} m): the outer boom ends at the tip, above the container")
        self.site = site
        self.crane = crane
        self.kin = CraneKinematics(crane)
        #: candidate luffs [rad] of the load-aware IK's second stage (robocrane.env.load_ik)
        self.luff_grid = luff_grid(float(crane.limits.lower[1]), float(crane.limits.upper[1]))
        self.rope_length = float(rope_length)
        self.boom_half_width = float(boom_half_width)
        self.lidar_range = float(lidar_range)
        self.booms = booms
        self.clear_booms = bool(clear_booms)
        self.size = site.container_size.copy()
        self.half = self.size / 2.0
        self.height = float(self.size[2])
        self._half_xy = (float(self.half[0]), float(self.half[1]))
        self._half_z = float(self.half[2])
        self.setup_ids = tuple(s.id for s in site.setups)
        setups = site.setups
        self.base_xy = np.array([[s.base.x, s.base.y] for s in setups])
        self.cos_h = np.array([math.cos(s.base.heading) for s in setups])
        self.sin_h = np.array([math.sin(s.base.heading) for s in setups])
        self.heading = np.array([s.base.heading for s in setups])
        self._heading = self.heading.tolist()
        self._base_scalar = [tuple(row) for row in self.base_xy.tolist()]
        self._cos_sin = list(zip(self.cos_h.tolist(), self.sin_h.tolist(), strict=True))
        count = max(len(site.merged_lo) + len(s.carrier_lo) for s in setups)
        # axis-major (setup, axis, box): the distance loops run over contiguous boxes
        self.static_lo = np.full((len(setups), 3, count), _FAR)
        self.static_hi = np.full((len(setups), 3, count), _FAR)
        self._static_scalar: list[tuple[tuple[float, ...], ...]] = []
        for k, s in enumerate(setups):
            lo = np.concatenate([site.merged_lo, s.carrier_lo]) - self.half
            hi = np.concatenate([site.merged_hi, s.carrier_hi]) + self.half
            self.static_lo[k, :, :len(lo)] = lo.T
            self.static_hi[k, :, :len(hi)] = hi.T
            self._static_scalar.append(tuple(tuple(a + b) for a, b in zip(lo.tolist(), hi.tolist(), strict=True)))
        # the container grown by the booms' half width, relative to the hook: [-a, a] x [-a, a] x [-height - r, r]
        r = self.boom_half_width
        self._boom_a = (self._half_xy[0] + r, self._half_xy[1] + r)
        self._boom_lo = (-self._boom_a[0], -self._boom_a[1], -self.height - r)
        self._boom_hi = (self._boom_a[0], self._boom_a[1], r)
        self._boom_bounds = np.array([self._boom_lo, self._boom_hi]).reshape(2, 3, 1)
        self._tip_height = self.rope_length - r  # the boom tip above the grown container's top face
        self._overhead = overhead_bound(*self._boom_a, self._tip_height)
        self.ws_lo = tuple(site.workspace_lo.tolist())
        self.ws_hi = tuple(site.workspace_hi.tolist())

    def setup_index(self, setup_id: int) -> int:
        """Row of setup ``setup_id`` in the per-setup arrays.

        Raises:
            InvalidInputError: For an unknown id.
        """
        if setup_id not in self.setup_ids:
            raise InvalidInputError(f"site {self.site.name!r} has no setup {setup_id!r}; "
                                    f"its setups are {', '.join(map(str, self.setup_ids))}")
        return self.setup_ids.index(setup_id)

    # -- one environment -----------------------------------------------------------------------
    def tip_in_crane(self, k: int, hx: float, hy: float, hz: float) -> tuple[float, float, float]:
        """The boom tip for hook (hx, hy, hz) [m, site] in the crane frame of setup row ``k``."""
        bx, by = self._base_scalar[k]
        dx, dy = hx - bx, hy - by
        c, s = self._cos_sin[k]
        return c * dx + s * dy, c * dy - s * dx, hz + self.rope_length

    def in_workspace(self, hx: float, hy: float, hz: float) -> bool:
        """Whether the hook lies in the site's working box."""
        lo, hi = self.ws_lo, self.ws_hi
        return lo[0] <= hx <= hi[0] and lo[1] <= hy <= hi[1] and lo[2] <= hz <= hi[2]

    def clearance(self, k: int, others: tuple[tuple[float, ...], ...], hx: float, hy: float, hz: float) -> float:
        """Distance [m] from the container under hook (hx, hy, hz) to the nearest object, 0 on contact.

        Args:
            k: Setup row.
            others: The other containers as grown boxes ``(x_lo, y_lo, z_lo, x_hi, y_hi, z_hi)``.
            hx: Hook x [m, site].
            hy: Hook y [m, site].
            hz: Hook z [m, site].
        """
        cz = hz - self._half_z
        best = hz - self.height  # the ground: the container's bottom height
        if best <= 0.0:
            return 0.0
        best_sq = best * best
        for x0, y0, z0, x1, y1, z1 in self._static_scalar[k] + others:
            # conditional expressions, not max(): this loop is the single environment's hot path
            g = x0 - hx if hx < x0 else (hx - x1 if hx > x1 else 0.0)
            sq = g * g
            if sq >= best_sq:
                continue
            g = y0 - hy if hy < y0 else (hy - y1 if hy > y1 else 0.0)
            sq += g * g
            if sq >= best_sq:
                continue
            g = z0 - cz if cz < z0 else (cz - z1 if cz > z1 else 0.0)
            sq += g * g
            if sq < best_sq:
                if sq == 0.0:
                    return 0.0
                best_sq = sq
        return math.sqrt(best_sq)

    def boom_distance(self, k: int, q: tuple[float, ...], hx: float, hy: float, hz: float) -> float:
        """Distance [m] from the counted booms of ``q`` to the container under the hook (inf for "none").

        Computed relative to the hook, as :meth:`boom_distance_batch` (the same formulas).
        """
        if self.booms == "none":
            return math.inf
        bx, by = self._base_scalar[k]
        l1, l3 = self.kin.l1, self.kin.l3
        slew = q[0] + self._heading[k]  # the booms' direction in the site frame [rad]
        radial = math.cos(q[1]) * l3
        sx, sy, sz = bx - hx, by - hy, l1 - hz  # the pivot
        kx, ky, kz = sx + math.cos(slew) * radial, sy + math.sin(slew) * radial, sz + math.sin(q[1]) * -l3
        best = segment_box_distance_scalar((sx, sy, sz), (kx, ky, kz), self._boom_lo, self._boom_hi)
        if self.booms == "all":
            ax, ay = self._boom_a
            best = min(best, overhead_segment_box_distance_scalar(kx, ky, kz - self.rope_length, ax, ay,
                                                                  self._tip_height))
        return best if best > CONTACT_TOL else 0.0

    def grown_container(self, center: FloatArray) -> tuple[float, ...]:
        """A container at ``center`` grown by the carried container's half size (for :meth:`clearance`)."""
        lo = center - self.size
        hi = center + self.size
        return tuple(lo.tolist() + hi.tolist())

    # -- many environments ---------------------------------------------------------------------
    def tips_in_crane(self, k: np.ndarray, hook: FloatArray) -> FloatArray:
        """Batched :meth:`tip_in_crane`: setup rows ``(N,)`` and hooks ``(N, 3)`` -> tips ``(N, 3)``."""
        dx = hook[:, 0] - self.base_xy[k, 0]
        dy = hook[:, 1] - self.base_xy[k, 1]
        c, s = self.cos_h[k], self.sin_h[k]
        out = np.empty_like(hook)
        out[:, 0] = c * dx + s * dy
        out[:, 1] = c * dy - s * dx
        out[:, 2] = hook[:, 2] + self.rope_length
        return out

    def in_workspace_batch(self, hook: FloatArray) -> BoolArray:
        """Batched :meth:`in_workspace`."""
        inside = np.all((hook >= self.site.workspace_lo) & (hook <= self.site.workspace_hi), axis=1)
        return np.asarray(inside)

    def clearance_batch(self, box_lo: FloatArray, box_hi: FloatArray, hook: FloatArray) -> FloatArray:
        """Batched :meth:`clearance` against per-environment grown boxes ``(N, 3, M)`` and the ground."""
        return self.clearance_axis_major(box_lo.transpose(1, 2, 0), box_hi.transpose(1, 2, 0), hook)

    def clearance_axis_major(self, lo_t: FloatArray, hi_t: FloatArray, hook: FloatArray) -> FloatArray:
        """:meth:`clearance_batch` with the grown boxes axis-major, ``(3, M, N)`` (the vector step's layout)."""
        ground = np.maximum(hook[:, 2] - self.height, 0.0)
        out: FloatArray = np.minimum(self._box_clearance(lo_t, hi_t, hook), ground)
        return out

    def box_clearance_batch(self, box_lo: FloatArray, box_hi: FloatArray, hook: FloatArray) -> FloatArray:
        """Distance [m] from the containers under ``hook`` ``(N, 3)`` to the nearest grown box (not the ground).

        Args:
            box_lo: Lower corners, axis-major ``(N, 3, M)`` [m] (as :attr:`static_lo`).
            box_hi: Upper corners ``(N, 3, M)`` [m].
            hook: Hook positions ``(N, 3)`` [m].
        """
        return self._box_clearance(box_lo.transpose(1, 2, 0), box_hi.transpose(1, 2, 0), hook)

    def _box_clearance(self, lo_t: FloatArray, hi_t: FloatArray, hook: FloatArray) -> FloatArray:
        centre = hook.T.copy()  # a copy: a single environment's hook must not change
        centre[2] -= self.half[2]
        return points_boxes_min_distance(centre, lo_t, hi_t)

    @staticmethod
    def grown_others(others: FloatArray, size: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Containers at centres ``(N, K, 3)`` grown by the carried one's half size, axis-major ``(N, 3, K)``."""
        return (others - size).transpose(0, 2, 1), (others + size).transpose(0, 2, 1)

    def boom_distance_batch(self, k: np.ndarray, q: FloatArray, hook: FloatArray,
                            base: FloatArray | None = None) -> FloatArray:
        """Batched :meth:`boom_distance`: ``(N,)`` [m]; ``base`` is ``base_xy[k]`` when the caller has it.

        Relative to the hook: the inner boom by the batched segment-to-box gap, the outer boom (from the
        tip, right above the grown container's top face, to the knuckle) by its closed form
        (:mod:`robocrane.env.segment_distance`); the two gaps share one norm.
        """
        if self.booms == "none":
            return np.full(len(hook), np.inf)
        pivot, step = self._inner_boom(k, q, hook, base)
        if self.booms == "inner":
            out = segment_box_distance_axis_major(pivot, step, self._boom_bounds)
        else:
            gap = np.empty((2, 3, len(hook)))
            segment_box_gap(pivot, step, self._boom_bounds, out=gap[0])
            offset = pivot + step  # the knuckle ...
            offset[2] -= self.rope_length  # ... from the tip
            overhead_segment_box_gap(offset, self._overhead, out=gap[1])
            gap *= gap
            sq = gap[:, 0] + gap[:, 1]
            sq += gap[:, 2]
            out = np.sqrt(np.minimum(sq[0], sq[1], out=sq[0]), out=sq[0])
        out[out <= CONTACT_TOL] = 0.0
        return out

    def _inner_boom(self, k: np.ndarray, q: FloatArray, hook: FloatArray,
                    base: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        """The pivots relative to the hooks and the inner booms (knuckle minus pivot), axis-major ``(3, N)`` [m]."""
        n = len(hook)
        if base is None:
            base = self.base_xy[k]
        angle = np.empty((2, n))  # the slew in the site frame, the luff [rad]
        np.add(q[:, 0], self.heading[k], out=angle[0])
        angle[1] = q[:, 1]
        trig = np.empty((2, 2, n))
        np.cos(angle, out=trig[0])
        np.sin(angle, out=trig[1])
        pivot = np.empty((3, n))
        np.subtract(base.T, hook[:, :2].T, out=pivot[:2])
        np.subtract(self.kin.l1, hook[:, 2], out=pivot[2])
        step = np.empty((3, n))
        radial = trig[0, 1] * self.kin.l3
        np.multiply(trig[:, 0], radial, out=step[:2])
        np.multiply(trig[1, 1], -self.kin.l3, out=step[2])
        return pivot, step
