"""The robotized crane of the paper: Table 2 as a DH chain, and the closed-form FK of equations 3-6."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_vector, is_real
from robocrane.dh.chain import DHChain
from robocrane.dh.limits import JointLimits
from robocrane.dh.link import DHLink
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.kinematics.crane_file import (
    CraneSpec,
    builtin_path,
    check_outer_window,
    length_bound_violation,
    read_spec,
)
from robocrane.kinematics.geometry import crane_geometry
from robocrane.kinematics.load_chart import LoadChart
from robocrane.kinematics.result import IKBatchResult, IKBranch, IKResult

_HALF_PI = math.pi / 2.0
_CHUNK = 1 << 14  # rows per block in batched FK: keeps the temporaries in cache
_IK_ALL_OPTIONS = ("q0", "extension", "telescoping")


class Crane:
    """A knuckle-boom telescopic crane with the joint structure of Table 2.

    ``q = [theta1, theta2, theta3, d4, d5, d6, d7]`` in [rad] and [m]: slew, inner-boom luff, knuckle
    fold, and the four telescope extensions. The boom tip is the origin of DH frame 7; the load
    rotator (joints 8 and 9 of Table 1) is not part of the chain, as it does not move the boom tip.

    ``velocity_limits`` and ``acceleration_limits`` are read-only ``(7,)`` arrays, the largest joint
    speed and acceleration magnitudes ([rad/s], [rad/s^2] for the three angles; [m/s], [m/s^2] for the
    telescopes); ``load_chart`` is the rated capacity against radius (:class:`~robocrane.kinematics.load_chart.
    LoadChart`). All three come from the crane file.

    Build one with :func:`robocrane.copma510` or :meth:`Crane.from_file`.
    """

    dof = 7

    def __init__(self, spec: CraneSpec) -> None:
        if not isinstance(spec, CraneSpec):
            raise InvalidInputError(f"Crane takes a CraneSpec (use Crane.from_file for a file), got {spec!r}")
        too_big = length_bound_violation(spec)
        if too_big:
            raise InvalidInputError(f"crane {spec.name!r}: {too_big}")
        if spec.outer_boom_window is not None:  # against the limits, also for a spec made by dataclasses.replace
            try:
                check_outer_window(spec.lower, spec.upper, *spec.outer_boom_window, f"crane {spec.name!r}")
            except ModelFileError as exc:
                raise InvalidInputError(str(exc)) from None
        self.spec = spec
        self.name = spec.name
        self.l1 = spec.l1
        self.l3 = spec.l3
        lo, hi = spec.lower, spec.upper
        kinds = ("revolute",) * 3 + ("prismatic",) * 4
        names = spec.joint_names
        # Table 2, row by row: alpha_{i-1}, a_{i-1}, theta_i, d_i.
        links = [
            DHLink(0.0, 0.0, 0.0, spec.l1, "revolute", lo[0], hi[0], names[0]),
            DHLink(-_HALF_PI, 0.0, 0.0, 0.0, "revolute", lo[1], hi[1], names[1]),
            DHLink(0.0, spec.l3, 0.0, 0.0, "revolute", lo[2], hi[2], names[2]),
            DHLink(_HALF_PI, 0.0, 0.0, 0.0, "prismatic", lo[3], hi[3], names[3]),
            DHLink(0.0, 0.0, 0.0, 0.0, "prismatic", lo[4], hi[4], names[4]),
            DHLink(0.0, 0.0, 0.0, 0.0, "prismatic", lo[5], hi[5], names[5]),
            DHLink(0.0, 0.0, 0.0, 0.0, "prismatic", lo[6], hi[6], names[6]),
        ]
        self.chain = DHChain(links, name=spec.name, end_frame="boom_tip")
        self.limits: JointLimits = self.chain.limits
        self.home: FloatArray = spec.home.copy()
        self.home.setflags(write=False)
        self.joint_kinds: tuple[str, ...] = kinds
        #: The immutable geometry value the compiled kernels take (robocrane.kinematics.geometry).
        self.geometry = crane_geometry(spec.l1, spec.l3, lo, hi, spec.outer_boom_window)
        self.velocity_limits: FloatArray = _motion_limit(spec.velocity, "velocity", spec.name)
        self.acceleration_limits: FloatArray = _motion_limit(spec.acceleration, "acceleration", spec.name)
        if not isinstance(spec.load_chart, LoadChart):
            raise InvalidInputError(f"crane {spec.name!r}: load_chart must be a LoadChart, got {spec.load_chart!r}")
        #: Rated capacity [kg] against radius [m] (horizontal distance from the slew axis to the boom tip).
        self.load_chart: LoadChart = spec.load_chart

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_file(cls, path: str | Path) -> Crane:
        """Load a crane from a TOML file laid out like ``robocrane/kinematics/data/copma510.toml``.

        Raises:
            ModelFileError: If the file is missing, malformed or inconsistent.
        """
        return cls(read_spec(path))

    def with_outer_boom_window(self, min_angle: float | None, max_angle: float | None = None) -> Crane:
        """This crane with the outer boom held between ``min_angle`` and ``max_angle`` [rad] from the vertical.

        The outer-boom angle is ``theta2 + theta3`` (0: pointing up, pi/2: horizontal). Every closed-form
        solver, ``reachable`` and ``ik_all`` honour the window; the numeric backends' answers are
        re-checked against it. None for an end: the range the luff and fold limits allow. The same as
        an ``[outer_boom]`` table (``min_angle_deg``, ``max_angle_deg``) in the crane file.

        Raises:
            InvalidInputError: On an empty, non-finite or ambiguous (modulo 360 deg) window.
        """
        from dataclasses import replace

        spec = self.spec
        ends = []
        for value, fallback in ((min_angle, spec.lower[1] + spec.lower[2]), (max_angle, spec.upper[1] + spec.upper[2])):
            if value is not None and not is_real(value):
                raise InvalidInputError(f"outer-boom window ends must be numbers of radians or None, got {value!r}")
            ends.append(float(fallback) if value is None else float(value))
        return Crane(replace(spec, outer_boom_window=(ends[0], ends[1])))  # the window is checked by Crane

    @property
    def outer_boom_window(self) -> tuple[float, float] | None:
        """The outer boom's window ``(min, max)`` [rad] from the vertical, or None when it has none."""
        return self.spec.outer_boom_window

    def __repr__(self) -> str:
        window = self.spec.outer_boom_window
        extra = "" if window is None else (f", outer boom {math.degrees(window[0]):.4g}..{math.degrees(window[1]):.4g}"
                                           " deg")
        return f"Crane({self.name!r}, l1={self.l1} m, l3={self.l3} m{extra})"

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names in ``q`` order."""
        return self.spec.joint_names

    @property
    def extension_range(self) -> tuple[float, float]:
        """Minimum and maximum total telescope extension D = d4 + d5 + d6 + d7 [m]."""
        return float(self.limits.lower[3:].sum()), float(self.limits.upper[3:].sum())

    def check_q(self, q: Any) -> FloatArray:
        """``q`` as float64 ``(..., 7)``, finite, or :class:`InvalidInputError` naming the joints."""
        return check_vector(q, 7, "q", hint=f"crane {self.name!r} has joints " + ", ".join(self.joint_names))

    def check_limits(self, q: Any, *, tol: float = 0.0) -> FloatArray:
        """``q`` if within limits, else :class:`~robocrane.errors.JointLimitError` naming the joint and limit."""
        return self.limits.check(q, tol=tol)

    # -- forward kinematics ------------------------------------------------------------------
    def fk(self, q: Any) -> FloatArray:
        """Boom-tip pose by the closed form of equations 3-6: ``(..., 7) -> (..., 4, 4)``.

        Equation 6 of the paper is labelled p_x; it is p_z (see docs/model.md). Computed in cache-sized
        blocks that share the sines and cosines of :meth:`_position_block` (one configuration is a block of one).
        """
        arr = self.check_q(q)
        flat = arr.reshape(-1, 7)
        out = np.empty((flat.shape[0], 4, 4))
        size = min(_CHUNK, flat.shape[0])
        trig = np.empty((6, size))
        entries = np.zeros((16, size))  # T_7^0 of one block, row-major entry by entry: contiguous rows
        entries[15] = 1.0
        for start in range(0, flat.shape[0], _CHUNK):
            n = min(_CHUNK, flat.shape[0] - start)
            e = entries[:, :n]
            self._position_block(flat[start:start + n], e[3:12:4].T, trig[:, :n])  # p_x, p_y, p_z
            s1, _, s23, c1, _, c23 = trig[:, :n]
            np.multiply(c1, c23, out=e[0])                 # equation 3
            np.negative(s1, out=e[1])
            np.multiply(c1, s23, out=e[2])
            np.multiply(s1, c23, out=e[4])
            e[5] = c1
            np.multiply(s1, s23, out=e[6])
            np.negative(s23, out=e[8])
            e[10] = c23
            out[start:start + n].reshape(n, 16)[...] = e.T  # one pass writes the block's matrices
        return out.reshape(arr.shape[:-1] + (4, 4))

    def position(self, q: Any) -> FloatArray:
        """Boom-tip position of equations 4-6: ``(..., 7) -> (..., 3)`` [m], in cache-sized blocks."""
        arr = self.check_q(q)
        flat = arr.reshape(-1, 7)
        out = np.empty((flat.shape[0], 3))
        trig = np.empty((6, min(_CHUNK, flat.shape[0])))
        for start in range(0, flat.shape[0], _CHUNK):
            n = min(_CHUNK, flat.shape[0] - start)
            self._position_block(flat[start:start + n], out[start:start + n], trig[:, :n])
        return out.reshape(arr.shape[:-1] + (3,))

    def _position_block(self, q: FloatArray, out: FloatArray, trig: FloatArray) -> None:
        """Equations 4-6 for an ``(n, 7)`` block into ``out`` ``(n, 3)``, which may be a strided view.

        ``trig`` ``(6, n)`` receives sin theta1, sin theta2, sin(theta2 + theta3), then the three
        cosines, for :meth:`fk` to reuse. Sines and cosines come from one SIMD tangent of the half
        angle each (:func:`robocrane.dh.trig.sin_cos_from_half`), several times faster than
        ``np.sin`` plus ``np.cos`` in float64 and accurate to 1e-15.
        """
        from robocrane.dh.trig import sin_cos_from_half

        half = trig[:3]
        np.multiply(q[:, :3].T, 0.5, out=half)         # theta1 / 2, theta2 / 2, theta3 / 2 (exact)
        half[2] += half[1]                             # (theta2 + theta3) / 2
        sin_cos_from_half(half, out_cos=trig[3:])
        _, s2, s23, c1, c2, c23 = trig
        ext = np.add(q[:, 3], q[:, 4])
        ext += q[:, 5]
        ext += q[:, 6]                                 # D = d4 + d5 + d6 + d7
        radial = np.multiply(ext, s23)                 # D s23 + l3 c2
        tmp = np.multiply(c2, self.l3)
        radial += tmp
        np.multiply(c1, radial, out=out[:, 0])         # equation 4
        np.multiply(trig[0], radial, out=out[:, 1])    # equation 5
        np.multiply(ext, c23, out=radial)
        np.multiply(s2, self.l3, out=tmp)
        radial -= tmp
        radial += self.l1
        out[:, 2] = radial                             # equation 6 (printed as p_x)

    def fk_chain(self, q: Any) -> FloatArray:
        """Boom-tip pose through the generic DH chain of Table 2 (equation 2); equals :meth:`fk`."""
        return self.chain.fk(q)

    def jacobian(self, q: Any) -> FloatArray:
        """Geometric Jacobian of the boom tip, ``(..., 7) -> (..., 6, 7)`` (linear rows first)."""
        return self.chain.jacobian(q)

    # -- inverse kinematics (robocrane.kinematics.ik, .workspace) ------------------------------
    def ik(self, target: Any, method: str = "closed-form", q0: Any = None, *, strict: bool = False,
           **options: Any) -> IKResult:
        """Joint configuration that puts the boom tip at ``target`` [m].

        Args:
            target: Boom-tip position (x, y, z) [m] in the crane's base frame.
            method: "closed-form" (default), "qp", "pinocchio" or "placo".
            q0: Current configuration; solutions prefer staying close to it (home when None).
            strict: Raise :class:`~robocrane.errors.IKFailedError` instead of returning a failure.
            **options: Backend options (``tol`` [m], ``max_iter``, and the backend's own).

        Returns:
            An :class:`IKResult`, re-checked by the closed-form FK and the joint limits.

        Raises:
            InvalidInputError: On malformed targets or configurations.
            UnknownBackendError: On an unknown ``method``.
        """
        return ik_module().solve(self, target, method, q0, strict, options)

    def ik_batch(self, targets: Any, method: str = "closed-form", q0: Any = None, **options: Any) -> IKBatchResult:
        """IK for an ``(N, 3)`` array of targets; vectorized for the closed form."""
        return ik_module().solve_batch(self, targets, method, q0, **options)

    def ik_all(self, target: Any, **options: Any) -> list[IKBranch]:
        """Every closed-form branch for ``target``, each flagged reachable and within limits.

        Options: ``q0``, ``extension`` [m] and ``telescoping`` (see
        :func:`robocrane.kinematics.branches.all_branches`).

        Raises:
            InvalidInputError: On a malformed target, an unknown option or a bad option value.
        """
        from robocrane.kinematics.branches import all_branches

        unknown = sorted(set(options) - set(_IK_ALL_OPTIONS))
        if unknown:
            raise InvalidInputError(f"unknown ik_all option(s) {', '.join(unknown)}; "
                                    f"the options are: {', '.join(_IK_ALL_OPTIONS)}")
        return all_branches(self, target, **options)

    def reachable(self, points: Any) -> np.ndarray:
        """Exact workspace test: ``(..., 3) -> (...,)`` booleans."""
        from robocrane.kinematics import workspace

        return workspace.reachable(self, points)

    def nearest_reachable(self, point: Any) -> FloatArray:
        """The reachable point nearest to ``point`` [m] (``point`` itself when reachable)."""
        from robocrane.kinematics import workspace

        return workspace.nearest_reachable(self, point)

    # -- exports -----------------------------------------------------------------------------
    def to_urdf_string(self) -> str:
        """The crane as URDF text (joint names and limits included; end frame ``boom_tip``)."""
        from robocrane.dh.export import to_urdf_string

        return to_urdf_string(self.chain)

    def to_urdf(self, path: str | Path) -> Path:
        """Write the crane's URDF to ``path``.

        Raises:
            InvalidInputError: When ``path`` is not a str or path-like object.
        """
        from robocrane.dh.export import to_urdf

        return to_urdf(self.chain, path)

    def to_pinocchio(self) -> Any:
        """A ``pinocchio.Model`` of the crane with the frame ``boom_tip``; its q equals robocrane's q."""
        from robocrane.dh.export import to_pinocchio

        return to_pinocchio(self.chain)

    def random_configurations(self, n: int, rng: np.random.Generator | int | None) -> FloatArray:
        """``n`` configurations uniform within the joint limits, shape ``(n, 7)``.

        Args:
            n: Number of configurations (a non-negative integer).
            rng: A numpy Generator, or an int seed or None for a new ``np.random.default_rng(rng)``.

        Raises:
            InvalidInputError: On an ``n`` that is not a non-negative integer or an ``rng`` of another type.
        """
        return self.chain.random_configurations(n, rng)


def _motion_limit(values: Any, what: str, name: str) -> FloatArray:
    """A read-only copy of a ``(7,)`` array of positive finite joint limits, or InvalidInputError."""
    arr = np.array(values, dtype=np.float64)
    if arr.shape != (7,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise InvalidInputError(f"crane {name!r}: {what} limits must be 7 positive finite numbers, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


def ik_module() -> Any:
    """:mod:`robocrane.kinematics.ik`, imported on the first solve (it loads numba; ``import robocrane`` does not)."""
    found = sys.modules.get("robocrane.kinematics.ik")
    if found is None:
        import robocrane.kinematics.ik as found
    return found


def copma510() -> Crane:
    """The COPMA 510 crane of the paper with the representative lengths and limits shipped in the package."""
    return Crane.from_file(builtin_path("copma510"))
