"""robocrane: kinematics-first robotics for robotized cranes.

The public API, re-exported here (``import robocrane`` loads numpy and nothing heavier):

- the Craig-DH core: :class:`DHLink`, :class:`DHChain`, :class:`JointLimits`, :func:`craig_from_standard`;
- the crane: :func:`copma510`, :class:`Crane` (closed-form FK, ``ik``/``ik_batch``/``ik_all``, ``reachable``,
  ``velocity_limits``, ``acceleration_limits``) and its :class:`LoadChart` (``crane.load_chart``);
- IK results: :class:`IKResult`, :class:`IKBatchResult`, :class:`IKBranch`;
- localization: :class:`Camera`, :class:`BasePose`, :class:`Site`, :func:`plan_pick`;
- timed motion (:mod:`robocrane.motion`; toppra, ``pip install "robocrane[motion]"``): :func:`time_parametrize`
  -> :class:`Trajectory`, :func:`swing` -> :class:`Swing`;
- the error hierarchy rooted at :class:`RobocraneError`.

The optional layers are subpackages: ``robocrane.env`` (``pip install "robocrane[env]"``) and
``robocrane.rl`` (``pip install "robocrane[rl]"``).

>>> import robocrane
>>> crane = robocrane.copma510()
>>> [round(float(v), 6) for v in crane.position(crane.home)]
[3.959798, 0.0, 10.159798]
>>> result = crane.ik([6.0, 2.0, 8.0])
>>> result.success, result.position_error < 1e-9
(True, True)
"""

from robocrane.dh import DHChain, DHLink, JointLimits, StandardDHRow, craig_from_standard
from robocrane.errors import (
    BackendUnavailableError,
    IKFailedError,
    InvalidInputError,
    JointLimitError,
    ModelFileError,
    NoContainerFoundError,
    RobocraneError,
    UnknownBackendError,
)
from robocrane.kinematics import Crane, copma510
from robocrane.kinematics.load_chart import LoadChart
from robocrane.kinematics.result import IKBatchResult, IKBranch, IKResult
from robocrane.localization import BasePose, Camera, PickPlan, Site, bbox_center, plan_pick
from robocrane.motion import Swing, Trajectory, swing, time_parametrize

__version__ = "0.1.0"

__all__ = [
    "BackendUnavailableError",
    "BasePose",
    "Camera",
    "Crane",
    "DHChain",
    "DHLink",
    "IKBatchResult",
    "IKBranch",
    "IKFailedError",
    "IKResult",
    "InvalidInputError",
    "JointLimitError",
    "JointLimits",
    "LoadChart",
    "ModelFileError",
    "NoContainerFoundError",
    "PickPlan",
    "RobocraneError",
    "Site",
    "StandardDHRow",
    "Swing",
    "Trajectory",
    "UnknownBackendError",
    "__version__",
    "bbox_center",
    "copma510",
    "craig_from_standard",
    "plan_pick",
    "swing",
    "time_parametrize",
]
