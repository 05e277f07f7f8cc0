"""Craig (modified) Denavit-Hartenberg kinematics for any serial chain; numpy only."""

from robocrane.dh.chain import DHChain
from robocrane.dh.convert import StandardDHRow, craig_from_standard
from robocrane.dh.limits import JointLimits
from robocrane.dh.link import DHLink
from robocrane.dh.transforms import craig_transform, standard_transform

__all__ = [
    "DHChain",
    "DHLink",
    "JointLimits",
    "StandardDHRow",
    "craig_from_standard",
    "craig_transform",
    "standard_transform",
]
