"""The crane's geometry as one immutable value: what every closed-form kernel needs, derived once.

:func:`crane_geometry` turns a crane's lengths and limits into a read-only numpy structured array of
shape ``(1,)`` (dtype :data:`GEOMETRY`). ``Crane`` builds it once (``crane.geometry``) and passes it
explicitly to the compiled kernels of :mod:`robocrane.kinematics.closed_form`, which read its fields by
name (``g[0].l3``); Python code reads them as ``crane.geometry[0]["l3"]``. Nothing is cached anywhere
else.

The planar constants follow docs/ik.md. In the boom plane (signed radius R, height Z above the
inner-boom pivot) a luff ``t2`` reaches the tip ``p`` within the limits when

* ``w2_lo <= |w|^2 <= w2_hi`` with ``|w|^2 = |p|^2 + l3^2 - 2 l3 (pR cos t2 - pZ sin t2)`` (the
  telescopes' range, law of cosines);
* ``t2`` lies in the luff window;
* every fold line holds (``fold_all``; or one of them for a fold window wider than 180 deg):
  ``fold_sign * (A fold_cos - B fold_sin - l3 fold_cos) >= 0`` with ``A = pR cos t2 - pZ sin t2`` and
  ``B = pR sin t2 + pZ cos t2``;
* every outer-boom line holds (``outer_all``), when the crane has an outer-boom window:
  ``outer_sign * ((pR outer_cos - pZ outer_sin) - l3 (outer_cos cos t2 + outer_sin sin t2)) >= 0``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from robocrane._checks import FloatArray

TAU = 2.0 * math.pi
#: Feasibility slack on lengths [m]: breakpoints sit on a constraint boundary up to rounding. The answer
#: is clipped into the limits afterwards, so this bounds the residual added at the boundary.
EPS_M = 1e-12
#: Feasibility slack on the luff and slew windows [rad].
EPS_RAD = 1e-13
#: When the current luff reaches a target with every length slack at least this [m], the solver takes it
#: without computing breakpoints: the feasible set then holds an interval around it whose ends are
#: feasible breakpoints, so the reachability verdict is the workspace test's.
CLEAR_MARGIN_M = 1e-7

GEOMETRY = np.dtype([
    ("l1", np.float64),            # pivot height [m]
    ("l3", np.float64),            # inner-boom length [m]
    ("l3sq", np.float64),
    ("lower", np.float64, (7,)),   # joint limits [rad, m]
    ("upper", np.float64, (7,)),
    ("t2_mid", np.float64),        # luff window centre [rad]
    ("t3_mid", np.float64),        # fold window centre [rad]
    ("t2_full", np.bool_),         # luff window of 360 deg or more: no window test
    ("cos_t2_lo", np.float64), ("sin_t2_lo", np.float64),
    ("cos_t2_hi", np.float64), ("sin_t2_hi", np.float64),
    ("d_min", np.float64),         # total telescope extension range [m]
    ("d_max", np.float64),
    ("w2_lo", np.float64),         # |w|^2 bounds with the slack EPS_M [m^2]
    ("w2_hi", np.float64),
    ("clear_w2_lo", np.float64),   # |w|^2 bounds with the margin CLEAR_MARGIN_M [m^2]
    ("clear_w2_hi", np.float64),
    ("n_fold", np.int64),          # fold lines: 0 (a window of 360 deg or more) or 2
    ("fold_cos", np.float64, (2,)),
    ("fold_sin", np.float64, (2,)),
    ("fold_sign", np.float64, (2,)),
    ("fold_all", np.bool_),        # every fold line must hold (window <= 180 deg), else one suffices
    ("n_fold_breaks", np.int64),   # fold angles whose lines give breakpoints (one for a 180-deg window)
    ("fold_break", np.float64, (2,)),
    ("n_outer", np.int64),         # outer-boom lines: 0 (no window) or 2
    ("outer_phi", np.float64, (2,)),
    ("outer_cos", np.float64, (2,)),
    ("outer_sin", np.float64, (2,)),
    ("outer_sign", np.float64, (2,)),
    ("outer_all", np.bool_),
    ("n_outer_breaks", np.int64),
    ("has_window", np.bool_),      # the crane has an outer-boom window [outer_lo, outer_hi]
    ("outer_lo", np.float64),
    ("outer_hi", np.float64),
    ("weights", np.float64, (4,)),  # 1 / width^2 of the slew, luff, fold and total-extension ranges
    ("tele_lo", np.float64, (4,)),  # lower limits and strokes of d4..d7 [m]
    ("tele_span", np.float64, (4,)),
    ("tele_total", np.float64),
])


class Geometry(NamedTuple):
    """The fields of :data:`GEOMETRY` as a named tuple (arrays as tuples): what the compiled kernels read.

    Inside compiled code a named tuple's fields are plain values, ten times cheaper to read than a record's
    (measured: 2.7 against 27 ns a feasibility test), so every kernel's entry unpacks the structured array once
    (:func:`robocrane.kinematics.closed_form.unpack`) and passes this on.
    """

    l1: float
    l3: float
    l3sq: float
    lower: tuple[float, float, float, float, float, float, float]
    upper: tuple[float, float, float, float, float, float, float]
    t2_mid: float
    t3_mid: float
    t2_full: bool
    cos_t2_lo: float
    sin_t2_lo: float
    cos_t2_hi: float
    sin_t2_hi: float
    d_min: float
    d_max: float
    w2_lo: float
    w2_hi: float
    clear_w2_lo: float
    clear_w2_hi: float
    n_fold: int
    fold_cos: tuple[float, float]
    fold_sin: tuple[float, float]
    fold_sign: tuple[float, float]
    fold_all: bool
    n_fold_breaks: int
    fold_break: tuple[float, float]
    n_outer: int
    outer_phi: tuple[float, float]
    outer_cos: tuple[float, float]
    outer_sin: tuple[float, float]
    outer_sign: tuple[float, float]
    outer_all: bool
    n_outer_breaks: int
    has_window: bool
    outer_lo: float
    outer_hi: float
    weights: tuple[float, float, float, float]
    tele_lo: tuple[float, float, float, float]
    tele_span: tuple[float, float, float, float]
    tele_total: float


def crane_geometry(l1: float, l3: float, lower: Sequence[float] | FloatArray, upper: Sequence[float] | FloatArray,
                   outer_window: tuple[float, float] | None = None) -> np.ndarray:
    """The geometry value of a crane of Table 2: a read-only ``(1,)`` array of dtype :data:`GEOMETRY`.

    Args:
        l1: Height of the inner-boom pivot [m].
        l3: Inner-boom length [m].
        lower, upper: The 7 joint limits [rad, m] (slew, luff, fold, d4..d7).
        outer_window: The outer boom's window ``(min, max)`` [rad] from the vertical, or None.
    """
    lo = [float(v) for v in lower]
    hi = [float(v) for v in upper]
    out = np.zeros(1, dtype=GEOMETRY)
    g = out[0]
    g["l1"], g["l3"], g["l3sq"] = l1, l3, l3 * l3
    g["lower"], g["upper"] = lo, hi
    g["t2_mid"], g["t3_mid"] = 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])
    g["t2_full"] = hi[1] - lo[1] >= TAU
    g["cos_t2_lo"], g["sin_t2_lo"] = math.cos(lo[1]), math.sin(lo[1])
    g["cos_t2_hi"], g["sin_t2_hi"] = math.cos(hi[1]), math.sin(hi[1])
    d_min, d_max = sum(lo[3:]), sum(hi[3:])
    g["d_min"], g["d_max"] = d_min, d_max
    g["w2_lo"], g["w2_hi"] = max(d_min - EPS_M, 0.0) ** 2, (d_max + EPS_M) ** 2
    g["clear_w2_lo"], g["clear_w2_hi"] = (d_min + CLEAR_MARGIN_M) ** 2, (d_max - CLEAR_MARGIN_M) ** 2
    fold_width = hi[2] - lo[2]
    if fold_width < TAU - 1e-12:
        g["n_fold"] = 2
        g["fold_cos"] = (math.cos(lo[2]), math.cos(hi[2]))
        g["fold_sin"] = (math.sin(lo[2]), math.sin(hi[2]))
        g["fold_sign"] = (1.0, -1.0)
        g["fold_all"] = fold_width <= math.pi + 1e-12
        # A 180-deg window has one line: both limits are its two rays, so one pair of breakpoints.
        g["n_fold_breaks"] = 1 if abs(fold_width - math.pi) < 1e-12 else 2
        g["fold_break"] = (lo[2], hi[2])
    if outer_window is not None:
        phi_lo, phi_hi = float(outer_window[0]), float(outer_window[1])
        g["has_window"], g["outer_lo"], g["outer_hi"] = True, phi_lo, phi_hi
        width = phi_hi - phi_lo
        g["n_outer"] = 2
        g["outer_phi"] = (phi_lo, phi_hi)
        g["outer_cos"] = (math.cos(phi_lo), math.cos(phi_hi))
        g["outer_sin"] = (math.sin(phi_lo), math.sin(phi_hi))
        g["outer_sign"] = (1.0, -1.0)
        g["outer_all"] = width <= math.pi + 1e-12
        g["n_outer_breaks"] = 1 if abs(width - math.pi) < 1e-12 else 2
    widths = (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], d_max - d_min)
    g["weights"] = [1.0 / (w * w) if 0.0 < w < math.inf else 1.0 for w in widths]
    g["tele_lo"] = lo[3:]
    g["tele_span"] = [h - low for h, low in zip(hi[3:], lo[3:], strict=True)]
    g["tele_total"] = sum(h - low for h, low in zip(hi[3:], lo[3:], strict=True))
    out.setflags(write=False)
    return out


def reach_limits(geometry: np.ndarray) -> tuple[float, float]:
    """Least and greatest distance [m] of the boom tip from the inner-boom pivot, over every configuration.

    ``|tip - pivot|^2 = l3^2 + D^2 + 2 l3 D sin(theta3)`` does not depend on the luff (docs/ik.md): it is
    extreme at the extreme sines of the fold window, the least at ``D = -l3 sin(theta3)`` within the range.
    """
    g = geometry[0]
    l3, d_min, d_max = float(g["l3"]), float(g["d_min"]), float(g["d_max"])
    t3_lo, t3_hi, t3_mid = float(g["lower"][2]), float(g["upper"][2]), float(g["t3_mid"])
    limited = int(g["n_fold"]) > 0
    sines = [math.sin(t3_lo), math.sin(t3_hi)] if limited else []
    for inline in (0.5 * math.pi, -0.5 * math.pi):
        a = inline - TAU * round((inline - t3_mid) / TAU)
        if not limited or t3_lo <= a <= t3_hi:
            sines.append(math.sin(a))
    s_min, s_max = min(sines), max(sines)
    d_star = min(max(-l3 * s_min, d_min), d_max)
    low = math.sqrt(max(l3 ** 2 + d_star ** 2 + 2 * l3 * d_star * s_min, 0.0))
    high = math.sqrt(l3 ** 2 + d_max ** 2 + 2 * l3 * d_max * s_max)
    return low, high
