"""The corners of a timed path: where it is rounded, how a check's refusal tightens a corner, the path's points.

:func:`robocrane.motion.time_parametrize` rounds the corner at each inner waypoint within a share of its two
segments (``blend``). A check of the answer (``check=``, e.g. a site's swept check) names refused motions between
samples; :func:`touched_corners` maps them to the corners whose rounded stretch they touch, :func:`tightened`
halves those corners' shares (down to 0: a stop at the waypoint), and :func:`subdivided` gives the points the
path's PCHIP runs through for given shares (docs/motion.md, "Checked against a site").
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import InvalidInputError

__all__ = ["MIN_BLEND_SHARE", "MotionCheck", "refused_motions", "subdivided", "tightened", "touched_corners"]

#: A corner the check refuses is rounded within half its share; below this fraction of ``blend`` it stops at its
#: waypoint instead (shares 1/4, 1/8, 1/16, 1/32, 1/64, then 0 of each segment with the default blend).
MIN_BLEND_SHARE = 1.0 / 16.0

#: The obstacles' verdict on a trajectory's samples ``(n, 7)``: the indices ``i`` of the refused motions
#: ``q[i - 1] -> q[i]`` (any integer sequence; empty when all pass).
MotionCheck = Callable[[Any], Any]


def refused_motions(answer: Any, n: int) -> Any:
    """The check's answer as sorted unique motion indices in [1, n), else :class:`InvalidInputError`."""
    values = np.asarray(answer)
    if values.size == 0:
        return np.zeros(0, dtype=np.int64)
    if values.ndim != 1 or values.dtype.kind not in "iu" or values.min() < 1 or values.max() >= n:
        raise InvalidInputError(f"check must return the indices i in [1, {n}) of the refused motions q[i - 1] -> "
                                f"q[i] of the {n} samples, got {answer!r}")
    return np.unique(values.astype(np.int64))


def touched_corners(refused: Any, u: FloatArray, corners: FloatArray) -> Any:
    """The inner waypoints (indices into ``corners``) whose rounded stretch a refused motion ``u[i-1] -> u[i]``
    touches (``u``: each sample's position along the waypoints, ``i + f`` at the share ``f`` of segment ``i``)."""
    if not refused.size:
        return np.zeros(0, dtype=np.int64)
    lo, hi = u[refused - 1][:, None], u[refused][:, None]
    at = np.arange(1, len(corners) + 1, dtype=np.float64)[None, :]
    touched = (corners[None, :] > 0.0) & (lo < at + corners[None, :]) & (hi > at - corners[None, :])
    return np.flatnonzero(np.any(touched, axis=0))


def tightened(corners: FloatArray, touched: Any, parts: int) -> FloatArray:
    """``corners`` with the shares at ``touched`` halved, and set to 0 (a stop) below ``MIN_BLEND_SHARE / parts``."""
    out = corners.copy()
    halved = out[touched] / 2.0
    out[touched] = np.where(halved >= MIN_BLEND_SHARE / parts, halved, 0.0)
    return out


def subdivided(q: FloatArray, parts: int, shares: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """Each segment cut into ``parts`` equal pieces, and a tightened corner's (a share ``0 < shares[i]`` below
    ``1 / parts``) segments cut at that share from it too: PCHIP is exactly linear between collinear points, so
    corner ``i`` is rounded only within ``shares[i]`` of its two segments. Returns the points and the rows of
    the waypoints among them."""
    piece = 1.0 / parts
    rows, at = [], [0]
    for i in range(len(q) - 1):
        cuts = [k * piece for k in range(parts)]
        if 0.0 < shares[i] < piece:
            cuts.append(float(shares[i]))
        if 0.0 < shares[i + 1] < piece:
            cuts.append(1.0 - float(shares[i + 1]))
        share = np.unique(np.asarray(cuts))
        rows.append(q[i] + share[:, None] * (q[i + 1] - q[i]))
        at.append(at[-1] + len(share))
    points = np.concatenate([*rows, q[-1:]])
    return points, np.asarray(at)
