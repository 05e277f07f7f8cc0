"""robocrane: kinematics-first robotics for robotized cranes.

>>> import robocrane
>>> crane = robocrane.copma510()
>>> [round(float(v), 6) for v in crane.position(crane.home)]
[3.959798, 0.0, 10.159798]
"""

from robocrane.dh import DHChain, DHLink, JointLimits, StandardDHRow, craig_from_standard
from robocrane.errors import (
    BackendUnavailableError,
    IKFailedError,
    InvalidInputError,
    JointLimitError,
    ModelFileError,
    RobocraneError,
    UnknownBackendError,
)
from robocrane.kinematics import Crane, copma510

__version__ = "0.1.0"

__all__ = [
    "BackendUnavailableError",
    "Crane",
    "DHChain",
    "DHLink",
    "IKFailedError",
    "InvalidInputError",
    "JointLimitError",
    "JointLimits",
    "ModelFileError",
    "RobocraneError",
    "StandardDHRow",
    "UnknownBackendError",
    "__version__",
    "copma510",
    "craig_from_standard",
]
