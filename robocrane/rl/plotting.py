"""Figure 8 of the paper from run folders: normalized cumulative reward, actor loss, critic loss.

matplotlib is imported inside the function (``import robocrane.rl.plotting`` stays light).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._files import save_figure
from robocrane.errors import InvalidInputError

__all__ = ["plot_training"]


def _series(run: dict[str, Any], key: str) -> tuple[np.ndarray, np.ndarray]:
    steps = np.array([u["global_step"] for u in run["updates"]], dtype=np.float64)
    values = np.array([u[key] for u in run["updates"]], dtype=np.float64)
    return steps, values


def _smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over ``window`` finite values (NaN where an update saw no finished episode)."""
    out = np.full_like(values, np.nan)
    for i in range(len(values)):
        chunk = values[max(0, i - window + 1) : i + 1]
        chunk = chunk[np.isfinite(chunk)]
        if chunk.size:
            out[i] = chunk.mean()
    return out


def plot_training(
    runs: Sequence[dict[str, Any]], path: str | os.PathLike[str], labels: Sequence[str] | None = None, smooth: int = 5
) -> Path:
    """Draw Figure 8 (three panels, every run overlaid) and save it.

    The cumulative reward is each update's mean episode return, min-max normalized over all runs
    together (so curves stay comparable), then smoothed over ``smooth`` updates.

    Args:
        runs: Runs as returned by :func:`robocrane.rl.runs.read_run`.
        path: Output image (``.png``, ``.pdf``, ``.svg``).
        labels: Legend entries; default each run's preset, case and seed. Runs with one label share a colour.
        smooth: Trailing-mean window [updates].

    Returns:
        The written path.

    Raises:
        InvalidInputError: For no runs, a label count other than the run count, or a ``smooth`` that is
            not a positive integer.
        ModelFileError: When the image cannot be written (an existing file is left as it was).
    """
    if not runs:
        raise InvalidInputError("plot_training needs at least one run")
    if labels is not None and (isinstance(labels, str) or len(labels) != len(runs)):
        count = "a string" if isinstance(labels, str) else f"{len(labels)} labels"
        raise InvalidInputError(f"plot_training got {count} for {len(runs)} runs; give one label per run or None")
    if isinstance(smooth, bool) or not isinstance(smooth, int) or smooth < 1:
        raise InvalidInputError(f"smooth must be a positive integer [updates], got {smooth!r}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(labels) if labels is not None else [_label(run) for run in runs]
    all_returns = np.concatenate([_series(run, "episode_return")[1] for run in runs])
    finite = all_returns[np.isfinite(all_returns)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    span = high - low if high > low else 1.0
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    panels = (
        ("episode_return", "a) Normalized cumulative reward"),
        ("actor_loss", "b) Loss of actor network"),
        ("critic_loss", "c) Loss of critic network"),
    )
    colors: dict[str, Any] = {}
    for run, name in zip(runs, names, strict=True):
        # Runs sharing a label (e.g. seeds of one variant) share a colour and one legend entry.
        first = name not in colors
        color = colors.setdefault(name, f"C{len(colors) % 10}")
        for ax, (key, _) in zip(axes, panels, strict=True):
            steps, values = _series(run, key)
            if key == "episode_return":
                values = (values - low) / span
            ax.plot(steps, _smooth(values, smooth), label=name if first else None, color=color, linewidth=1.0,
                    alpha=0.85)
    for ax, (key, title) in zip(axes, panels, strict=True):
        ax.set_title(title)
        ax.set_xlabel("Training steps")
        ax.grid(alpha=0.3)
        if key == "critic_loss":
            ax.set_yscale("log")
    axes[0].set_ylim(-0.05, 1.05)
    axes[0].legend(fontsize=8, ncol=1 if len(colors) < 8 else 2)
    fig.tight_layout()
    try:
        return save_figure(fig, path, what="the training figure", dpi=120, make_parents=True)
    finally:
        plt.close(fig)


def _label(run: dict[str, Any]) -> str:
    settings = run.get("settings", {})
    seed = settings.get("seed")
    parts = [str(settings.get("preset", Path(run.get("path", "run")).name))]
    if settings.get("case") is not None:
        parts.append(f"case {settings['case']}")
    if seed is not None and not (isinstance(seed, float) and math.isnan(seed)):
        parts.append(f"seed {seed}")
    return ", ".join(parts)
