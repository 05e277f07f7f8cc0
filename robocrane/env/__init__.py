"""The lifting environment: collision-free container transport by the robotized crane (sections 3.4, 4.1, 5.1).

Needs the ``env`` extra (``pip install "robocrane[env]"``, gymnasium); ``import robocrane`` does not load it.

- :class:`CraneLiftEnv`: one environment, a :class:`gymnasium.Env` registered as ``robocrane/CraneLift-v2``.
- :func:`make_vec`: a native :class:`gymnasium.vector.VectorEnv` of N environments stepped as arrays.
- :class:`RewardParams`: p1..p7 of Table 3 and the reading of CR2.
- :func:`builtin_site`, :func:`load_site`: the sites of cases 1-4 and user site files.
- :class:`ScriptedPlanner`: the non-learned baseline (lift, traverse, lower).

>>> import numpy as np
>>> from robocrane.env import CraneLiftEnv
>>> env = CraneLiftEnv(case=1, pool_size=64)
>>> obs, info = env.reset(seed=0)
>>> obs.shape, obs.dtype, info["q"].shape
((14,), dtype('float32'), (7,))
"""

from __future__ import annotations

try:
    import gymnasium as _gymnasium
except ImportError as _exc:  # pragma: no cover - exercised without the extra
    from robocrane.errors import BackendUnavailableError

    raise BackendUnavailableError(
        'robocrane.env needs gymnasium: pip install "robocrane[env]"') from _exc

from robocrane.env.crane_env import CraneLiftEnv
from robocrane.env.planner import ScriptedPlanner
from robocrane.env.rewards import RewardParams
from robocrane.env.scenarios import Scenario
from robocrane.env.sites import CASES, LiftSite, Setup, builtin_site, load_site
from robocrane.env.step import LiftDynamics
from robocrane.env.vector_env import CraneLiftVectorEnv, make_vec

__all__ = [
    "CASES",
    "CraneLiftEnv",
    "CraneLiftVectorEnv",
    "LiftDynamics",
    "LiftSite",
    "RewardParams",
    "Scenario",
    "ScriptedPlanner",
    "Setup",
    "builtin_site",
    "load_site",
    "make_vec",
    "ENV_ID",
]

#: The gymnasium id of :class:`CraneLiftEnv`.
ENV_ID = "robocrane/CraneLift-v2"

if ENV_ID not in _gymnasium.registry:
    _gymnasium.register(id=ENV_ID, entry_point="robocrane.env.crane_env:CraneLiftEnv",
                        vector_entry_point="robocrane.env.vector_env:CraneLiftVectorEnv")
