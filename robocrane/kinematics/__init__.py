"""Crane kinematics: the Table 2 model, closed-form FK, and (see ik.py) the IK backends."""

from robocrane.kinematics.crane import Crane, copma510

__all__ = ["Crane", "copma510"]
