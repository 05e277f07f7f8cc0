"""The benchmark's figure: success against planning time, one panel per case, one marker per planner."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from robocrane._files import save_figure
from robocrane.errors import BackendUnavailableError
from robocrane.planning.benchmark import BenchmarkRow

__all__ = ["plot_benchmark"]

_MARKERS = {"ppo-i": "o", "scripted": "s", "rrtconnect": "^", "rrtstar": "v", "bitstar": "D"}


def plot_benchmark(rows: Sequence[BenchmarkRow], path: str | os.PathLike[str]) -> Path:
    """Draw each row at (median planning time, success), the bar to its 95th percentile, per case; save to ``path``.

    Raises:
        BackendUnavailableError: Without matplotlib.
        ModelFileError: If the file cannot be written.
    """
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover (a core dependency)
        raise BackendUnavailableError("plotting needs matplotlib: pip install matplotlib") from exc
    cases = sorted({r.case for r in rows})
    fig = Figure(figsize=(3.2 * len(cases), 3.4), layout="constrained")
    axes = fig.subplots(1, len(cases), sharey=True, squeeze=False)[0]
    planners = list(dict.fromkeys(r.planner for r in rows))
    colours = {p: f"C{i}" for i, p in enumerate(planners)}
    for ax, case in zip(axes, cases, strict=True):
        for r in (r for r in rows if r.case == case):
            ax.errorbar([r.planning_time_median_s], [r.success],
                        xerr=[[0.0], [max(r.planning_time_p95_s - r.planning_time_median_s, 0.0)]],
                        fmt=_MARKERS.get(r.planner, "x"), color=colours[r.planner], capsize=3, label=r.planner)
        ax.set_xscale("log")
        ax.set_title(f"case {case}")
        ax.set_xlabel("planning time [s] (median, bar to p95)")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("success (replay-confirmed)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(planners), frameon=False)
    return save_figure(fig, path, dpi=110)
