"""Drawings of a crane: a side view (signed radius vs height) and a top view (x-y), with matplotlib.

matplotlib is imported inside the functions, so ``import robocrane`` never loads it, and figures are
built on :class:`matplotlib.figure.Figure` without pyplot, so no display backend is needed (Agg-safe).

>>> import robocrane
>>> from robocrane.plotting import plot_crane
>>> crane = robocrane.copma510()
>>> plot_crane(crane, [crane.home], "crane.png")  # doctest: +SKIP
PosixPath('crane.png')

The side view is drawn in the vertical plane of the slew: the signed radius ``R`` is the horizontal
distance from the slew axis along the direction the turntable faces (negative when the boom reaches
over the top, behind the slew axis). Lengths are in metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane._files import save_figure
from robocrane.errors import BackendUnavailableError, InvalidInputError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from robocrane.kinematics.crane import Crane

#: One colour per configuration (matplotlib's tab10, colour-blind friendly enough for three).
COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")
#: Line widths [pt] of the inner boom, the outer boom (d4) and the telescopes d5, d6, d7.
BOOM_WIDTHS = (6.0, 4.5, 3.6, 2.8, 2.0)
ENVELOPE_COLOR = "#9ecae1"
MIRROR_COLOR = "#deebf7"
GRID_STEP_M = 0.1


def _matplotlib() -> Any:
    try:
        import matplotlib
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise BackendUnavailableError("plotting needs matplotlib: pip install matplotlib") from exc
    return matplotlib, Figure


def crane_points(crane: Crane, q: Any) -> FloatArray:
    """The joint points of one configuration in the world, shape ``(7, 3)`` [m].

    Rows: the base on the slew axis, the inner-boom pivot, the knuckle, then the ends of d4, d5, d6
    and d7 (the last row is the boom tip).
    """
    frames = crane.chain.frames(crane.check_q(q))
    if frames.ndim != 3:
        raise InvalidInputError("crane_points takes one configuration of 7 joint values")
    origins = frames[:, :3, 3]
    return np.vstack([[0.0, 0.0, 0.0], origins[1], origins[3], origins[4:8]])


def _side(points: FloatArray, slew: float) -> tuple[FloatArray, FloatArray]:
    return points[:, 0] * math.cos(slew) + points[:, 1] * math.sin(slew), points[:, 2]


def draw_crane(crane: Crane, q: Any, ax_side: Axes | None = None, ax_top: Axes | None = None, *,
               envelope: bool = True, label: str | None = None, color: str | None = None) -> tuple[Any, Any]:
    """Draw one configuration on a side view and/or a top view.

    Args:
        crane: The crane.
        q: One configuration ``(7,)`` [rad, m]; joint limits are not enforced (a drawing may show a
            configuration beyond them).
        ax_side: Axes for the side view (signed radius vs height); a new figure with both views is
            made when both axes are None.
        ax_top: Axes for the top view (x, y).
        envelope: Also draw the reachable region faintly (see :func:`draw_envelope`).
        label: Legend entry; by default the joint values in degrees and metres.
        color: Matplotlib colour of this configuration.

    Returns:
        ``(ax_side, ax_top)``, either of which may be None when not drawn.

    Raises:
        InvalidInputError: If ``q`` is not 7 finite numbers.
    """
    arr = crane.check_q(q)
    if arr.shape != (7,):
        raise InvalidInputError("draw_crane takes one configuration of 7 joint values; use plot_crane for several")
    if ax_side is None and ax_top is None:
        _, figure_cls = _matplotlib()
        fig = figure_cls(figsize=(12, 5.5), layout="constrained")
        ax_side, ax_top = fig.subplots(1, 2, width_ratios=(1.35, 1.0))
    color = color or COLORS[0]
    label = default_label(arr) if label is None else label
    points = crane_points(crane, arr)
    if envelope:
        draw_envelope(crane, ax_side, ax_top, slew=float(arr[0]))
    if ax_side is not None:
        r, z = _side(points, float(arr[0]))
        _draw_booms(ax_side, r, z, color, label)
        _style(ax_side, "side view (vertical plane of the slew)", "signed radius R [m]", "height z [m]")
        ax_side.axhline(0.0, color="0.35", lw=1.0, zorder=0)
    if ax_top is not None:
        _draw_booms(ax_top, points[:, 0], points[:, 1], color, label, carrier_ms=7.0)
        _style(ax_top, "top view", "x [m]", "y [m]")
    return ax_side, ax_top


def _draw_booms(ax: Axes, u: FloatArray, v: FloatArray, color: str, label: str, carrier_ms: float = 13.0) -> None:
    ax.plot(u[:2], v[:2], color="0.45", lw=8.0, solid_capstyle="butt", zorder=2)  # turntable
    ax.plot(u[0], v[0], marker="s", ms=carrier_ms, color="0.3", zorder=2)         # carrier on the slew axis
    for i, width in enumerate(BOOM_WIDTHS):                                       # inner boom, d4 .. d7
        ax.plot(u[i + 1:i + 3], v[i + 1:i + 3], color=color, lw=width, solid_capstyle="round", zorder=3,
                alpha=1.0 if i < 2 else 0.8, label=label if i == 0 else None)
    ax.plot(u[1:3], v[1:3], "o", ms=6, mfc="white", mec="black", zorder=4)      # luff and fold joints
    ax.plot(u[3:6], v[3:6], "|", ms=9, color="black", zorder=4)                   # telescope joints
    ax.plot(u[6], v[6], marker="*", ms=13, mfc=color, mec="black", zorder=5)      # boom tip
    ax.annotate(f"tip ({round(u[6], 2) + 0.0:.2f}, {round(v[6], 2) + 0.0:.2f}) m", (u[6], v[6]),  # no "-0.00"
                textcoords="offset points",
                xytext=(6, 6), fontsize=8, color=color)


def _style(ax: Axes, title: str, xlabel: str, ylabel: str) -> None:
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, color="0.9", lw=0.6)


def default_label(q: FloatArray) -> str:
    """A legend entry for ``q``: the three angles in degrees and the four extensions in metres."""
    angles = ", ".join(f"{math.degrees(v):.0f}" for v in q[:3])
    ext = ", ".join(f"{v:.1f}" for v in q[3:])
    return f"theta = ({angles}) deg, d = ({ext}) m"


def draw_envelope(crane: Crane, ax_side: Axes | None, ax_top: Axes | None = None, *, slew: float = 0.0) -> None:
    """Draw the reachable region of the boom tip faintly behind the crane.

    The side view shows the workspace cut by the vertical plane of the slew angle ``slew`` [rad]: the
    points of that plane the tip reaches at some slew angle (``crane.reachable`` on a 0.1 m grid); the
    top view shows the circle of greatest horizontal reach. When the workspace test is unavailable,
    sampled FK of configurations within the limits is drawn instead.
    """
    reach = crane.l3 + crane.extension_range[1]
    r = np.arange(-reach - 0.5, reach + 0.5, GRID_STEP_M)
    z = np.arange(crane.l1 - reach - 0.5, crane.l1 + reach + 0.5, GRID_STEP_M)
    grid_r, grid_z = np.meshgrid(r, z)
    points = np.stack([grid_r * math.cos(slew), grid_r * math.sin(slew), grid_z], axis=-1)
    try:
        inside = np.asarray(crane.reachable(points), dtype=float)
    except (ImportError, AttributeError, NotImplementedError):
        inside = None
    if inside is not None:
        if ax_side is not None:
            ax_side.contourf(grid_r, grid_z, inside, levels=[0.5, 1.5], colors=[ENVELOPE_COLOR], alpha=0.35, zorder=0)
            ax_side.contour(grid_r, grid_z, inside, levels=[0.5], colors=[ENVELOPE_COLOR], linewidths=0.8, zorder=0)
            ax_side.fill([], [], color=ENVELOPE_COLOR, alpha=0.35, label="reachable by the boom tip (any slew angle)")
        radius = float(np.abs(grid_r[inside > 0.5]).max()) if inside.any() else 0.0
    else:
        q = crane.random_configurations(20_000, np.random.default_rng(0))
        tip = crane.position(q)
        signed = tip[:, 0] * np.cos(q[:, 0]) + tip[:, 1] * np.sin(q[:, 0])
        if ax_side is not None:
            ax_side.plot(signed, tip[:, 2], ",", color=ENVELOPE_COLOR, alpha=0.5, zorder=0,
                         label="sampled boom-tip positions")
        radius = float(np.hypot(tip[:, 0], tip[:, 1]).max())
    if ax_top is not None and radius > 0.0:
        angle = np.linspace(0.0, 2.0 * math.pi, 361)
        ax_top.fill(radius * np.cos(angle), radius * np.sin(angle), color=ENVELOPE_COLOR, alpha=0.2, zorder=0,
                    label=f"greatest reach {radius:.1f} m")


def plot_crane(crane: Crane, configurations: Any, path: str | Path, *, labels: Sequence[str] | None = None,
               envelope: bool = True, title: str | None = None, dpi: int = 150) -> Path:
    """Draw one or more configurations side by side (side and top view) and save the figure.

    Args:
        crane: The crane.
        configurations: One configuration ``(7,)`` or several ``(k, 7)`` [rad, m].
        path: Output image; the format follows the suffix (.png, .svg, .pdf).
        labels: One legend entry per configuration (default: the joint values).
        envelope: Draw the reachable region faintly (in the plane of the first configuration's slew).
        title: Figure title (default: the crane's name).
        dpi: Resolution of raster formats.

    Returns:
        The path written.

    Raises:
        InvalidInputError: On malformed configurations or a label count that does not match.
        ModelFileError: If the file cannot be written.
    """
    qs = crane.check_q(configurations).reshape(-1, 7)
    if labels is not None and len(labels) != len(qs):
        raise InvalidInputError(f"got {len(labels)} labels for {len(qs)} configurations")
    _, figure_cls = _matplotlib()
    fig = figure_cls(figsize=(12, 5.5), layout="constrained")
    ax_side, ax_top = fig.subplots(1, 2, width_ratios=(1.35, 1.0))
    for i, q in enumerate(qs):
        draw_crane(crane, q, ax_side, ax_top, envelope=envelope and i == 0, color=COLORS[i % len(COLORS)],
                   label=None if labels is None else labels[i])
    ax_side.legend(loc="lower left", fontsize=8, framealpha=0.9)
    handles, names = ax_top.get_legend_handles_labels()
    keep = [(h, n) for h, n in zip(handles, names, strict=True) if n.startswith("greatest reach")]
    if keep:
        ax_top.legend(*zip(*keep, strict=True), loc="lower left", fontsize=8, framealpha=0.9)
    fig.suptitle(title if title is not None else f"{crane.name}: boom tip and links [m]")
    return save_figure(fig, path, dpi=dpi)


def workspace_figure(crane: Crane, *, step_m: float = 0.05) -> Any:
    """The figure of :func:`plot_workspace`: side view (signed R, z) and top view of the reach envelope [m].

    The side view is the vertical plane through the slew axis at the home slew angle. It fills the exact
    region of :func:`robocrane.kinematics.workspace.envelope_rz` (reached at that slew angle: positive R in
    front of the slew axis, negative R over the top) and, lighter, its mirror image -R (reached after
    slewing 180 degrees, when the slew window allows it): together, every point of the plane the boom tip
    reaches at some slew angle, as ``crane.reachable`` says (issue 14: the mirror image was missing). The
    top view shades the horizontal radii the tip reaches at some height (from a ``step_m`` grid of the same
    exact test), for every azimuth.
    """
    from robocrane.kinematics import workspace

    _, figure_cls = _matplotlib()
    fig = figure_cls(figsize=(12, 5.5), layout="constrained")
    ax_side, ax_top = fig.subplots(1, 2, width_ratios=(1.35, 1.0))
    lines = workspace.envelope_rz(crane, step_m)
    home_slew = float(crane.home[0])
    if _slew_allows(crane, home_slew + math.pi) or _slew_allows(crane, home_slew - math.pi):
        for i, line in enumerate(lines):
            ax_side.fill(-line[:, 0], line[:, 1], color=MIRROR_COLOR, zorder=0,
                         label="reachable after slewing 180 deg" if i == 0 else None)
            ax_side.plot(-line[:, 0], line[:, 1], color="#3182bd", linewidth=0.8, linestyle="--", zorder=0)
    for i, line in enumerate(lines):
        ax_side.fill(line[:, 0], line[:, 1], color=ENVELOPE_COLOR, alpha=0.8, zorder=0,
                     label="reachable at the home slew angle" if i == 0 else None)
        ax_side.plot(line[:, 0], line[:, 1], color="#3182bd", linewidth=1.0, zorder=1)
    draw_crane(crane, crane.home, ax_side, None, envelope=False, color=COLORS[0], label="home")
    ax_side.set_title("side view: vertical plane through the slew axis, every slew angle")
    inner, outer = _horizontal_reach(crane, step_m)
    angle = np.linspace(0.0, 2.0 * math.pi, 361)
    ring_x = np.concatenate([outer * np.cos(angle), inner * np.cos(angle[::-1])])
    ring_y = np.concatenate([outer * np.sin(angle), inner * np.sin(angle[::-1])])
    ax_top.fill(ring_x, ring_y, color=ENVELOPE_COLOR, alpha=0.45, zorder=0,
                label=f"horizontal reach {inner:.2f} m to {outer:.2f} m")
    draw_crane(crane, crane.home, None, ax_top, envelope=False, color=COLORS[0], label="home")
    ax_side.legend(loc="lower left", fontsize=8, framealpha=0.9)
    ax_top.legend(loc="lower left", fontsize=8, framealpha=0.9)
    low, high = workspace.reach_limits(crane)
    fig.suptitle(f"{crane.name}: reach envelope of the boom tip [m] "
                 f"(distance from the inner-boom pivot {low:.2f} m to {high:.2f} m)")
    return fig


def _slew_allows(crane: Crane, angle: float) -> bool:
    """Whether some turn of ``angle`` [rad] (plus a multiple of 360 deg) lies in the slew window."""
    lo, hi = float(crane.limits.lower[0]), float(crane.limits.upper[0])
    turn = lo + (angle - lo) % (2.0 * math.pi)
    return turn <= hi


def plot_workspace(crane: Crane, path: str | Path, *, step_m: float = 0.05, dpi: int = 150) -> Path:
    """Draw the exact reach envelope of the boom tip (:func:`workspace_figure`) and save it.

    Raises:
        ModelFileError: If the file cannot be written.
    """
    return save_figure(workspace_figure(crane, step_m=step_m), path, dpi=dpi)


def _horizontal_reach(crane: Crane, step_m: float) -> tuple[float, float]:
    """Least and greatest horizontal distance of a reachable tip from the slew axis [m] (grid of ``step_m``)."""
    from robocrane.kinematics import workspace

    reach = crane.l3 + crane.extension_range[1]
    r = np.arange(-reach - step_m, reach + step_m, step_m)
    z = np.arange(crane.l1 - reach - step_m, crane.l1 + reach + step_m, step_m)
    grid_r, grid_z = np.meshgrid(r, z)
    columns = np.asarray(workspace.reachable_rz(crane, grid_r, grid_z)).any(axis=0)
    radii = np.abs(r[columns])
    return (float(radii.min()), float(radii.max())) if radii.size else (0.0, 0.0)
