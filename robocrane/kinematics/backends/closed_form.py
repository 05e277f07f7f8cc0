"""robocrane's closed-form IK backend: exact, limit-aware, compiled (derivation in docs/ik.md).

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

Every answer is re-checked in the same compiled call (:func:`robocrane.kinematics.closed_form.solve_checked`:
the joint limits, the outer-boom window, the closed-form FK), so the dispatcher does not re-check it again.
A target outside the workspace comes back as a failure whose ``q`` reaches the nearest reachable point.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import InvalidInputError
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics.explain import KNUCKLE_CODES, POLICY_CODES, policy_reasons, verdict_reason
from robocrane.kinematics.result import IKBatchResult, IKResult, Reasons

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["ClosedFormBackend", "Options", "parse_options"]

OPTIONS = ("policy", "extension", "luff", "knuckle", "telescoping")
TELESCOPING = ("sequential", "synchronous")
#: The options of a call without any: policy "nearest", sequential telescoping.
Options = tuple[str, float, "str | None", str]
DEFAULT: Options = ("nearest", 0.0, None, "sequential")
#: Appended to the reason of a target outside the workspace: what the failed result's ``q`` is.
REACHED = "; the returned configuration reaches that point"


def parse_options(crane: Crane, options: dict[str, Any]) -> Options:
    """Validate the closed-form options: ``(policy, value, knuckle, telescoping)``.

    Raises:
        InvalidInputError: On an unknown option or value, or a fixed extension or luff outside its range.
    """
    if not options:
        return DEFAULT
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise InvalidInputError(f"unknown closed-form option(s) {', '.join(unknown)}; "
                                f"the options are: {', '.join(OPTIONS)}")
    policy = options.get("policy", "nearest")
    extension, luff = options.get("extension"), options.get("luff")
    knuckle, telescoping = options.get("knuckle"), options.get("telescoping", "sequential")
    if not isinstance(policy, str) or policy not in POLICY_CODES:
        raise InvalidInputError(f"policy must be one of {', '.join(POLICY_CODES)}, got {policy!r}")
    if not isinstance(telescoping, str) or telescoping not in TELESCOPING:
        raise InvalidInputError(f"telescoping must be one of {', '.join(TELESCOPING)}, got {telescoping!r}")
    if knuckle not in (None, "up", "down"):
        raise InvalidInputError(f"knuckle must be 'up', 'down' or None, got {knuckle!r}")
    if extension is not None and luff is not None:
        raise InvalidInputError("give either extension (policy 'extension') or luff (policy 'luff'), not both")
    value = 0.0
    if extension is not None or policy == "extension":
        if extension is None or policy not in ("nearest", "extension"):
            raise InvalidInputError("policy 'extension' needs extension=D [m] (and no other policy)")
        d_min, d_max = crane.extension_range
        value = number(extension, "extension", d_min, d_max, "m", 1.0)
        policy = "extension"
    elif luff is not None or policy == "luff":
        if luff is None or policy not in ("nearest", "luff"):
            raise InvalidInputError("policy 'luff' needs luff=theta2 [rad] (and no other policy)")
        value = number(luff, "luff", float(crane.limits.lower[1]), float(crane.limits.upper[1]), "deg",
                       180.0 / math.pi)
        policy = "luff"
    if knuckle is not None and policy != "extension":
        raise InvalidInputError("knuckle='up'/'down' applies to policy 'extension' only")
    return policy, value, knuckle, telescoping


def number(value: Any, what: str, lo: float, hi: float, unit: str, scale: float) -> float:
    """``value`` as a float within ``[lo, hi]`` (clipped by at most 1e-12), or :class:`InvalidInputError`."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InvalidInputError(f"{what} must be a number, got {value!r}")
    value = float(value)
    if not (lo - 1e-12 <= value <= hi + 1e-12):
        raise InvalidInputError(f"{what} = {value * scale:.6g} {unit} is outside its range "
                                f"[{lo * scale:.6g}, {hi * scale:.6g}] {unit}")
    return min(max(value, lo), hi)


def codes(options: Options) -> tuple[int, float, int, int]:
    """The kernel codes of parsed options: ``(policy, value, knuckle, telescoping)``."""
    policy, value, knuckle, telescoping = options
    return (POLICY_CODES[policy], value, KNUCKLE_CODES[knuckle],
            cf.SEQUENTIAL if telescoping == "sequential" else cf.SYNCHRONOUS)


DEFAULT_CODES = codes(DEFAULT)


class ClosedFormBackend:
    """The closed-form backend of :func:`robocrane.kinematics.ik.solve` (name "closed-form")."""

    name = "closed-form"
    #: Its answers are re-checked inside its own compiled call (see the module docstring).
    rechecked = True

    def solve(self, crane: Crane, target: FloatArray, q0: FloatArray, tol: float, max_iter: int,
              options: dict[str, Any]) -> IKResult:
        """Solve one target [m] from ``q0``; never raises for unreachable targets (``max_iter`` is ignored)."""
        parsed = parse_options(crane, options)
        policy, value, knuckle, telescoping = DEFAULT_CODES if parsed is DEFAULT else codes(parsed)
        x, y, z = target.tolist()
        out = q0.copy()  # the start, replaced by the answer
        solved, verdict, error = cf.solve_checked(crane.geometry, x, y, z, policy, value, knuckle, telescoping, out)
        if solved and verdict == 0 and error <= tol:
            out.setflags(False)  # (write=False, positional: half the cost) out and target are the result's own
            return IKResult.from_read_only(out, True, error, self.name, 0, "", target)
        if solved:
            reason = verdict_reason(crane, verdict, out, error, tol, self.name)
        else:
            q, _, _, errors, near, dist = answers(crane, target[None, :], q0[None, :], parsed)
            out[:] = q[0]
            reason = unsolved_reasons(crane, target[None, :], q0[None, :], parsed, (near, dist))[0]
            error = float(errors[0])
        out.setflags(False)
        return IKResult.from_read_only(out, False, error, self.name, 0, reason, target)

    def solve_batch(self, crane: Crane, points: FloatArray, q0: FloatArray, *, tol: float,
                    **options: Any) -> IKBatchResult:
        """Solve ``(N, 3)`` targets [m] from ``q0`` ``(N, 7)``: equals a loop of :meth:`solve`, compiled."""
        parsed = parse_options(crane, options)
        q, solved, verdict, error, near, dist = answers(crane, points, q0, parsed)
        success = solved & (verdict == 0) & (error <= tol)
        failed = np.flatnonzero(~success)
        unsolved = failed[~solved[failed]]
        off = failed[solved[failed]]  # solved, but the re-check refused the answer
        targets, starts = points[unsolved], np.asarray(q0)[unsolved]
        nearest = near[unsolved], dist[unsolved]
        wrong = (verdict[off].tolist(), q[off], error[off].tolist())

        def word() -> dict[int, str]:
            texts = dict(zip(unsolved.tolist(), unsolved_reasons(crane, targets, starts, parsed, nearest),
                             strict=True))
            for i, v, row, e in zip(off.tolist(), *wrong, strict=True):
                texts[i] = verdict_reason(crane, v, row, e, tol, self.name)
            return texts

        reasons = Reasons(len(points), word if failed.size else None)
        return IKBatchResult(q=q, success=success, position_error=error, reasons=reasons, method=self.name)


def answers(crane: Crane, points: FloatArray, q0: FloatArray,
            options: Options) -> tuple[FloatArray, np.ndarray, np.ndarray, FloatArray, FloatArray, FloatArray]:
    """Every target's compiled answer (:func:`robocrane.kinematics.nearest_point.answer_many`): ``(q, solved,
    verdict, error, near, distance)``, where a target the policy cannot reach gets the configuration of its
    nearest reachable point (``near``, ``distance`` [m]) and ``error`` from that configuration's boom tip."""
    from robocrane.kinematics.nearest_point import answer_many
    from robocrane.kinematics.workspace import curve_tables_of

    n = points.shape[0]
    q, near = np.empty((n, 7)), np.empty((n, 3))
    solved, verdict, error, dist = np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.int64), np.empty(n), np.empty(n)
    arcs, segs = curve_tables_of(crane.geometry.tobytes())
    answer_many(crane.geometry, arcs, segs, np.ascontiguousarray(points), q0, *codes(options),
                q, solved, verdict, error, near, dist)
    return q, solved, verdict, error, near, dist


def unsolved_reasons(crane: Crane, targets: FloatArray, starts: FloatArray, options: Options,
                     nearest: tuple[FloatArray, FloatArray]) -> list[str]:
    """The sentences of targets the policy cannot reach (:func:`answers` gave their nearest reachable points and
    distances, ``nearest``)."""
    outside = np.any(nearest[0] != targets, axis=1)
    reasons = policy_reasons(crane, targets, starts, *options[:3], nearest=nearest)
    return [text + REACHED if away else text for text, away in zip(reasons, outside.tolist(), strict=True)]
