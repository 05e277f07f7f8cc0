"""robocrane's closed-form IK backend: exact, limit-aware, vectorized (issue 3; derivation in docs/ik.md).

Options (``crane.ik(target, policy=..., ...)``):

* ``policy``: "nearest" (default: keep the current luff when it reaches, else move it the least),
  "min-extension" (the least total telescope extension), "extension" (given ``extension``) or
  "luff" (given ``luff``).
* ``extension``: total extension D = d4 + d5 + d6 + d7 [m]; implies policy "extension". The two
  knuckle solutions come from the law of cosines; ``knuckle`` = "up" or "down" picks one, otherwise
  the one nearest the current luff.
* ``luff``: the inner-boom angle theta2 [rad]; implies policy "luff".
* ``telescoping``: how D is split over d4..d7: "sequential" (default: d4 first, then d5, d6, d7)
  or "synchronous" (every section at the same fraction of its stroke).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import InvalidInputError
from robocrane.kinematics import batch, fast, scalar
from robocrane.kinematics.branches import IKBranch, all_branches
from robocrane.kinematics.planar import IKConstants, constants
from robocrane.kinematics.policy_reasons import policy_reason, policy_reasons
from robocrane.kinematics.result import IKBatchResult, IKResult
from robocrane.kinematics.scalar import POLICIES, TELESCOPING

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["ClosedFormBackend", "IKBranch", "all_branches", "parse_options", "solve_point"]

solve_point = fast.solve_point

OPTIONS = ("policy", "extension", "luff", "knuckle", "telescoping")


def parse_options(crane: Crane, options: dict[str, Any]) -> tuple[str, float, str | None, str]:
    """Validate the closed-form options: ``(policy, value, knuckle, telescoping)``.

    Raises:
        InvalidInputError: On an unknown option or value, or a fixed extension or luff outside its range.
    """
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise InvalidInputError(f"unknown closed-form option(s) {', '.join(unknown)}; "
                                f"the options are: {', '.join(OPTIONS)}")
    policy = options.get("policy", "nearest")
    extension, luff = options.get("extension"), options.get("luff")
    knuckle, telescoping = options.get("knuckle"), options.get("telescoping", "sequential")
    if policy not in POLICIES:
        raise InvalidInputError(f"policy must be one of {', '.join(POLICIES)}, got {policy!r}")
    if telescoping not in TELESCOPING:
        raise InvalidInputError(f"telescoping must be one of {', '.join(TELESCOPING)}, got {telescoping!r}")
    if knuckle not in (None, "up", "down"):
        raise InvalidInputError(f"knuckle must be 'up', 'down' or None, got {knuckle!r}")
    if extension is not None and luff is not None:
        raise InvalidInputError("give either extension (policy 'extension') or luff (policy 'luff'), not both")
    lim = constants(crane).lim
    value = 0.0
    if extension is not None or policy == "extension":
        if extension is None or policy not in ("nearest", "extension"):
            raise InvalidInputError("policy 'extension' needs extension=D [m] (and no other policy)")
        value = _number(extension, "extension", lim.d_min, lim.d_max, "m", 1.0)
        policy = "extension"
    elif luff is not None or policy == "luff":
        if luff is None or policy not in ("nearest", "luff"):
            raise InvalidInputError("policy 'luff' needs luff=theta2 [rad] (and no other policy)")
        value = _number(luff, "luff", lim.t2_lo, lim.t2_hi, "deg", 180.0 / math.pi)
        policy = "luff"
    if knuckle is not None and policy != "extension":
        raise InvalidInputError("knuckle='up'/'down' applies to policy 'extension' only")
    return policy, value, knuckle, telescoping


def _number(value: Any, what: str, lo: float, hi: float, unit: str, scale: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InvalidInputError(f"{what} must be a number, got {value!r}")
    value = float(value)
    if not (lo - 1e-12 <= value <= hi + 1e-12):
        raise InvalidInputError(f"{what} = {value * scale:.6g} {unit} is outside its range "
                                f"[{lo * scale:.6g}, {hi * scale:.6g}] {unit}")
    return min(max(value, lo), hi)


def _tip(k: IKConstants, q: tuple[float, ...]) -> tuple[float, float, float]:
    """Boom-tip position [m] by equations 4-6 in plain Python (``ik.finalize`` re-checks with ``Crane.position``)."""
    t23 = q[1] + q[2]
    ext = q[3] + q[4] + q[5] + q[6]
    radial = ext * math.sin(t23) + k.lim.l3 * math.cos(q[1])
    return (math.cos(q[0]) * radial, math.sin(q[0]) * radial,
            ext * math.cos(t23) + k.lim.l1 - k.lim.l3 * math.sin(q[1]))


class ClosedFormBackend:
    """The closed-form backend of :func:`robocrane.kinematics.ik.solve` (name "closed-form")."""

    name = "closed-form"

    def solve(self, crane: Crane, target: FloatArray, q0: FloatArray, *, tol: float, max_iter: int,
              **options: Any) -> IKResult:
        """Solve one target [m] from ``q0`` by the scalar path; never raises for unreachable targets.

        ``max_iter`` is ignored (no iterations). On failure ``q`` is ``q0`` and ``reason`` says why.
        """
        k = constants(crane)
        x, y, z = target.tolist()
        start = tuple(q0.tolist())
        if options:
            policy, value, knuckle, telescoping = parse_options(crane, options)
            found = scalar.solve(k, x, y, z, start, policy, value, knuckle, telescoping)
        else:
            found = fast.solve_nearest(k, x, y, z, start)
        if found is None:
            policy, value, knuckle, _ = parse_options(crane, options)
            reason = policy_reason(crane, target, start, policy, value, knuckle)
            q = q0.copy()
            error = math.dist(crane.position(q).tolist(), (x, y, z))  # (no overflow of the squares)
        else:
            q = np.array(found)
            error = math.dist(_tip(k, found), (x, y, z))
            reason = "" if error <= tol else f"the closed-form answer misses the target by {error:.3g} m"
        return IKResult(q=q, success=not reason, position_error=error, method=self.name, iterations=0,
                        reason=reason, target=target.copy())

    def solve_batch(self, crane: Crane, points: FloatArray, q0: FloatArray, *, tol: float,
                    **options: Any) -> IKBatchResult:
        """Vectorized solve of ``(N, 3)`` targets [m] from ``q0`` ``(7,)`` or ``(N, 7)``.

        Equals a loop of :meth:`solve`: rows that fail hold ``q0`` and a reason. ``position_error`` is
        NaN here: the dispatch (:func:`robocrane.kinematics.ik.finalize_batch`) measures it by the
        closed-form FK of every row, and a second FK here would only repeat that.
        """
        policy, value, knuckle, telescoping = parse_options(crane, options)
        k = constants(crane)
        q, ok = batch.solve_arrays(k, points, q0, policy, value, knuckle, telescoping)
        reasons: tuple[str, ...] = ("",) * points.shape[0]
        unsolved = np.flatnonzero(~ok)
        if unsolved.size:
            listed = list(reasons)
            starts = np.broadcast_to(q0, (points.shape[0], 7))
            texts = policy_reasons(crane, points[unsolved], starts[unsolved], policy, value, knuckle)
            for i, text in zip(unsolved.tolist(), texts, strict=True):
                listed[i] = text
            reasons = tuple(listed)
        return IKBatchResult(q=q, success=ok, position_error=np.full(points.shape[0], np.nan), reasons=reasons,
                             method=self.name)
