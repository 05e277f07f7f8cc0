"""Drawing an episode: a top view and a side view of the site, the containers, the hook's path and the crane.

Needs matplotlib (a core dependency); imported only when drawing (``CraneLiftEnv.render``, ``robocrane env render``,
``robocrane lift -o``).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._files import save_figure

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.env.crane_env import CraneLiftEnv

__all__ = ["render_figure", "render_rgb", "run_episode", "save_episode"]

_COLORS = {"module": "#c8b48c", "wall": "#6b6b6b", "guardrail": "#d9822b", "timber": "#8c5a2b"}


def run_episode(env: CraneLiftEnv, policy: Callable[[np.ndarray], Any], seed: int | None = None) -> dict[str, Any]:
    """Reset ``env`` with ``seed`` and run ``policy`` (observation -> action) to the episode's end.

    Returns:
        ``{"steps", "return", "success", "collision", "out_of_workspace", "truncated"}``.
    """
    obs, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += float(reward)
        steps += 1
    return {"steps": steps, "return": total, "success": bool(info["is_success"]),
            "collision": bool(info["collision"]), "out_of_workspace": bool(info["out_of_workspace"]),
            "truncated": bool(truncated)}


def render_figure(env: CraneLiftEnv) -> Any:
    """A matplotlib figure of the current episode: top view (x, y) and side view (x, z) [m]."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 6.0), dpi=100)
    top, side = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.0]})
    site, world = env.world.site, env.world
    _boxes(top, site.box_lo, site.box_hi, site.box_kinds, axes=(0, 1))
    _boxes(side, site.box_lo, site.box_hi, site.box_kinds, axes=(0, 2))
    setup = site.setups[env.setup_row]
    for s in site.setups:
        used = s.id in site.case_setups
        top.plot(s.base.x, s.base.y, "^", color="black" if used else "0.7", ms=7)
        top.annotate(str(s.id), (s.base.x, s.base.y), textcoords="offset points", xytext=(4, 4), fontsize=8,
                     color="black" if used else "0.6")
    lo, hi = setup.pickup_lo, setup.pickup_hi
    top.add_patch(_rect((lo[0], lo[1]), hi[0] - lo[0], hi[1] - lo[1], fill=False, ls="--", ec="tab:green"))
    for c_lo, c_hi in zip(setup.carrier_lo, setup.carrier_hi, strict=True):
        top.add_patch(_rect((c_lo[0], c_lo[1]), *(c_hi - c_lo)[:2], fc="0.3", ec="black"))
        side.add_patch(_rect((c_lo[0], c_lo[2]), c_hi[0] - c_lo[0], c_hi[2] - c_lo[2], fc="0.3", ec="black"))
    size = world.size
    for center in env.others:
        _container(top, side, center, size, fc="tab:blue", alpha=0.6)
    start_c = np.array(env.start) - [0, 0, size[2] / 2]
    target_c = np.array(env.target) - [0, 0, size[2] / 2]
    hook_c = np.array(env.hook) - [0, 0, size[2] / 2]
    _container(top, side, start_c, size, fc="none", ec="tab:green", lw=1.5)
    _container(top, side, target_c, size, fc="none", ec="tab:red", lw=1.5, ls="--")
    _container(top, side, hook_c, size, fc="tab:orange", alpha=0.5, ec="tab:orange")
    path = np.array(env.path)
    top.plot(path[:, 0], path[:, 1], "-", color="tab:purple", lw=1.5, label="hook path")
    side.plot(path[:, 0], path[:, 2], "-", color="tab:purple", lw=1.5)
    booms = _booms(env)
    top.plot(booms[:, 0], booms[:, 1], "-o", color="black", lw=2, ms=3, label="crane")
    side.plot(booms[:, 0], booms[:, 2], "-o", color="black", lw=2, ms=3)
    side.plot([booms[-1, 0], env.hook[0]], [booms[-1, 2], env.hook[2]], ":", color="black", lw=1)
    side.axhline(0.0, color="0.4", lw=1)
    for ax, (xl, yl) in ((top, ("x [m]", "y [m]")), (side, ("x [m]", "z [m]"))):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3, alpha=0.5)
    top.set_title(f"{site.name}: setup {setup.id}, step {env.steps} (top view)")
    side.set_title("side view (looking north)")
    fig.legend(handles=legend_handles(top), loc="lower center", fontsize=8, ncol=5, frameon=False)
    fig.tight_layout(rect=(0.0, 0.13, 1.0, 1.0))  # the legend below both views
    return fig


def legend_handles(ax: Any) -> list[Any]:
    """The legend of :func:`render_figure`: every kind of thing drawn, by its colour and line."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    lines, _ = ax.get_legend_handles_labels()  # the hook path and the crane
    return [*lines,
            *(Patch(fc=color, ec="0.35", alpha=0.55, label=f"{kind} (obstacle)") for kind, color in _COLORS.items()),
            Patch(fc="tab:blue", alpha=0.6, label="containers on the ground"),
            Patch(fc="none", ec="tab:green", lw=1.5, label="start (container)"),
            Patch(fc="none", ec="tab:red", lw=1.5, ls="--", label="target (container)"),
            Patch(fc="tab:orange", alpha=0.5, ec="tab:orange", label="load on the hook"),
            Patch(fc="none", ec="tab:green", ls="--", label="pick-up zone"),
            Patch(fc="0.3", ec="black", label="crane carrier"),
            Line2D([], [], marker="^", ls="", color="black", label="setup positions (grey: other cases)")]


def render_rgb(env: CraneLiftEnv) -> np.ndarray:
    """The figure of :func:`render_figure` as an ``(H, W, 3)`` uint8 image."""
    fig = render_figure(env)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def save_episode(env: CraneLiftEnv, path: str | os.PathLike[str]) -> Path:
    """Write the figure of the current episode to ``path`` (PNG, SVG or PDF by the suffix)."""
    return save_figure(render_figure(env), path, what="the episode figure", make_parents=True)


def _booms(env: CraneLiftEnv) -> np.ndarray:
    """The crane as a polyline [m, site]: the column's foot, the pivot, the knuckle and the tip."""
    w = env.world
    base = w.site.setups[env.setup_row].base
    pivot = np.array([0.0, 0.0, w.crane.l1])
    slew, luff = env.q[0], env.q[1]
    knuckle = pivot + w.crane.l3 * np.array([np.cos(luff) * np.cos(slew), np.cos(luff) * np.sin(slew), -np.sin(luff)])
    tip = [env.hook[0], env.hook[1], env.hook[2] + w.rope_length]
    return np.array([[base.x, base.y, 0.0], base.site_from_crane(pivot), base.site_from_crane(knuckle), tip])


def _rect(xy: tuple[float, float], width: float, height: float, **kw: Any) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle(xy, width, height, **kw)


def _boxes(ax: Any, lo: np.ndarray, hi: np.ndarray, kinds: tuple[str, ...], axes: tuple[int, int]) -> None:
    i, j = axes
    for a, b, kind in zip(lo, hi, kinds, strict=True):
        ax.add_patch(_rect((a[i], a[j]), b[i] - a[i], b[j] - a[j], fc=_COLORS.get(kind, "0.6"), ec="0.35",
                           lw=0.4, alpha=0.55))


def _container(top: Any, side: Any, center: np.ndarray, size: np.ndarray, **kw: Any) -> None:
    top.add_patch(_rect((center[0] - size[0] / 2, center[1] - size[1] / 2), size[0], size[1], **kw))
    side.add_patch(_rect((center[0] - size[0] / 2, center[2] - size[2] / 2), size[0], size[2], **kw))
