"""The boundary of the reachable (signed R, Z) region as arcs and segments, for nearest points and plots.

The region is the sector S(t2) = {K(t2) + D v(t2 + t3)} swept by rotating about the pivot O as the
luff runs over its window (S(t2) is S(0) turned by t2 about O). The boundary of a rotation sweep lies
on the boundaries of the first and last sectors (arcs of radius Dmin and Dmax about the knuckle and
the fold-limit segments at t2 = t2_lo, t2_hi) and on the circles about O traced by the points of the
sector boundary where the distance from O is extremal (the four corners, the points in line with the
inner boom, t3 = +-90 deg, and the feet of the perpendiculars from O on the fold-limit segments).
Every point of these curves is reachable, so for a target outside the region the nearest reachable
point is the nearest point on them: a closed-form minimum over about twenty curves.

With an outer-boom window the sector is cut by lines of fixed direction v(phi0), which do not turn with
t2. The candidate curves then also hold those window segments at the luff ends, at the luffs where the
knuckle moves along v(phi0) (t2 = phi0, phi0 - 180 deg: the segment is its own envelope), and where
the sector shrinks to one ray (t2 = phi0 - fold limit); and the circles of radius l3 about
O + D v(phi0) that its corners trace. Not every point of this superset is reachable: it is cut at its
crossings and only the pieces with the region on exactly one side are kept (:func:`boundary_pieces`),
for the nearest points as for the plots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robocrane._checks import FloatArray
from robocrane.kinematics.geometry import TAU


class Planar:
    """The planar limits of a crane's geometry value (``crane.geometry``) as Python floats, read by name."""

    def __init__(self, geometry: np.ndarray) -> None:
        g = geometry[0]
        self.geometry = geometry
        self.l1, self.l3 = float(g["l1"]), float(g["l3"])
        self.t2_lo, self.t2_hi = float(g["lower"][1]), float(g["upper"][1])
        self.t3_lo, self.t3_hi = float(g["lower"][2]), float(g["upper"][2])
        self.t2_mid, self.t3_mid = float(g["t2_mid"]), float(g["t3_mid"])
        self.d_min, self.d_max = float(g["d_min"]), float(g["d_max"])
        self.t2_full = bool(g["t2_full"])
        self.fold_limited = int(g["n_fold"]) > 0
        self.outer_phis = tuple(float(v) for v in g["outer_phi"][:int(g["n_outer"])])


@dataclass(frozen=True)
class Curves:
    """Boundary candidates in the (R, Z) plane [m]: arcs (v-angles from +Z towards +R) and segments.

    Attributes:
        centers: ``(A, 2)`` arc centres. radii: ``(A,)``. starts: ``(A,)`` first v-angle [rad].
        sweeps: ``(A,)`` angular extent in [0, 2 pi] [rad].
        seg_starts: ``(S, 2)`` segment start points. seg_ends: ``(S, 2)`` segment end points.
    """

    centers: FloatArray
    radii: FloatArray
    starts: FloatArray
    sweeps: FloatArray
    seg_starts: FloatArray
    seg_ends: FloatArray


def _v(angle: float) -> tuple[float, float]:
    return math.sin(angle), math.cos(angle)


def boundary_curves(lim: Planar) -> Curves:
    """The arcs and segments that contain the boundary of the reachable (R, Z) region."""
    arcs: list[tuple[float, float, float, float, float]] = []
    segs: list[tuple[float, float, float, float]] = []
    fold_limited = lim.fold_limited
    width3 = lim.t3_hi - lim.t3_lo if fold_limited else TAU
    if not lim.t2_full:
        for t2 in (lim.t2_lo, lim.t2_hi):
            kr, kz = lim.l3 * math.cos(t2), lim.l1 - lim.l3 * math.sin(t2)
            for d in (lim.d_min, lim.d_max):
                arcs.append((kr, kz, d, t2 + lim.t3_lo if fold_limited else 0.0, width3))
            if fold_limited:
                for a in (lim.t3_lo, lim.t3_hi):
                    sr, sz = _v(t2 + a)
                    segs.append((kr + lim.d_min * sr, kz + lim.d_min * sz, kr + lim.d_max * sr, kz + lim.d_max * sz))
    sweep2 = min(lim.t2_hi - lim.t2_lo, TAU)
    for a, d in _extremal_points(lim):
        br, bz = lim.l3 + d * math.sin(a), d * math.cos(a)  # relative to O at t2 = 0
        arcs.append((0.0, lim.l1, math.hypot(br, bz), math.atan2(br, bz) + lim.t2_lo, sweep2))
    if lim.outer_phis:
        _window_curves(lim, arcs, segs)
    arc = np.array(arcs, dtype=np.float64).reshape(-1, 5)
    seg = np.array(segs, dtype=np.float64).reshape(-1, 4)
    return Curves(arc[:, :2].copy(), arc[:, 2].copy(), arc[:, 3].copy(), arc[:, 4].copy(),
                  seg[:, :2].copy(), seg[:, 2:].copy())


def _window_curves(lim: Planar, arcs: list[tuple[float, float, float, float, float]],
                   segs: list[tuple[float, float, float, float]]) -> None:
    """Append the outer-boom window's candidate curves (module docstring) to ``arcs`` and ``segs``."""
    sweep2 = min(lim.t2_hi - lim.t2_lo, TAU)
    for phi0 in lim.outer_phis:
        sr, sz = _v(phi0)
        luffs = [] if lim.t2_full else [lim.t2_lo, lim.t2_hi]
        luffs += [phi0, phi0 - math.pi] + [phi0 - a for a in ((lim.t3_lo, lim.t3_hi) if lim.fold_limited else ())]
        for t2 in luffs:
            t2 = lim.t2_mid + float(wrap_scalar(t2 - lim.t2_mid))
            if lim.t2_full or lim.t2_lo - 1e-12 <= t2 <= lim.t2_hi + 1e-12:
                kr, kz = lim.l3 * math.cos(t2), lim.l1 - lim.l3 * math.sin(t2)
                segs.append((kr + lim.d_min * sr, kz + lim.d_min * sz, kr + lim.d_max * sr, kz + lim.d_max * sz))
        for d in (lim.d_min, lim.d_max):
            arcs.append((d * sr, lim.l1 + d * sz, lim.l3, lim.t2_lo + 0.5 * math.pi, sweep2))


def wrap_scalar(angle: float) -> float:
    """``angle`` [rad] wrapped to [-pi, pi]."""
    return angle - TAU * round(angle / TAU)


def _extremal_points(lim: Planar) -> list[tuple[float, float]]:
    """(t3, D) of the sector-boundary points whose distance from the pivot is extremal."""
    out: list[tuple[float, float]] = []
    if lim.fold_limited:
        out += [(a, d) for a in (lim.t3_lo, lim.t3_hi) for d in (lim.d_min, lim.d_max)]
        for a in (lim.t3_lo, lim.t3_hi):
            foot = -lim.l3 * math.sin(a)
            if lim.d_min < foot < lim.d_max:
                out.append((a, foot))
    for inline in (0.5 * math.pi, -0.5 * math.pi):
        a = lim.t3_mid + (inline - lim.t3_mid) - TAU * round((inline - lim.t3_mid) / TAU)
        if not lim.fold_limited or lim.t3_lo <= a <= lim.t3_hi:
            out += [(a, lim.d_min), (a, lim.d_max)]
    return out


# -- boundary polylines (for plots) ------------------------------------------------------------
def boundary_polylines(lim: Planar, step_m: float = 0.05) -> list[FloatArray]:
    """The boundary of the reachable (signed R, Z) region as chained polylines ``(M, 2)`` [m].

    Each candidate curve is cut at its crossings with the others; a piece is boundary when exactly
    one side of it (1e-6 m off its midpoint) is reachable by the exact test. Closed loops repeat their
    first point at the end.
    """
    keep = [_sample(c, a, b, step_m) for c, a, b in boundary_pieces(lim)]
    return _chain(keep)


Piece = tuple[tuple[str, tuple[float, ...]], float, float]


def boundary_pieces(lim: Planar) -> list[Piece]:
    """The candidate curves cut at their crossings, kept where exactly one side (1e-6 m off) is reachable."""
    curves = _curve_list(boundary_curves(lim))
    pieces: list[Piece] = []
    for i, curve in enumerate(curves):
        cuts = {0.0, 1.0}
        for j, other in enumerate(curves):
            if i != j:
                for point in _crossings(curve, other) + [_at(other, 0.0), _at(other, 1.0)]:
                    s, dist = _param(curve, point)
                    if dist < 1e-9:
                        cuts.add(s)
        ordered = sorted(cuts)
        pieces += [(curve, a, b) for a, b in zip(ordered, ordered[1:], strict=False) if _length(curve, a, b) > 1e-9]
    if not pieces:
        return []
    mids = np.array([_at(c, 0.5 * (a + b)) for c, a, b in pieces])
    normals = np.array([_normal(c, 0.5 * (a + b)) for c, a, b in pieces])
    outer = mids + 1e-6 * normals
    inner = mids - 1e-6 * normals
    on_out = reachable_rz(lim.geometry, outer[:, 0], outer[:, 1])
    on_in = reachable_rz(lim.geometry, inner[:, 0], inner[:, 1])
    return [piece for piece, o, n in zip(pieces, on_out, on_in, strict=True) if o != n]


def pieces_as_curves(pieces: list[Piece]) -> Curves:
    """Boundary pieces as :class:`Curves` (sub-arcs and sub-segments), for the nearest-point search."""
    arcs, segs = [], []
    for (kind, g), a, b in pieces:
        if kind == "arc":
            arcs.append((g[0], g[1], g[2], g[3] + a * g[4], (b - a) * g[4]))
        else:
            segs.append(_at((kind, g), a) + _at((kind, g), b))
    arc = np.array(arcs, dtype=np.float64).reshape(-1, 5)
    seg = np.array(segs, dtype=np.float64).reshape(-1, 4)
    return Curves(arc[:, :2].copy(), arc[:, 2].copy(), arc[:, 3].copy(), arc[:, 4].copy(),
                  seg[:, :2].copy(), seg[:, 2:].copy())


def _curve_list(curves: Curves) -> list[tuple[str, tuple[float, ...]]]:
    out: list[tuple[str, tuple[float, ...]]] = []
    for c, rad, start, sweep in zip(curves.centers, curves.radii, curves.starts, curves.sweeps, strict=True):
        item = ("arc", (float(c[0]), float(c[1]), float(rad), float(start), float(sweep)))
        if rad > 1e-12 and sweep > 0 and all(max(abs(u - v) for u, v in zip(item[1], o[1], strict=True)) > 1e-12
                                             for o in out):
            out.append(item)
    for p0, p1 in zip(curves.seg_starts, curves.seg_ends, strict=True):
        out.append(("seg", (float(p0[0]), float(p0[1]), float(p1[0]), float(p1[1]))))
    return out


def _at(curve: tuple[str, tuple[float, ...]], s: float) -> tuple[float, float]:
    kind, g = curve
    if kind == "arc":
        angle = g[3] + s * g[4]
        return g[0] + g[2] * math.sin(angle), g[1] + g[2] * math.cos(angle)
    return g[0] + s * (g[2] - g[0]), g[1] + s * (g[3] - g[1])


def _normal(curve: tuple[str, tuple[float, ...]], s: float) -> tuple[float, float]:
    kind, g = curve
    if kind == "arc":
        angle = g[3] + s * g[4]
        return math.sin(angle), math.cos(angle)
    length = math.hypot(g[2] - g[0], g[3] - g[1])
    return -(g[3] - g[1]) / length, (g[2] - g[0]) / length


def _length(curve: tuple[str, tuple[float, ...]], a: float, b: float) -> float:
    kind, g = curve
    return (b - a) * (g[2] * g[4] if kind == "arc" else math.hypot(g[2] - g[0], g[3] - g[1]))


def _param(curve: tuple[str, tuple[float, ...]], point: tuple[float, float]) -> tuple[float, float]:
    """Parameter in [0, 1] of the curve point nearest ``point`` and the distance to it [m]."""
    kind, g = curve
    pr, pz = point
    if kind == "arc":
        rel = (math.atan2(pr - g[0], pz - g[1]) - g[3]) % TAU
        s = rel / g[4] if rel <= g[4] else (0.0 if TAU - rel < rel - g[4] else 1.0)
    else:
        dr, dz = g[2] - g[0], g[3] - g[1]
        s = min(max(((pr - g[0]) * dr + (pz - g[1]) * dz) / (dr * dr + dz * dz), 0.0), 1.0)
    qr, qz = _at(curve, s)
    return s, math.hypot(pr - qr, pz - qz)


def _crossings(one: tuple[str, tuple[float, ...]], two: tuple[str, tuple[float, ...]]) -> list[tuple[float, float]]:
    """Intersections of the full circles / lines carrying two curves (filtered later by distance)."""
    if one[0] == "seg" and two[0] == "seg":
        (a, b, c, d), (e, f, g, h) = one[1], two[1]
        den = (c - a) * (h - f) - (d - b) * (g - e)
        if abs(den) < 1e-15:
            return []
        t = ((e - a) * (h - f) - (f - b) * (g - e)) / den
        return [(a + t * (c - a), b + t * (d - b))]
    if one[0] == "seg":
        one, two = two, one
    cr, cz, rad = one[1][:3]
    if two[0] == "seg":
        a, b, c, d = two[1]
        dr, dz = c - a, d - b
        fr, fz = a - cr, b - cz
        qa, qb, qc = dr * dr + dz * dz, 2.0 * (fr * dr + fz * dz), fr * fr + fz * fz - rad * rad
        disc = qb * qb - 4.0 * qa * qc
        if disc < -1e-12 * qa:
            return []
        root = math.sqrt(max(disc, 0.0))
        return [(a + t * dr, b + t * dz) for t in ((-qb - root) / (2 * qa), (-qb + root) / (2 * qa))]
    er, ez, rad2 = two[1][:3]
    dist = math.hypot(er - cr, ez - cz)
    if dist < 1e-12 or dist > rad + rad2 + 1e-12 or dist < abs(rad - rad2) - 1e-12:
        return []
    along = (dist * dist + rad * rad - rad2 * rad2) / (2 * dist)
    half = math.sqrt(max(rad * rad - along * along, 0.0))
    ur, uz = (er - cr) / dist, (ez - cz) / dist
    mr, mz = cr + along * ur, cz + along * uz
    return [(mr - half * uz, mz + half * ur), (mr + half * uz, mz - half * ur)]


def _sample(curve: tuple[str, tuple[float, ...]], a: float, b: float, step_m: float) -> FloatArray:
    kind, g = curve
    count = max(2, int(math.ceil(_length(curve, a, b) / step_m)) + 1)
    if kind == "arc":
        count = max(count, int(math.ceil((b - a) * g[4] / math.radians(2.0))) + 1)
    return np.array([_at(curve, s) for s in np.linspace(a, b, count)])


def _chain(pieces: list[FloatArray], tol: float = 1e-7) -> list[FloatArray]:
    """Join polylines that share end points into longer polylines and closed loops."""
    rest = list(pieces)
    out = []
    while rest:
        line = [rest.pop(0)]
        grown = True
        while grown and np.hypot(*(line[-1][-1] - line[0][0])) > tol:
            grown = False
            for i, piece in enumerate(rest):
                for cand in (piece, piece[::-1]):
                    if np.hypot(*(cand[0] - line[-1][-1])) <= tol:
                        line.append(cand[1:])
                        rest.pop(i)
                        grown = True
                        break
                if grown:
                    break
        out.append(np.concatenate(line))
    return out


def reachable_rz(geometry: np.ndarray, r_signed: FloatArray, z: FloatArray) -> np.ndarray:
    """The exact planar workspace test of tips at signed radius ``r_signed`` and height ``z`` [m], ``(N,)``."""
    from robocrane.kinematics.closed_form import reachable_planar_many

    out = np.empty(r_signed.shape[0], dtype=np.bool_)
    reachable_planar_many(geometry, np.ascontiguousarray(r_signed, dtype=np.float64),
                          np.ascontiguousarray(z, dtype=np.float64), out)
    return out
