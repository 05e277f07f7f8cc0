"""Action Strategy 1 of the paper: from a detected container to the crane's joint command.

A bounding box from the zone camera gives the pixel (u, v) of its centre (section 3.3); the lidar
gives the height z; equation 7 solved with that height gives the world (site) point; the hook
approaches it from ``clearance`` metres above; the setup's base pose turns that into a boom-tip
target in the crane's frame, and IK gives the joint command.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, check_vector, is_real
from robocrane.errors import InvalidInputError
from robocrane.kinematics.result import IKResult
from robocrane.localization._validate import crane_or_none
from robocrane.localization.camera import bbox_center
from robocrane.localization.site import Site

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["PickPlan", "plan_pick"]

#: Default height of the hook's approach point above the detected point [m].
DEFAULT_CLEARANCE = 2.0


@dataclass(frozen=True)
class PickPlan:
    """The outcome of :func:`plan_pick`.

    Attributes:
        setup_id: The setup position the crane stands at.
        bbox: The detection box ``(x1, y1, x2, y2)`` [px].
        pixel: Its centre ``(u, v)`` [px].
        point_site: The localized point (the bbox centre at the lidar height) in site coordinates [m].
        approach_site: The hook approach point, ``point_site + (0, 0, clearance)`` [m].
        target_crane: The approach point in the crane's base frame: the boom-tip IK target [m].
        ik: The IK result; ``ik.q`` is the joint command when ``success``.
        tip_site: Where the boom tip is at ``ik.q``, in site coordinates [m] (the closed-form FK).
        in_zone: Whether the localized point lies over the setup's pick-up zone.
        reachable_setups: On failure, the ids of the setup positions whose crane could reach the
            approach point (empty on success, or when none can).
        nearest_crane: On failure, the reachable boom-tip point nearest to ``target_crane``, in the crane's
            base frame [m] (None on success).
        nearest_site: The same point in site coordinates [m] (None on success).
    """

    setup_id: int
    bbox: FloatArray
    pixel: FloatArray
    point_site: FloatArray
    approach_site: FloatArray
    target_crane: FloatArray
    ik: IKResult
    tip_site: FloatArray
    in_zone: bool
    reachable_setups: tuple[int, ...] = field(default=())
    nearest_crane: FloatArray | None = None
    nearest_site: FloatArray | None = None

    @property
    def success(self) -> bool:
        """Whether the IK reached the approach point."""
        return self.ik.success

    @property
    def q(self) -> FloatArray:
        """The joint command [rad, m] (on failure: the IK's best attempt, not to be sent)."""
        return self.ik.q

    @property
    def reason(self) -> str:
        """Empty on success; otherwise why the pick cannot be made and which setups could make it.

        Every point in it names its frame: the IK works in the crane's base frame, so the points of the IK's
        reason are marked "crane frame" (issue 14: they were printed beside site points unmarked).
        """
        if self.success:
            return ""
        if self.reachable_setups:
            where = "setup positions " + ", ".join(str(i) for i in self.reachable_setups) + " can reach it"
        else:
            where = "no setup position of the site can reach it"
        ik_reason = _CRANE_POINT.sub(r"\g<0> (crane frame)", self.ik.reason.rstrip(". "))
        nearest = ""
        if self.nearest_site is not None and self.nearest_crane is not None:
            nearest = f"; the nearest reachable point is {_fmt(self.nearest_site)} m in the site frame"
            if "nearest reachable point" not in ik_reason:
                nearest += f", {_fmt(self.nearest_crane)} m in the crane frame"
        return (f"the approach point {_fmt(self.approach_site)} m (site frame), {_fmt(self.target_crane)} m in the "
                f"crane frame, is out of reach from setup {self.setup_id}: {ik_reason}{nearest}; {where}")


#: A point as the IK's reasons print it, "(x, y, z) m", not yet followed by its frame in parentheses.
_CRANE_POINT = re.compile(r"\((?:\s*[-+0-9.eE]+\s*,){2}\s*[-+0-9.eE]+\s*\) m\b(?! \()")


def _fmt(point: FloatArray) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in point) + ")"


def plan_pick(site: Site, setup_id: int, bbox: Any, z: float, clearance: float = DEFAULT_CLEARANCE,
              q0: Any = None, crane: Crane | None = None, *, method: str = "closed-form",
              **ik_options: Any) -> PickPlan:
    """Plan the hook's move to a detected container (Action Strategy 1).

    Args:
        site: The site (setup positions with their cameras).
        setup_id: The setup position the crane stands at.
        bbox: The detection ``(x1, y1, x2, y2)`` [px] in that setup's camera image.
        z: The lidar height [m, site frame] of the point the box centre marks (the container top
            for a hook pick).
        clearance: How far above that point the hook approaches [m], >= 0.
        q0: The crane's current configuration [rad, m]; the IK prefers staying close to it.
        crane: The crane (``site.crane`` when None).
        method: The IK backend (see :meth:`Crane.ik`).
        **ik_options: Passed to :meth:`Crane.ik` (``tol``...).

    Returns:
        A :class:`PickPlan`; an unreachable approach point is a plan with ``success=False``.

    Raises:
        InvalidInputError: On a malformed box, an unknown setup, a negative clearance, or a pixel that
            the camera cannot localize (outside the image, ray parallel to or meeting the plane
            behind the camera).
    """
    if not isinstance(site, Site):
        hint = "; to read a site file pass Site.from_file(path)" if isinstance(site, (str, os.PathLike)) else ""
        raise InvalidInputError(f"site must be a robocrane Site, got {site!r}{hint}")
    crane = crane_or_none(crane) or site.crane
    setup = site.setup(setup_id)
    box = check_vector(bbox, 4, "bbox", hint="x1, y1, x2, y2 in pixels")
    if box.ndim != 1:
        raise InvalidInputError(f"bbox must be one box (x1, y1, x2, y2), got shape {box.shape}")
    if not is_real(clearance) or not math.isfinite(clearance) or clearance < 0:
        raise InvalidInputError(f"clearance must be a non-negative number of metres, got {clearance!r}")
    pixel = bbox_center(*box)
    point_site = setup.camera.back_project(pixel, z)
    approach_site = point_site + np.array([0.0, 0.0, float(clearance)])
    target_crane = setup.crane_from_site(approach_site)
    result = crane.ik(target_crane, method=method, q0=q0, **ik_options)
    reachable: tuple[int, ...] = ()
    nearest_crane = nearest_site = None
    if not result.success:
        reachable = site.reachable_setups(approach_site, crane)
        nearest_crane = crane.nearest_reachable(target_crane)
        nearest_site = setup.site_from_crane(nearest_crane)
    return PickPlan(setup_id=setup_id, bbox=box, pixel=pixel, point_site=point_site, approach_site=approach_site,
                    target_crane=target_crane, ik=result, tip_site=setup.site_from_crane(crane.position(result.q)),
                    in_zone=bool(setup.zone.contains(point_site)), reachable_setups=reachable,
                    nearest_crane=nearest_crane, nearest_site=nearest_site)
