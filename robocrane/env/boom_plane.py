"""Stage 2 of the load-aware IK in the booms' vertical plane: the candidate order, feasibility and contact.

Every candidate of :mod:`robocrane.env.load_ik`'s second stage keeps the boom tip and the slew plane of
stage 1 (on the same side or over the top), so all of a row's booms lie in one vertical plane through the
slew axis and the tip. In that plane, with the radial coordinate along the stage-1 slew direction and
heights relative to the pivot, the pivot is ``O = (0, 0)``, the knuckle of grid luff ``t2`` is
``K = (s l3 cos t2, -l3 sin t2)`` (``s = +1`` on the same side, ``-1`` over the top: a constant of the
column) and the tip is ``T = (p_r, p_z)``.

Feasibility is that of :func:`robocrane.kinematics.planar.feasible` written with ``w = T - K``: the total
extension is ``|w|``, and the fold line of angle ``a`` is ``g = w_R cos(t2 + a) - w_z sin(t2 + a)`` (its
``(A - l3) cos a - B sin a``; ``w_R = s w_r``), with the same slack.

Contact: the container grown by the boom half width ``r`` is an axis-aligned box centred under the hook,
so its cross-section with the plane is the rectangle ``|rho - p_r| <= H``, ``p_z - L_bottom <= z <= p_z -
L_top`` with ``H = min_a (half_a + r) / |u_a|`` over the site axes ``a = x, y`` (``u`` the plane's
horizontal direction in the site frame), ``L_top = rope - r > 0`` and ``L_bottom = rope + height + r``. A
boom of the plane meets the box exactly when it meets this rectangle:

* the outer boom ``K -> T`` (``T`` above the rectangle, inside its radial range) meets it exactly when the
  knuckle lies at least ``L_top`` below the tip and the boom crosses the rectangle's top face inside the
  radial range: ``dz >= L_top`` and ``|K_r - p_r| L_top <= H dz``, ``dz`` the tip's height above ``K``;
* the inner boom ``O -> K`` by the separating-axis test (the radial and vertical axes, the boom's normal).

Both are evaluated for the box grown and for it shrunk by :data:`CONTACT_MARGIN_M` on every axis: a boom
missing the grown box is farther than the margin from the box (its distance exceeds the world's contact
tolerance), one meeting the shrunk box meets the box (distance 0). Between the two, where the rounding of
either computation could matter, the caller decides by the exact boom distance, so a choice is that of the
exact test ``distance > CONTACT_TOL`` of :mod:`robocrane.env.world`.

The order: the grid luffs sorted by their distance to the current luff (ties: the lower first) depend on
the current luff only through the cell between consecutive midpoints of grid pairs it falls in (a tie lies
exactly on such a midpoint and belongs to the cell below), so each cell's order is tabulated once. The
midpoints are computed in floating point, so the order can differ from sorting the rounded distances only
for a current luff within a few ulps of a midpoint.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane.env.geometry import BoolArray, FloatArray
from robocrane.kinematics.planar import EPS_M, EPS_RAD, TAU, outer_ok

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.env.world import LiftWorld

__all__ = ["CONTACT_MARGIN_M", "BoomPlane", "boom_plane", "candidate_orders"]

#: Growth and shrinking of the box of the contact test [m]: far above the rounding of either computation
#: (~1e-12 m) and the world's contact tolerance (1e-9 m), far below any boom or container size.
CONTACT_MARGIN_M = 1e-6

_TINY = 1e-300  # floor of |u_a|: an axis the plane parallels gives a huge, finite half width
_CACHE_ATTR = "_robocrane_boom_plane"


def candidate_orders(grid: tuple[float, ...]) -> tuple[tuple[float, ...], tuple[tuple[int, ...], ...]]:
    """The cell breakpoints and, per cell, the grid indices by distance to a luff in it (ties: lower first).

    Breakpoint ``s`` (1-based) is the midpoint of the grid pairs ``(i, j)`` with ``i + j = s`` (``grid[s/2]``
    for even ``s``); luff ``x`` lies in cell ``bisect_left(breaks, x)``. The orders assume the evenly spaced
    grid of :func:`robocrane.env.load_ik.luff_grid`.
    """
    n = len(grid)
    breaks = tuple(grid[s // 2] if s % 2 == 0 else 0.5 * (grid[s // 2] + grid[s // 2 + 1]) for s in range(1, 2 * n - 2))
    orders = []
    for cell in range(max(2 * n - 2, 1)):
        u = 0.5 * cell + 0.25  # a luff inside the cell, in grid steps from grid[0]: no ties there
        orders.append(tuple(sorted(range(n), key=lambda i: abs(i - u))))  # noqa: B023 (used at once)
    return breaks, tuple(orders)


class BoomPlane:
    """Per-world constants of stage 2: the candidate columns, their order per cell, feasibility and contact.

    Columns ``0 .. G-1`` are the grid luffs on the same side of the slew axis, ``G .. 2G-1`` the same luffs
    over the top. Arrays of the contact test have a leading axis of two: the grown box, the shrunk box.

    Args:
        world: The world.
        margin: Growth and shrinking of the box [m] (capped at a quarter of the boom half width and of the
            tip's height above the box); any margin gives the same choices, a wider one only sends more
            candidates to the exact distance.
    """

    def __init__(self, world: LiftWorld, margin: float = CONTACT_MARGIN_M) -> None:
        k_ik = self.k_ik = world.kin.constants
        lim = self.lim = k_ik.lim
        grid = np.asarray(world.luff_grid, dtype=np.float64)
        g = self.n_grid = len(grid)
        self.width = 2 * g
        self.sign = np.repeat([1.0, -1.0], g)  # the side of each column
        luff_raw = np.tile(grid, 2)
        self.luff = np.clip(luff_raw, lim.t2_lo, lim.t2_hi)  # planar.complete's luff
        self.l3_cos, self.l3_sin = lim.l3 * np.cos(self.luff), lim.l3 * np.sin(self.luff)
        self.cos2, self.sin2 = np.cos(luff_raw), np.sin(luff_raw)
        self.window_ok = (luff_raw >= lim.t2_lo - EPS_RAD) & (luff_raw <= lim.t2_hi + EPS_RAD)
        self.check_window = not lim.t2_full and not bool(self.window_ok.all())
        self.knuckle_r = self.sign * (lim.l3 * self.cos2)  # the knuckles relative to the pivot [m]
        self.knuckle_drop = lim.l3 * self.sin2  # the pivot's height above the knuckle [m]
        # fold line g = dr f_r + dz f_z with dr = K_r - p_r, dz = p_z - K_z: (f_r, f_z, sign) per line
        self.fold_terms = tuple((-self.sign * np.cos(luff_raw + a), -np.sin(luff_raw + a), sign)
                                for a, _, _, sign in lim.fold_lines)
        breaks, orders = candidate_orders(world.luff_grid)
        self.breaks, self.breaks_arr = breaks, np.asarray(breaks, dtype=np.float64)
        self.col_order = tuple(o + tuple(g + i for i in o) for o in orders)  # per cell: position -> column
        self.col_order_arr = np.asarray(self.col_order, dtype=np.intp)
        self.rank = np.empty_like(self.col_order_arr)  # per cell: column -> position
        np.put_along_axis(self.rank, self.col_order_arr, np.arange(self.width)[None, :], axis=1)
        self.slew_full = k_ik.t1_hi - k_ik.t1_lo >= TAU  # every over-the-top slew lies in the window
        self.tele_lo = np.asarray(k_ik.tele_lo, dtype=np.float64)
        self.tele_span = np.asarray(k_ik.tele_span, dtype=np.float64)
        self.tele_head = self.tele_span[:-1]  # the strokes taken before telescopes 2..4
        self._contact_constants(world, margin)
        self._scalar_constants()

    def _contact_constants(self, world: LiftWorld, margin: float) -> None:
        r = world.boom_half_width
        margin = min(margin, 0.25 * r, 0.25 * (world.rope_length - r))
        self.margins = (margin, -margin)  # [0]: the grown box, [1]: the shrunk box
        self.heading = np.array([s.base.heading for s in world.site.setups], dtype=np.float64)
        self.heading_scalar = self.heading.tolist()
        hx, hy = float(world.half[0]), float(world.half[1])
        self.reach_xy = tuple((hx + r + m, hy + r + m) for m in self.margins)
        self.reach = np.array(self.reach_xy)[:, :, None]  # (2 boxes, 2 axes, 1)
        drops = [(world.rope_length - r - m, world.rope_length + world.height + r + m) for m in self.margins]
        self.drops = tuple((top, 0.5 * (top + bottom), 0.5 * (bottom - top)) for top, bottom in drops)
        self.top_drop = np.array([[[d[0]]] for d in self.drops])  # (2, 1, 1): the tip's height above the top
        self.mid_drop = np.array([[[d[1]]] for d in self.drops])  # ... above the rectangle's centre
        half_z = np.array([[[d[2]]] for d in self.drops])  # the rectangle's half height
        knuckle_z = -self.knuckle_drop
        self.inner_mid_r, self.inner_half_r = 0.5 * self.knuckle_r, 0.5 * np.abs(self.knuckle_r)
        self.inner_mid_z = 0.5 * knuckle_z
        self.inner_reach_z = half_z + 0.5 * np.abs(knuckle_z)  # (2, 1, 2G)
        self.normal_r, self.normal_z = -knuckle_z, self.knuckle_r
        self.abs_normal_r = np.abs(self.normal_r)
        self.abs_nz_half = np.abs(self.normal_z) * half_z  # (2, 1, 2G)
        self.outer = world.booms == "all"
        self.inner = world.booms in ("all", "inner")

    def _scalar_constants(self) -> None:
        def col(a: np.ndarray) -> list[float]:
            return [float(v) for v in a]

        # the fold lines with their sign folded in: sign * g >= -EPS_M holds exactly when the old test does
        # (negating a sum of products is exact), so one comparison serves both signs
        folds = [[(f, z) if sign > 0 else (-f, -z) for f, z in zip(col(f_r), col(f_z), strict=True)]
                 for f_r, f_z, sign in self.fold_terms]
        self.scalar_columns: tuple[tuple[Any, ...], ...] = tuple(zip(
            col(self.knuckle_r), col(self.knuckle_drop),
            [tuple(f[j] for f in folds) for j in range(self.width)], self.window_ok.tolist(),
            col(self.inner_mid_r), col(self.inner_half_r), col(self.inner_mid_z), col(self.normal_r),
            col(self.normal_z), col(self.abs_normal_r), col(self.abs_nz_half[0, 0]), col(self.abs_nz_half[1, 0]),
            col(self.inner_reach_z[0, 0]), col(self.inner_reach_z[1, 0]),
            zip(col(self.sign), col(self.luff), col(self.l3_cos), col(self.l3_sin), range(self.width), strict=True),
            strict=True))
        g = self.n_grid
        #: per cell: the same-side and the over-the-top columns' constants, each part in the cell's order
        self.scalar_walk = tuple((tuple(self.scalar_columns[c] for c in order[:g]),
                                  tuple(self.scalar_columns[c] for c in order[g:])) for order in self.col_order)
        lim = self.lim
        (top0, mid0, _), (top1, mid1, _) = self.drops
        self.scalar_tests = (lim.w2_lo, lim.w2_hi, bool(lim.fold_all), self.check_window, bool(lim.outer_lines),
                             self.outer, self.inner, top0, mid0, top1, mid1)
        self.scalar_trig = tuple(zip(col(self.cos2), col(self.sin2), strict=True))
        k_ik = self.k_ik
        if len(k_ik.tele_lo) != 4:  # pragma: no cover (the crane model has four telescopes)
            raise ValueError("the scalar search assumes four telescopes")
        self.scalar_luff = (lim.l1, lim.t2_lo, lim.t2_hi)
        self.scalar_config = (lim.d_min, lim.d_max, lim.t3_mid, lim.t3_lo, lim.t3_hi,
                              *(v for pair in zip(k_ik.tele_lo, k_ik.tele_span, strict=True) for v in pair))

    # -- many rows ------------------------------------------------------------------------------
    def classify(self, k: np.ndarray, t1: FloatArray, p_r: FloatArray, p_z: FloatArray,
                 other_ok: BoolArray | None) -> tuple[BoolArray, BoolArray]:
        """Feasibility ``(m, 2G)`` of every column, and whether its booms meet the grown / shrunk box ``(2, m, 2G)``.

        Args:
            k: Setup rows ``(m,)``.
            t1: Stage-1 slews ``(m,)`` [rad].
            p_r: Signed radii of the tips along the stage-1 slew ``(m,)`` [m].
            p_z: Tip heights above the pivot ``(m,)`` [m].
            other_ok: Whether the over-the-top slew is within its window ``(m,)`` (None: everywhere).
        """
        lim = self.lim
        pr, pz = p_r[:, None], p_z[:, None]
        dr = self.knuckle_r - pr  # knuckle minus tip, radially [m]
        dz = self.knuckle_drop + pz  # the tip's height above the knuckle [m]
        w2 = dr * dr
        w2 += dz * dz
        feas = (w2 <= lim.w2_hi) & (w2 >= lim.w2_lo)
        fold = None
        for f_r, f_z, sign in self.fold_terms:
            g = dr * f_r
            g += dz * f_z
            this = g >= -EPS_M if sign > 0 else g <= EPS_M  # sign * g >= -EPS_M, sign = +-1
            fold = this if fold is None else (fold & this if self.lim.fold_all else fold | this)
        if fold is not None:
            feas &= fold
        if self.check_window:
            feas &= self.window_ok
        if lim.outer_lines:
            feas &= outer_ok(lim, pr * self.sign, pz, self.cos2, self.sin2, -EPS_M)
        if other_ok is not None:
            feas[:, self.n_grid:] &= other_ok[:, None]
        h = self.half_widths(k, t1)[:, :, None]
        if self.outer:
            hit = (dz >= self.top_drop) & (np.abs(dr) * self.top_drop <= h * dz)
        else:
            hit = np.zeros((2, len(p_r), self.width), dtype=bool)
        if self.inner:
            centre_z = pz - self.mid_drop  # (2, m, 1): the rectangle's centre above the pivot
            inner = np.abs(pr - self.inner_mid_r) <= h + self.inner_half_r
            inner &= np.abs(centre_z - self.inner_mid_z) <= self.inner_reach_z
            across = self.normal_r * pr
            across = across + self.normal_z * centre_z
            inner &= np.abs(across) <= self.abs_normal_r * h + self.abs_nz_half
            hit |= inner
        return feas, hit

    def half_widths(self, k: np.ndarray, t1: FloatArray) -> FloatArray:
        """``H`` of the grown and the shrunk box per row, ``(2, m)`` [m] (huge along an axis the plane parallels)."""
        angle = self.heading[k] + t1
        trig = np.empty((2, len(t1)))
        np.cos(angle, out=trig[0])
        np.sin(angle, out=trig[1])
        np.abs(trig, out=trig)
        np.maximum(trig, _TINY, out=trig)
        half = self.reach / trig  # (2 boxes, 2 axes, m)
        out: FloatArray = np.minimum(half[:, 0], half[:, 1])
        return out

    # -- one row --------------------------------------------------------------------------------
    def half_widths_scalar(self, k: int, t1: float) -> tuple[float, float]:
        """:meth:`half_widths` of one row (plain floats)."""
        angle = self.heading_scalar[k] + t1
        ux, uy = max(abs(math.cos(angle)), _TINY), max(abs(math.sin(angle)), _TINY)
        (rx0, ry0), (rx1, ry1) = self.reach_xy
        return min(rx0 / ux, ry0 / uy), min(rx1 / ux, ry1 / uy)

    def _outer_ok_scalar(self, col: int, p_r: float, p_z: float) -> bool:
        """The outer-boom window of :func:`robocrane.kinematics.planar.outer_ok` for one column."""
        lim = self.lim
        radius = p_r * self.scalar_columns[col][14][0]
        c, s = self.scalar_trig[col]
        outs = [sign * ((radius * cos_p - p_z * sin_p) - (l3c * c + l3s * s)) >= -EPS_M
                for _, cos_p, sin_p, sign, l3c, l3s in lim.outer_lines]
        return all(outs) if lim.outer_all else any(outs)


def boom_plane(world: LiftWorld, margin: float | None = None) -> BoomPlane:
    """The :class:`BoomPlane` of ``world`` (built on first use, kept on the world: worlds do not change).

    ``margin`` [m] rebuilds it with that margin (kept for the world's later moves).
    """
    found: BoomPlane | None = world.__dict__.get(_CACHE_ATTR)
    if found is None or margin is not None:
        found = BoomPlane(world) if margin is None else BoomPlane(world, margin)
        world.__dict__[_CACHE_ATTR] = found
    return found
