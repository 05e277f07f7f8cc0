"""A timed trajectory drawn against its limits: q(t) and qd(t) per joint, the load's swing and the chart's utilization.

matplotlib is imported inside the function and the figure is built without pyplot (no display needed).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._files import save_figure
from robocrane.errors import BackendUnavailableError, InvalidInputError
from robocrane.motion.swing import Swing
from robocrane.motion.trajectory import Trajectory

__all__ = ["plot_trajectory"]

LIMIT_STYLE = {"color": "#d62728", "lw": 1.0, "ls": "--"}
LINE_COLOR = "#1f77b4"


def plot_trajectory(trajectory: Trajectory, path: str | Path, *, swing: Swing | None = None,
                    utilization: Any = None, mass_kg: float | None = None) -> Path:
    """Draw ``trajectory`` to ``path`` (.png, .svg, .pdf): one row per joint, q(t) left and qd(t) right.

    Joint values are drawn against their lower and upper limits and velocities against +-the velocity
    limit, in degrees for the three angles and metres for the telescopes. With ``swing`` the bottom-left
    panel draws the swing angle [deg] (the motion's end marked); with ``utilization`` (one value per
    sample) the bottom-right one draws load / rated capacity against the 1.0 of the chart.

    Raises:
        InvalidInputError: When ``utilization`` does not hold one value per sample.
        ModelFileError: When the figure cannot be written (an unknown suffix, an unwritable path).
    """
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - a dependency of the motion extra
        raise BackendUnavailableError("plotting needs matplotlib: pip install matplotlib") from exc
    if not isinstance(trajectory, Trajectory):
        raise InvalidInputError(f"plot_trajectory takes a Trajectory, got {trajectory!r}")
    crane, t = trajectory.crane, trajectory.t
    util = None if utilization is None else np.asarray(utilization, dtype=np.float64)
    if util is not None and util.shape != t.shape:
        raise InvalidInputError(f"utilization must hold one value per sample ({t.size}), got shape {util.shape}")
    fig = Figure(figsize=(11.0, 15.0), layout="constrained")
    axes = fig.subplots(8, 2, sharex=True)
    for j, name in enumerate(crane.joint_names):
        revolute = crane.joint_kinds[j] == "revolute"
        scale, unit = (180.0 / math.pi, "deg") if revolute else (1.0, "m")
        left, right = axes[j]
        left.plot(t, trajectory.q[:, j] * scale, color=LINE_COLOR)
        for limit in (crane.limits.lower[j], crane.limits.upper[j]):
            left.axhline(limit * scale, **LIMIT_STYLE)
        left.set_ylabel(f"{name} [{unit}]")
        vmax = crane.velocity_limits[j] * scale
        right.plot(t, trajectory.qd[:, j] * scale, color=LINE_COLOR)
        right.axhline(vmax, **LIMIT_STYLE)
        right.axhline(-vmax, **LIMIT_STYLE)
        right.set_ylabel(f"{name} speed [{unit}/s]")
    swing_ax, util_ax = axes[7]
    if swing is not None:
        swing_ax.plot(swing.t, np.degrees(swing.angle), color=LINE_COLOR)
        swing_ax.axvline(swing.duration, color="0.5", lw=1.0, ls=":")
        swing_ax.set_title(f"swing, rope {swing.rope_length:g} m: peak {math.degrees(swing.peak):.1f} deg, "
                           f"residual {math.degrees(swing.residual):.1f} deg", fontsize=9)
    swing_ax.set_ylabel("swing [deg]")
    if util is not None:
        util_ax.plot(t, util, color=LINE_COLOR)
        util_ax.axhline(1.0, **LIMIT_STYLE)
        shown = "" if mass_kg is None else f"{mass_kg:g} kg, "
        util_ax.set_title(f"load chart utilization ({shown}peak {float(np.max(util)):.2f})", fontsize=9)
        util_ax.set_ylim(0.0, max(1.1, float(np.max(util[np.isfinite(util)], initial=0.0)) * 1.05))
    util_ax.set_ylabel("load / capacity")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    for ax in axes.ravel():
        ax.grid(True, lw=0.3)
    fig.suptitle(f"{crane.name}: {trajectory.duration:.1f} s trajectory, {t.size} samples (limits dashed)")
    return save_figure(fig, path, what="the trajectory plot")
