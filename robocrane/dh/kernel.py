"""The fast path behind :meth:`robocrane.dh.DHChain.fk`: the chain product by column updates.

Instead of multiplying 4x4 matrices (equation 2), the pose ``[x y z | p]`` (three axis columns and the
origin) is updated link by link with what equation 1 does to it:

- ``RotX(alpha)`` mixes the y and z columns: ``y, z <- c y + s z, c z - s y``;
- ``TransX(a)`` moves the origin along x: ``p <- p + a x``;
- ``RotZ(theta)`` mixes the x and y columns: ``x, y <- c x + s y, c y - s x``;
- ``TransZ(d)`` moves the origin along z: ``p <- p + d z``.

Zero twists, lengths and offsets are skipped. A single configuration runs on Python floats (no numpy
call per link); batches run on blocks of columns of shape ``(3, n)``. Both equal the matrix product
(:meth:`DHChain.frames`) to rounding, which ``tests/dh/test_chain.py`` checks.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robocrane._checks import FloatArray
from robocrane.dh.link import DHLink
from robocrane.dh.trig import sin_cos

#: Rows per block in batched FK: keeps the (3, n) columns and their temporaries in cache.
BLOCK = 4096


@dataclass(frozen=True)
class _Step:
    """The constants of one link, precomputed for the column updates."""

    cos_alpha: float
    sin_alpha: float
    twist: bool  # alpha != 0
    a: float
    theta: float
    cos_theta: float
    sin_theta: float
    d: float
    joint: str


class ChainKernel:
    """Precomputed constants of a chain and its forward kinematics by column updates.

    Args:
        links: The DH rows, base outwards.
        base: World-to-frame-0 transform (4x4).
        tool: Last-frame-to-tool transform (4x4).
    """

    def __init__(self, links: Sequence[DHLink], base: FloatArray, tool: FloatArray) -> None:
        self.steps = tuple(
            _Step(math.cos(link.alpha), math.sin(link.alpha), link.alpha != 0.0, link.a, link.theta,
                  math.cos(link.theta), math.sin(link.theta), link.d, link.joint)
            for link in links)
        self.base = [[float(v) for v in row] for row in np.asarray(base)[:3]]
        self.tool = np.asarray(tool, dtype=np.float64)
        self.tool_is_identity = bool(np.array_equal(self.tool, np.eye(4)))
        self.tool_rows = [[float(v) for v in row] for row in self.tool[:3]]

    # -- one configuration ----------------------------------------------------------------------
    def fk_single(self, q: Sequence[float]) -> FloatArray:
        """Tool pose of one configuration (a sequence of ``dof`` floats) as a 4x4 array."""
        b = self.base
        x0, x1, x2 = b[0][0], b[1][0], b[2][0]
        y0, y1, y2 = b[0][1], b[1][1], b[2][1]
        z0, z1, z2 = b[0][2], b[1][2], b[2][2]
        p0, p1, p2 = b[0][3], b[1][3], b[2][3]
        j = 0
        cos, sin = math.cos, math.sin
        for st in self.steps:
            if st.twist:
                ca, sa = st.cos_alpha, st.sin_alpha
                y0, y1, y2, z0, z1, z2 = (ca * y0 + sa * z0, ca * y1 + sa * z1, ca * y2 + sa * z2,
                                          ca * z0 - sa * y0, ca * z1 - sa * y1, ca * z2 - sa * y2)
            if st.a != 0.0:
                a = st.a
                p0, p1, p2 = p0 + a * x0, p1 + a * x1, p2 + a * x2
            d = st.d
            if st.joint == "revolute":
                theta = st.theta + q[j]
                j += 1
                c, s = cos(theta), sin(theta)
            else:
                c, s = st.cos_theta, st.sin_theta
                if st.joint == "prismatic":
                    d += q[j]
                    j += 1
            if s != 0.0 or c != 1.0:
                x0, x1, x2, y0, y1, y2 = (c * x0 + s * y0, c * x1 + s * y1, c * x2 + s * y2,
                                          c * y0 - s * x0, c * y1 - s * x1, c * y2 - s * x2)
            if d != 0.0:
                p0, p1, p2 = p0 + d * z0, p1 + d * z1, p2 + d * z2
        if not self.tool_is_identity:
            t = self.tool_rows
            cols = []
            for k in range(4):
                u, v, w = t[0][k], t[1][k], t[2][k]
                cols.append((u * x0 + v * y0 + w * z0, u * x1 + v * y1 + w * z1, u * x2 + v * y2 + w * z2))
            (x0, x1, x2), (y0, y1, y2), (z0, z1, z2), (e0, e1, e2) = cols
            p0, p1, p2 = p0 + e0, p1 + e1, p2 + e2
        return np.array([[x0, y0, z0, p0], [x1, y1, z1, p1], [x2, y2, z2, p2], [0.0, 0.0, 0.0, 1.0]])

    # -- batches --------------------------------------------------------------------------------
    def fk_batch(self, q: FloatArray) -> FloatArray:
        """Tool poses of an ``(n, dof)`` array of configurations, shape ``(n, 4, 4)``."""
        n = q.shape[0]
        out = np.empty((n, 4, 4))
        for start in range(0, n, BLOCK):
            self._fk_block(q[start:start + BLOCK], out[start:start + BLOCK])
        return out

    def _fk_block(self, q: FloatArray, out: FloatArray) -> None:
        base = np.asarray(self.base)
        # Columns of shape (3, 1) until a joint makes them depend on the configuration, then (3, n).
        x, y, z, p = (base[:, k:k + 1] for k in range(4))
        j = 0
        for st in self.steps:
            if st.twist:
                y, z = st.cos_alpha * y + st.sin_alpha * z, st.cos_alpha * z - st.sin_alpha * y
            if st.a != 0.0:
                p = p + st.a * x
            if st.joint == "revolute":
                s, c = sin_cos(q[:, j] + st.theta)
                j += 1
                x, y = c * x + s * y, c * y - s * x
            elif st.sin_theta != 0.0 or st.cos_theta != 1.0:
                c0, s0 = st.cos_theta, st.sin_theta
                x, y = c0 * x + s0 * y, c0 * y - s0 * x
            if st.joint == "prismatic":
                p = p + (q[:, j] + st.d) * z
                j += 1
            elif st.d != 0.0:
                p = p + st.d * z
        if not self.tool_is_identity:
            t = self.tool
            x, y, z, offset = (t[0, k] * x + t[1, k] * y + t[2, k] * z for k in range(4))
            p = p + offset
        entries = np.empty((4, 4, q.shape[0]))  # the block's matrices entry by entry, then one transposing copy
        for k, col in enumerate((x, y, z, p)):
            entries[:3, k] = col
        entries[3] = np.array([0.0, 0.0, 0.0, 1.0])[:, None]
        out.reshape(-1, 16)[...] = entries.reshape(16, -1).T
