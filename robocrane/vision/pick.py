"""The whole pipeline from a zone camera's picture to the crane's joint command (section 3.3 with Action Strategy 1).

:func:`pick_from_image` detects the containers (:mod:`robocrane.vision.detector`), places each on the
zone's ground from its box and the image of its centre (:func:`robocrane.vision.locate.locate_container`,
equation 7 with the container's known size), picks the one nearest to the crane's slew axis (as the lifting environment
lifts the nearest of its three containers, :mod:`robocrane.env.scenarios`), and hands its centre to
:func:`robocrane.localization.plan_pick`: the hook approaches ``clearance`` metres above the container's top.

The pick considers boxes from a score of ``PICK_MIN_SCORE``, below the detector's own threshold: the container
nearest to the crane is the one farthest from the zone camera, the one most often partly hidden behind another, and
its score drops with what is hidden. Missing it picks another container, metres off, while a false box costs only
when it lies nearer to the crane. The false boxes at these scores are mostly a container's side face taken for
a container of its own; no container of the known size fits their box and centre point, so a box that the best
fit misses by more than ``MAX_FIT_RESIDUAL`` of its size is dropped (docs/vision.md gives the measurements).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, is_real
from robocrane.errors import InvalidInputError, NoContainerFoundError
from robocrane.localization import PickPlan, Site, plan_pick
from robocrane.localization.pick import DEFAULT_CLEARANCE
from robocrane.vision.detector import Detection, Detector, check_image, load_detector
from robocrane.vision.locate import Located, locate_container
from robocrane.vision.scene import CONTAINER_SIZE

__all__ = ["MAX_FIT_RESIDUAL", "PICK_MIN_SCORE", "TIE_MARGIN", "ImagePick", "fits_container", "pick_from_image"]

#: Smallest detection score the pick considers (chosen on validation renders, docs/vision.md).
PICK_MIN_SCORE = 0.15
#: Largest miss of a detected box by the best fitting container's box, as a fraction of the box's larger side:
#: a box fitted worse than this is not taken for a container (docs/vision.md).
MAX_FIT_RESIDUAL = 0.07
#: Two containers whose distances to the slew axis differ by less than this [m] may be ranked either way: the
#: camera's unknown jitter alone places a container up to 0.2 m off (docs/vision.md); ``why`` says so.
TIE_MARGIN = 0.2


@dataclass(frozen=True)
class ImagePick:
    """The outcome of :func:`pick_from_image`.

    Attributes:
        detections: The detector's boxes that a container fits, best score first.
        located: Each detection placed on the ground (same order).
        radial: Each container's horizontal distance from the crane's slew axis [m].
        chosen: Index of the picked container in ``detections``.
        plan: The pick plan of the chosen container (its ``point_site`` is the container's centre, its
            ``pixel`` that centre's image, and ``bbox`` that pixel as a zero-size box).
        clearance: Height of the hook's approach point above the container's top [m].
        dropped: The boxes that no container of the known size fits (``MAX_FIT_RESIDUAL``), best score first.
    """

    detections: tuple[Detection, ...]
    located: tuple[Located, ...]
    radial: FloatArray
    chosen: int
    plan: PickPlan
    clearance: float
    dropped: tuple[Detection, ...] = ()

    @property
    def why(self) -> str:
        """Which container was picked, and why."""
        others = [f"{r:.2f}" for i, r in enumerate(self.radial.tolist()) if i != self.chosen]
        rest = f" (the other{'s' if len(others) > 1 else ''}: {', '.join(others)} m)" if others else ""
        n = len(self.detections)
        dropped = len(self.dropped)
        fit = (f"; {dropped} other box{'es' if dropped > 1 else ''} dropped: no container of the known size fits "
               f"{'them' if dropped > 1 else 'it'}") if dropped else ""
        close = [i for i, r in enumerate(self.radial.tolist())
                 if i != self.chosen and r - self.radial[self.chosen] < TIE_MARGIN]
        tie = (f"; container {close[0] + 1} is only {self.radial[close[0]] - self.radial[self.chosen]:.2f} m "
               f"farther, within what the picture can tell apart ({TIE_MARGIN} m): either may be the nearer"
               ) if close else ""
        return (f"picked container {self.chosen + 1} of {n} found: the nearest to the crane's slew axis, "
                f"{self.radial[self.chosen]:.2f} m{rest}, as the lifting environment lifts the nearest{tie}{fit}")


def pick_from_image(site: Site, setup_id: int, image: Any, detector: Detector | None = None,
                    clearance: float = DEFAULT_CLEARANCE, q0: Any = None, *, method: str = "closed-form",
                    size: Any = CONTAINER_SIZE, min_score: float | None = None) -> ImagePick:
    """Detect, localize and plan the pick of the container nearest to the crane in a zone camera's picture.

    Args:
        site: The site; the picture is taken by the camera of setup ``setup_id``.
        setup_id: Where the crane stands.
        image: ``(height, width, 3)`` uint8 RGB picture of that setup's camera.
        detector: The detector (the shipped one when None).
        clearance: Height of the hook's approach point above the container's top [m].
        q0: The crane's current configuration [rad, m].
        method: IK backend.
        size: Container length, width, height [m].
        min_score: Smallest detection score considered (``PICK_MIN_SCORE`` when None).

    Raises:
        NoContainerFoundError: If the detector finds no box that a container fits.
        InvalidInputError: On a malformed image, an unknown setup or a bad clearance.
    """
    setup = site.setup(setup_id)
    if not is_real(clearance) or not math.isfinite(clearance) or clearance < 0:
        raise InvalidInputError(f"clearance must be a non-negative number of metres, got {clearance!r}")
    picture = check_image(image)
    detector = detector or load_detector()
    boxes = detector.detect(picture, min_score=PICK_MIN_SCORE if min_score is None else min_score)
    fits = [(d, locate_container(setup.camera, d.bbox, setup.zone.z, size, zone=setup.zone, center_px=d.center_px))
            for d in boxes]
    fitting = [fits_container(d, loc) for d, loc in fits]
    kept = [pair for pair, ok in zip(fits, fitting, strict=True) if ok]
    if not kept:
        raise NoContainerFoundError(f"no container found in the picture of setup {setup_id}'s camera")
    found = tuple(d for d, _ in kept)
    located = tuple(loc for _, loc in kept)
    dropped = tuple(d for (d, _), ok in zip(fits, fitting, strict=True) if not ok)
    height = float(np.asarray(size, dtype=np.float64)[2])
    axis = np.array([setup.base.x, setup.base.y])
    radial = np.array([float(np.hypot(*(loc.center[:2] - axis))) for loc in located])
    chosen = int(np.argmin(radial))
    centre = located[chosen].center
    u, v = setup.camera.project(centre)
    plan = plan_pick(site, setup_id, (u, v, u, v), float(centre[2]), clearance=float(clearance) + height / 2, q0=q0,
                     method=method)
    return ImagePick(detections=found, located=located, radial=radial, chosen=chosen, plan=plan,
                     clearance=float(clearance), dropped=dropped)


def fits_container(detection: Detection, located: Located, max_fit_residual: float = MAX_FIT_RESIDUAL) -> bool:
    """Whether the container ``located`` from ``detection`` fits its box: the fitted container's box misses no edge
    of the detected one by more than ``max_fit_residual`` of the box's larger side."""
    box = detection.bbox
    size = max(float(box[2] - box[0]), float(box[3] - box[1]), 1.0)
    return located.residual <= max_fit_residual * size
