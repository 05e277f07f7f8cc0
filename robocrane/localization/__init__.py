"""Localization: sensor-frame observations to crane-base targets (geometry only).

- :class:`BasePose` places a crane on the site (site <-> crane-base coordinates).
- :class:`Camera` is the pinhole model of equation 7: ``project`` and ``back_project`` onto the lidar height.
- :class:`Site` holds the setup positions (base pose, pick-up zone, camera), read from a TOML file.
- :func:`plan_pick` runs Action Strategy 1: bounding box -> site point -> hook approach -> IK.
"""

from robocrane.localization.camera import Camera, bbox_center, intrinsic_matrix, look_at_rotation
from robocrane.localization.frames import BasePose
from robocrane.localization.pick import PickPlan, plan_pick
from robocrane.localization.site import PickupZone, SetupPosition, Site

__all__ = [
    "BasePose",
    "Camera",
    "PickPlan",
    "PickupZone",
    "SetupPosition",
    "Site",
    "bbox_center",
    "intrinsic_matrix",
    "look_at_rotation",
    "plan_pick",
]
