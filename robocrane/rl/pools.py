"""The three scenario pools of training, choosing and reporting (docs/rl.md, "Three pools").

Each case's site gives three pools of scenarios the scripted planner solves, drawn with three pool seeds
(:func:`robocrane.env.pool.scenario_pool`), so that no scenario is in two of them:

- **training** (pool seed 0, 2,048 scenarios): training's episodes;
- **validation** (pool seed 1, 1,000): every choice, budgets, seeds, checkpoints and hyperparameters
  (training's periodic evaluations);
- **test** (pool seed 2, 1,000): the reported results (``robocrane evaluate``'s default), never a choice.

This module imports nothing heavy, so sweep files are checked without torch or gymnasium.
"""

from __future__ import annotations

__all__ = ["EVAL_SEED", "POOLS", "POOL_SCENARIOS", "TRAINING_SCENARIOS"]

#: The pool seed of each scenario pool.
POOLS = {"training": 0, "validation": 1, "test": 2}

#: Scenarios in the training pool (the lifting env's default ``pool_size``).
TRAINING_SCENARIOS = 2048

#: Scenarios in the validation and in the test pool.
POOL_SCENARIOS = 1000

#: The reset seed of an evaluation's vector env (and of one that draws its scenarios with ``seed=``); far
#: from the training seeds, whose sub-environments use seeds ``seed + i``.
EVAL_SEED = 1_000_000
