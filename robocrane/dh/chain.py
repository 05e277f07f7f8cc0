"""A serial chain of Craig-DH links: forward kinematics (equation 2), frames and the geometric Jacobian."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_count, check_rng, check_transform, check_vector
from robocrane.dh.kernel import ChainKernel
from robocrane.dh.limits import JointLimits
from robocrane.dh.link import DHLink
from robocrane.dh.transforms import craig_transform
from robocrane.errors import InvalidInputError


class DHChain:
    """A serial kinematic chain in Craig's convention with fixed base and tool transforms.

    ``fk(q) = base @ T_1(q) @ ... @ T_n(q) @ tool`` (equation 2), where ``q`` holds one value per
    movable (revolute or prismatic) link, in table order.

    Args:
        links: The DH rows, from the base outwards.
        base: Fixed 4x4 transform from the world to frame 0 (identity by default).
        tool: Fixed 4x4 transform from the last DH frame to the tool (end) frame (identity by default).
        name: Name of the chain (the robot), used in the URDF export.
        end_frame: Name of the tool frame in exports.

    Raises:
        InvalidInputError: On no links or a non-DHLink entry, a bad base or tool, or names that are not
            non-empty strings or that collide in the export: joint names must be unique and differ from
            ``base_fixed``, ``<end_frame>_fixed`` and ``end_frame``; ``end_frame`` must differ from the
            generated frame names ``world``, ``link0`` ... ``link<n>``.
    """

    def __init__(self, links: Sequence[DHLink], base: Any = None, tool: Any = None, *,
                 name: str = "robot", end_frame: str = "tool") -> None:
        if isinstance(links, (str, bytes)):
            raise InvalidInputError(f"links must be a sequence of DHLink, got {links!r}")
        try:
            links = tuple(links)
        except TypeError:
            raise InvalidInputError(f"links must be a sequence of DHLink, got {links!r}") from None
        if len(links) == 0:
            raise InvalidInputError("a DH chain needs at least one link")
        if not all(isinstance(link, DHLink) for link in links):
            raise InvalidInputError("every link of a DHChain must be a DHLink")
        self.links: tuple[DHLink, ...] = tuple(
            link if link.name else DHLink(link.alpha, link.a, link.theta, link.d, link.joint,
                                          link.lower, link.upper, name=f"joint{i + 1}")
            for i, link in enumerate(links))
        names = [link.name for link in self.links]
        if len(set(names)) != len(names):
            raise InvalidInputError(f"link names must be unique, got {names}")
        _check_names(names, name, end_frame)
        self.base: FloatArray = np.eye(4) if base is None else check_transform(base, "base").copy()
        self.tool: FloatArray = np.eye(4) if tool is None else check_transform(tool, "tool").copy()
        self.base.setflags(write=False)
        self.tool.setflags(write=False)
        self.name = name
        self.end_frame = end_frame
        self._movable = tuple(i for i, link in enumerate(self.links) if link.is_movable)
        movable = [self.links[i] for i in self._movable]
        self.limits = JointLimits(
            lower=np.array([link.lower for link in movable]),
            upper=np.array([link.upper for link in movable]),
            names=tuple(link.name for link in movable),
            kinds=tuple(link.joint for link in movable),
        )
        self._kernel = ChainKernel(self.links, self.base, self.tool)

    # -- description -------------------------------------------------------------------------
    @property
    def dof(self) -> int:
        """Number of joint variables (movable links)."""
        return len(self._movable)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the movable joints, in ``q`` order."""
        return self.limits.names

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """"revolute" or "prismatic" for each entry of ``q``."""
        return self.limits.kinds

    def __repr__(self) -> str:
        return f"DHChain(name={self.name!r}, links={len(self.links)}, dof={self.dof})"

    def check_q(self, q: Any) -> FloatArray:
        """``q`` as float64 of shape ``(..., dof)`` with finite values, or :class:`InvalidInputError`."""
        return check_vector(q, self.dof, "q", hint=f"chain {self.name!r} has joints " + ", ".join(self.joint_names))

    def as_single(self, q: Any) -> list[float] | None:
        """``q`` as a list of Python floats if it is plainly one finite configuration, else None.

        "Plainly" means a float64 vector of shape ``(dof,)`` or a list or tuple of ``dof`` floats or
        ints: the fast single-configuration paths take these without numpy's per-call overhead.
        Anything else (None included when non-finite) goes through :meth:`check_q`, which
        converts or explains.
        """
        if type(q) is np.ndarray:
            if q.shape != (self.dof,) or q.dtype != np.float64:
                return None
            values = q.tolist()
        elif (type(q) is list or type(q) is tuple) and len(q) == self.dof:
            if not all(type(v) is float or type(v) is int for v in q):
                return None
            values = [float(v) for v in q]
        else:
            return None
        return values if math.isfinite(sum(values)) else None  # an overflowing sum only sends it to check_q

    # -- kinematics ----------------------------------------------------------------------------
    def link_transforms(self, q: Any) -> list[FloatArray]:
        """The transforms ``T_i^{i-1}`` of every link, each of shape ``(..., 4, 4)`` (equation 1)."""
        arr = self.check_q(q)
        batch = arr.shape[:-1]
        out = []
        j = 0
        for link in self.links:
            theta: FloatArray | float = link.theta
            d: FloatArray | float = link.d
            if link.joint == "revolute":
                theta = theta + arr[..., j]
                j += 1
            elif link.joint == "prismatic":
                d = d + arr[..., j]
                j += 1
            t = craig_transform(link.alpha, link.a, theta, d)
            out.append(np.broadcast_to(t, batch + (4, 4)))
        return out

    def frames(self, q: Any) -> FloatArray:
        """Every frame in the world: shape ``(..., len(links) + 2, 4, 4)``.

        Index 0 is frame 0 (the base transform), index i is DH frame i, and the last index is the tool
        frame, equal to :meth:`fk`.
        """
        transforms = self.link_transforms(q)
        batch = transforms[0].shape[:-2]
        out = np.empty(batch + (len(self.links) + 2, 4, 4))
        current = np.broadcast_to(self.base, batch + (4, 4))
        out[..., 0, :, :] = current
        for i, t in enumerate(transforms):
            current = current @ t
            out[..., i + 1, :, :] = current
        out[..., -1, :, :] = current @ self.tool
        return out

    def fk(self, q: Any) -> FloatArray:
        """The tool pose in the world, ``(..., dof) -> (..., 4, 4)`` (equation 2).

        Computed by column updates (:mod:`robocrane.dh.kernel`), equal to the matrix product of
        :meth:`frames` to rounding: on Python floats for one configuration, in blocks for batches.
        """
        values = self.as_single(q)
        if values is not None:
            return self._kernel.fk_single(values)
        arr = self.check_q(q)
        if arr.ndim == 1:
            return self._kernel.fk_single(arr.tolist())
        flat = arr.reshape(-1, self.dof)
        return self._kernel.fk_batch(flat).reshape(arr.shape[:-1] + (4, 4))

    def jacobian(self, q: Any) -> FloatArray:
        """The geometric Jacobian at the tool point, in world axes: ``(..., dof) -> (..., 6, dof)``.

        Rows 0-2 are the linear velocity [m/s], rows 3-5 the angular velocity [rad/s]. A revolute
        column is ``[z_i x (p_tool - o_i); z_i]``; a prismatic column is ``[z_i; 0]``, the joint axis,
        since in Craig's convention joint i moves along or about the z axis of DH frame i.
        """
        frames = self.frames(q)
        p_tool = frames[..., -1, :3, 3]
        batch = frames.shape[:-3]
        jac = np.zeros(batch + (6, self.dof))
        for col, i in enumerate(self._movable):
            z = frames[..., i + 1, :3, 2]
            if self.links[i].joint == "revolute":
                origin = frames[..., i + 1, :3, 3]
                jac[..., :3, col] = np.cross(z, p_tool - origin)
                jac[..., 3:, col] = z
            else:
                jac[..., :3, col] = z
        return jac

    def check_limits(self, q: Any, *, tol: float = 0.0) -> FloatArray:
        """``q`` as float64 if within limits, else :class:`~robocrane.errors.JointLimitError` naming the joint."""
        return self.limits.check(q, tol=tol)

    def random_configurations(self, n: int, rng: np.random.Generator | int | None) -> FloatArray:
        """``n`` configurations drawn uniformly within the (finite) limits, shape ``(n, dof)``.

        Args:
            n: Number of configurations (a non-negative integer).
            rng: A numpy Generator, or an int seed or None for a new ``np.random.default_rng(rng)``.

        Raises:
            InvalidInputError: On a bad ``n`` or ``rng``, or a joint without finite limits.
        """
        n = check_count(n, "n")
        rng = check_rng(rng)
        if not (np.all(np.isfinite(self.limits.lower)) and np.all(np.isfinite(self.limits.upper))):
            raise InvalidInputError("random configurations need finite limits on every joint")
        return rng.uniform(self.limits.lower, self.limits.upper, size=(n, self.dof))


def _check_names(joint_names: list[str], name: Any, end_frame: Any) -> None:
    """Refuse a chain or end-frame name that is not text, or names that the URDF export would duplicate."""
    for what, value in (("name", name), ("end_frame", end_frame)):
        if not isinstance(value, str) or not value.strip():
            raise InvalidInputError(f"the chain's {what} must be a non-empty string, got {value!r}")
    frames = {"world"} | {f"link{i}" for i in range(len(joint_names) + 1)}
    if end_frame in frames:
        raise InvalidInputError(f"end_frame {end_frame!r} collides with a frame the export generates "
                                f"(world, link0 ... link{len(joint_names)}); choose another name")
    reserved = {"base_fixed", f"{end_frame}_fixed", end_frame}
    clash = sorted(set(joint_names) & reserved)
    if clash:
        raise InvalidInputError(f"joint name(s) {', '.join(map(repr, clash))} collide with the export's names "
                                f"base_fixed, {end_frame}_fixed and the end frame {end_frame!r}; rename them")
