"""The planar subproblem of the closed-form IK: which luff angles theta2 put the boom tip at (R, Z).

In the vertical plane of the boom (signed radius R, height Z; docs/ik.md) the inner-boom pivot is
O = (0, l1), the knuckle is K(t2) = O + l3 (cos t2, -sin t2), and the outer boom points along
v(phi) = (sin phi, cos phi) with phi = t2 + t3, so the tip is K(t2) + D v(phi), D = d4 + d5 + d6 + d7.
For a tip P and p = P - O, each t2 fixes the rest: w = p - (K(t2) - O), D = |w|, phi = angle of w.
The solutions are the 1-D family t2 in T(P), and every limit is a cosine inequality in t2:

* |w|^2 = |p|^2 + l3^2 - 2 l3 A with A = pR cos t2 - pZ sin t2 = |p| cos(t2 + gamma):
  Dmin <= |w| <= Dmax is a pair of arcs of t2 (law of cosines);
* the fold limit t3 >= a keeps P on one side of the line through K(t2) along v(t2 + a); the signed
  distance of P from that line is g = A cos a - B sin a - l3 cos a, B = pR sin t2 + pZ cos t2;
* t2 within its own window;
* the optional outer-boom window phi_lo <= phi <= phi_hi (``Crane.with_outer_boom_window``): with
  n(phi0) = (cos phi0, -sin phi0) the normal of v(phi0) towards growing phi, phi >= phi0 keeps P on one
  side of the line through K(t2) along the FIXED direction v(phi0), n . w >= 0, i.e.
  h = pR cos phi0 - pZ sin phi0 - l3 cos(t2 - phi0) >= 0 (phi <= phi0: h <= 0); equality at
  t2 = phi0 -+ acos((pR cos phi0 - pZ sin phi0) / l3).

So T(P) is a union of closed intervals whose ends are among at most 14 breakpoints (the window ends,
the two D circles, the two fold lines, the two outer-boom lines, each giving t2 = base -+ acos(...)).
T(P) is non-empty exactly when one breakpoint is feasible: the reachability test and the solver share
this one test.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from robocrane._checks import FloatArray

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

TAU = 2.0 * math.pi
#: Feasibility slack on lengths [m]: breakpoints sit on a constraint boundary up to rounding. The
#: solution is clipped into the limits afterwards, so this bounds the residual added at the boundary.
EPS_M = 1e-12
#: Feasibility slack on the luff window [rad].
EPS_RAD = 1e-13
#: acos arguments within this of +-1 are tangencies and are clipped, not dropped.
ACOS_TOL = 1e-12
#: When the current luff reaches the target with every length slack at least this [m], it is taken
#: without computing the breakpoints: the feasible set then holds an interval around it whose ends
#: the breakpoints would find (docs/ik.md). Both the scalar and the vector solver use this shortcut.
FAST_MARGIN_M = 1e-7


class PlanarLimits:
    """Per-crane constants of the planar problem (lengths [m], angles [rad]), derived once.

    Attributes:
        l1: Pivot height [m]. l3: inner-boom length [m].
        t2_lo, t2_hi: Luff window [rad]. t3_lo, t3_hi: fold window [rad].
        d_min, d_max: Total telescope extension range [m].
        fold_lines: ``(a, cos a, sin a, sign)`` per fold limit line; the constraint is
            ``sign * (A cos a - B sin a - l3 cos a) >= -EPS_M``.
        fold_all: True when every fold line must hold (window <= 180 deg), False when one suffices.
        fold_breaks: The fold angles whose lines give breakpoints (one when the window is 180 deg).
        phi_lo, phi_hi: The outer-boom window [rad] (angle theta2 + theta3 from the vertical), or None.
        outer_lines: ``(phi0, cos phi0, sin phi0, sign, l3 cos phi0, l3 sin phi0)`` per window end; the
            constraint is ``sign * (pR cos phi0 - pZ sin phi0 - l3 cos(t2 - phi0)) >= -EPS_M``.
        outer_all: True when both outer lines must hold (window <= 180 deg), False when one suffices.
        outer_breaks: ``(phi0, cos phi0, sin phi0)`` of the outer lines giving breakpoints.
    """

    def __init__(self, l1: float, l3: float, t2_lo: float, t2_hi: float, t3_lo: float, t3_hi: float,
                 d_min: float, d_max: float, phi_lo: float | None = None, phi_hi: float | None = None) -> None:
        self.l1, self.l3 = float(l1), float(l3)
        self.t2_lo, self.t2_hi, self.t3_lo, self.t3_hi = float(t2_lo), float(t2_hi), float(t3_lo), float(t3_hi)
        self.d_min, self.d_max = float(d_min), float(d_max)
        self.t2_mid = 0.5 * (self.t2_lo + self.t2_hi)
        self.t3_mid = 0.5 * (self.t3_lo + self.t3_hi)
        self.t2_full = self.t2_hi - self.t2_lo >= TAU
        width3 = self.t3_hi - self.t3_lo
        self.w2_lo = max(self.d_min - EPS_M, 0.0) ** 2
        self.w2_hi = (self.d_max + EPS_M) ** 2
        self.fast_w2_lo = (self.d_min + FAST_MARGIN_M) ** 2
        self.fast_w2_hi = (self.d_max - FAST_MARGIN_M) ** 2
        self.l3sq = self.l3 * self.l3
        lines: list[tuple[float, float, float, float]] = []
        breaks: list[float] = []
        if width3 < TAU - 1e-12:
            lines = [(self.t3_lo, math.cos(self.t3_lo), math.sin(self.t3_lo), 1.0),
                     (self.t3_hi, math.cos(self.t3_hi), math.sin(self.t3_hi), -1.0)]
            # A 180-deg window has one line: both limits are its two rays.
            breaks = [self.t3_lo] if abs(width3 - math.pi) < 1e-12 else [self.t3_lo, self.t3_hi]
        self.fold_lines = tuple(lines)
        self.fold_all = width3 <= math.pi + 1e-12
        self.fold_breaks = tuple((a, math.cos(a)) for a in breaks)
        self.phi_lo = None if phi_lo is None else float(phi_lo)
        self.phi_hi = None if phi_hi is None else float(phi_hi)
        outer: list[tuple[float, float, float, float, float, float]] = []
        outer_breaks: list[tuple[float, float, float]] = []
        self.outer_all = True
        if self.phi_lo is not None and self.phi_hi is not None:
            width = self.phi_hi - self.phi_lo
            for phi0, sign in ((self.phi_lo, 1.0), (self.phi_hi, -1.0)):
                c, s = math.cos(phi0), math.sin(phi0)
                outer.append((phi0, c, s, sign, self.l3 * c, self.l3 * s))
            # as for the fold lines: a 180-deg window is one line, both limits its two rays
            outer_breaks = [o[:3] for o in (outer[:1] if abs(width - math.pi) < 1e-12 else outer)]
            self.outer_all = width <= math.pi + 1e-12
        self.outer_lines = tuple(outer)
        self.outer_breaks = tuple(outer_breaks)
        self.n_breaks = 2 + 4 + 2 * len(breaks) + 2 * len(outer_breaks)

    def replace(self, **changes: float | None) -> PlanarLimits:
        """A copy with some limits changed (used to find which limit blocks a target)."""
        keys = ("l1", "l3", "t2_lo", "t2_hi", "t3_lo", "t3_hi", "d_min", "d_max", "phi_lo", "phi_hi")
        values = {k: getattr(self, k) for k in keys}
        values.update(changes)
        return PlanarLimits(**values)


def wrap(angle: FloatArray) -> FloatArray:
    """Angles [rad] wrapped to [-pi, pi] by ``a - 2 pi rint(a / 2 pi)`` (the scalar path uses the same)."""
    return angle - TAU * np.rint(angle / TAU)


def breakpoints(lim: PlanarLimits, p_r: FloatArray, p_z: FloatArray) -> FloatArray:
    """Candidate ends of the feasible luff set, ``(N,) -> (N, lim.n_breaks)`` [rad], NaN where absent.

    Order: window ends, Dmin -/+, Dmax -/+, each fold line -/+, then each outer-boom line -/+ (the
    scalar path keeps it). The outer-boom breakpoints exist also for a target at the pivot.
    """
    n = p_r.shape[0]
    out = np.empty((n, lim.n_breaks))
    out[:, 0] = lim.t2_lo
    out[:, 1] = lim.t2_hi
    rho2 = p_r * p_r + p_z * p_z
    rho = np.sqrt(rho2)
    gamma = np.arctan2(p_z, p_r)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / rho
        col = 2
        for d in (lim.d_min, lim.d_max):
            _pair(out, col, -gamma, (rho2 + (lim.l3sq - d * d)) * (0.5 / lim.l3) * inv)
            col += 2
        for a, cos_a in lim.fold_breaks:
            _pair(out, col, -gamma - a, (lim.l3 * cos_a) * inv)
            col += 2
    inv_l3 = 1.0 / lim.l3
    for phi0, cos_p, sin_p in lim.outer_breaks:
        _pair(out, col, phi0, (p_r * cos_p - p_z * sin_p) * inv_l3)
        col += 2
    mapped = out[:, 2:]
    mapped -= lim.t2_mid
    mapped -= TAU * np.rint(mapped / TAU)
    mapped += lim.t2_mid
    return out


def _pair(out: FloatArray, col: int, base: FloatArray | float, cos_arg: FloatArray) -> None:
    """Write ``base -+ acos(cos_arg)`` into columns ``col, col + 1``; NaN where |cos_arg| > 1."""
    bad = ~(np.abs(cos_arg) <= 1.0 + ACOS_TOL)  # also catches NaN (target at the pivot)
    half = np.arccos(np.clip(cos_arg, -1.0, 1.0))
    half[bad] = np.nan
    np.subtract(base, half, out=out[:, col])
    np.add(base, half, out=out[:, col + 1])


def feasible(lim: PlanarLimits, p_r: FloatArray, p_z: FloatArray, t2: FloatArray,
             cos_t2: FloatArray | None = None, sin_t2: FloatArray | None = None) -> np.ndarray:
    """Whether luff ``t2`` [rad] reaches ``p`` within every limit (slack EPS_M, EPS_RAD); NaN -> False.

    ``p_r``, ``p_z`` broadcast against ``t2`` (e.g. ``(N, 1)`` against ``(N, M)``).
    """
    c = np.cos(t2) if cos_t2 is None else cos_t2
    s = np.sin(t2) if sin_t2 is None else sin_t2
    a = p_r * c - p_z * s
    w2 = p_r * p_r + p_z * p_z + lim.l3sq - 2.0 * lim.l3 * a
    ok = (w2 <= lim.w2_hi) & (w2 >= lim.w2_lo)
    if not lim.t2_full:
        ok &= (t2 >= lim.t2_lo - EPS_RAD) & (t2 <= lim.t2_hi + EPS_RAD)
    if lim.fold_lines:
        b = p_r * s + p_z * c
        folds = [sign * (a * cos_a - b * sin_a - lim.l3 * cos_a) >= -EPS_M
                 for _, cos_a, sin_a, sign in lim.fold_lines]
        fold = folds[0]
        for this in folds[1:]:
            fold = fold & this if lim.fold_all else fold | this
        ok &= fold
    if lim.outer_lines:
        ok &= outer_ok(lim, p_r, p_z, c, s, -EPS_M)
    return np.asarray(ok)


def outer_ok(lim: PlanarLimits, p_r: FloatArray, p_z: FloatArray, cos_t2: FloatArray, sin_t2: FloatArray,
             margin: float) -> np.ndarray:
    """Whether the outer boom's direction lies in its window, every line's slack at least ``margin`` [m]."""
    found = None
    for _, cos_p, sin_p, sign, l3c, l3s in lim.outer_lines:
        this = sign * ((p_r * cos_p - p_z * sin_p) - (l3c * cos_t2 + l3s * sin_t2)) >= margin
        found = this if found is None else (found & this if lim.outer_all else found | this)
    return np.asarray(found)


def clear(lim: PlanarLimits, p_r: FloatArray, p_z: FloatArray, cos_t2: FloatArray, sin_t2: FloatArray) -> np.ndarray:
    """Whether the luff with these cos, sin reaches ``p`` with every length slack >= FAST_MARGIN_M (no window test)."""
    a = p_r * cos_t2 - p_z * sin_t2
    w2 = p_r * p_r + p_z * p_z + lim.l3sq - 2.0 * lim.l3 * a
    ok = (w2 <= lim.fast_w2_hi) & (w2 >= lim.fast_w2_lo)
    if lim.fold_lines:
        b = p_r * sin_t2 + p_z * cos_t2
        folds = [sign * (a * cos_a - b * sin_a - lim.l3 * cos_a) >= FAST_MARGIN_M
                 for _, cos_a, sin_a, sign in lim.fold_lines]
        fold = folds[0]
        for this in folds[1:]:
            fold = fold & this if lim.fold_all else fold | this
        ok &= fold
    if lim.outer_lines:
        ok &= outer_ok(lim, p_r, p_z, cos_t2, sin_t2, FAST_MARGIN_M)
    return np.asarray(ok)


def complete(lim: PlanarLimits, p_r: FloatArray, p_z: FloatArray, t2: FloatArray) -> tuple[FloatArray, ...]:
    """Fold angle and total extension for luff ``t2``: ``(t2, t3 [rad], D [m])``, clipped into the limits.

    Clipping only removes rounding (the caller checked feasibility), so FK stays exact to ~1e-14 m.
    """
    t2 = np.clip(t2, lim.t2_lo, lim.t2_hi)
    w_r = p_r - lim.l3 * np.cos(t2)
    w_z = p_z + lim.l3 * np.sin(t2)
    ext = np.clip(np.hypot(w_r, w_z), lim.d_min, lim.d_max)
    t3 = np.arctan2(w_r, w_z) - t2 - lim.t3_mid
    t3 = np.clip(wrap(t3) + lim.t3_mid, lim.t3_lo, lim.t3_hi)
    return t2, t3, ext


def reachable_planar(lim: PlanarLimits, r_signed: FloatArray, z: FloatArray) -> np.ndarray:
    """Exact planar workspace test for tips at signed radius ``r_signed`` and height ``z`` [m], ``(N,)``."""
    p_z = z - lim.l1
    bps = breakpoints(lim, r_signed, p_z)
    return np.asarray(feasible(lim, r_signed[:, None], p_z[:, None], bps).any(axis=1))


class IKConstants:
    """Everything the closed-form IK needs from one crane, derived once and cached on it.

    Attributes:
        lim: The planar limits.
        t1_lo, t1_hi: Slew window [rad].
        weights: ``1 / width^2`` of the slew, luff, fold and total-extension ranges: the joint metric
            that ranks the slew/over-the-top candidates (docs/ik.md).
        tele_lo, tele_span: Lower limits and strokes of d4..d7 [m], tuples.
        tele_total: Sum of the strokes [m].
    """

    def __init__(self, crane: Crane) -> None:
        lo = [float(v) for v in crane.limits.lower]
        hi = [float(v) for v in crane.limits.upper]
        window = crane.spec.outer_boom_window
        phi_lo, phi_hi = (None, None) if window is None else window
        self.lim = PlanarLimits(crane.l1, crane.l3, lo[1], hi[1], lo[2], hi[2], sum(lo[3:]), sum(hi[3:]),
                                phi_lo, phi_hi)
        self.t1_lo, self.t1_hi = lo[0], hi[0]
        widths = (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], self.lim.d_max - self.lim.d_min)
        self.weights = tuple(1.0 / (w * w) if 0.0 < w < math.inf else 1.0 for w in widths)
        self.tele_lo = tuple(lo[3:])
        self.tele_span = tuple(h - low for h, low in zip(hi[3:], lo[3:], strict=True))
        self.tele_total = sum(self.tele_span)
        self.lower, self.upper = tuple(lo), tuple(hi)
        self.names = tuple(crane.joint_names)


CACHE_ATTR = "_robocrane_closed_form_constants"


def constants(crane: Crane) -> IKConstants:
    """The cached :class:`IKConstants` of ``crane`` (computed on first use; cranes are immutable)."""
    found: IKConstants | None = crane.__dict__.get(CACHE_ATTR)
    if found is None:
        found = IKConstants(crane)
        crane.__dict__[CACHE_ATTR] = found
    return found
