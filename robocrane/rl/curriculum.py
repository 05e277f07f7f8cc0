"""A curriculum over the crane's setups: training draws more scenarios of the setups its episodes fail.

Measured (docs/rl.md, "What trains best here"): a policy that plateaus at 0.87-0.88 on CraneLift-v2 fails
nearly every scenario of one of the site's eight setups (the one whose slew axis lies next to the way from
the pick-up zone to the building) and solves the other seven; with the training pool uniform over setups,
that setup is an eighth of the episodes. :class:`SetupCurriculum` keeps a decaying count of the training
episodes that ended, and of those that succeeded, per setup, and after every update redraws the training
pool from the original one with each setup weighted by ``floor + failure rate`` (``floor`` keeps the solved
setups in training). The pool keeps its size; scenarios within a setup stay uniform.

``PPOConfig.curriculum`` switches it on; it needs the lifting vector env (its ``pool``, ``world`` and
``info["setup"]``). Its counts are not part of a checkpoint: a resumed run starts them afresh.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from robocrane.errors import InvalidInputError
from robocrane.rl.episodes import ending_flag

__all__ = ["SetupCurriculum"]


class SetupCurriculum:
    """Failure-weighted setups for the training pool of a lifting vector env.

    Args:
        envs: The lifting vector env (:class:`robocrane.env.CraneLiftVectorEnv`).
        seed: Seeds the pool's redraws (one generator for the run).
        floor: Weight every setup keeps on top of its failure rate.
        decay: Factor on the counts before each update's episodes are added (about 1 / (1 - decay) updates
            of memory).

    Raises:
        InvalidInputError: For an env without a scenario pool.
    """

    def __init__(self, envs: Any, seed: int, floor: float = 0.1, decay: float = 0.9) -> None:
        pool, world = getattr(envs, "pool", None), getattr(envs, "world", None)
        if pool is None or world is None:
            raise InvalidInputError("PPOConfig.curriculum needs the lifting env (robocrane.env.make_vec), "
                                    f"got {type(envs).__name__}")
        self.envs, self.base, self.floor, self.decay = envs, pool, float(floor), float(decay)
        self.row_of = {setup_id: row for row, setup_id in enumerate(world.setup_ids)}
        self.setups = len(world.setup_ids)
        self.ends = np.zeros(self.setups)
        self.wins = np.zeros(self.setups)
        self._ends = np.zeros(self.setups)
        self._wins = np.zeros(self.setups)
        self.rng = np.random.default_rng([seed, 2718])

    def record(self, done: npt.NDArray[np.bool_], valid: npt.NDArray[np.bool_], info: dict[str, Any]) -> None:
        """Count the training episodes that ended in this step, by setup."""
        ended = done & valid
        if not ended.any():
            return
        success = ending_flag(info, "is_success", len(done))
        for i in np.flatnonzero(ended):
            row = self.row_of[int(info["setup"][i])]
            self._ends[row] += 1.0
            self._wins[row] += float(success[i])

    def weights(self) -> npt.NDArray[np.float64]:
        """Each setup's weight, ``floor + failure rate`` (failure rate 1 for a setup not seen yet)."""
        failure = np.where(self.ends > 0, 1.0 - self.wins / np.maximum(self.ends, 1e-12), 1.0)
        out: npt.NDArray[np.float64] = self.floor + failure
        return out

    def update(self) -> None:
        """Fold this update's episodes into the counts and redraw the env's training pool."""
        self.ends = self.decay * self.ends + self._ends
        self.wins = self.decay * self.wins + self._wins
        self._ends[:] = 0.0
        self._wins[:] = 0.0
        rows = self.base.setup_row
        per_setup = np.bincount(rows, minlength=self.setups)
        p = self.weights()[rows] / per_setup[rows]
        draw = self.rng.choice(len(rows), size=len(rows), p=p / p.sum())
        self.envs.pool = self.base.take(np.sort(draw))
