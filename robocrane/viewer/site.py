"""Drawing a lifting site and a scenario: ground, building, obstacles, carrier, zones, containers, target.

Everything comes from the site file (:class:`robocrane.env.LiftSite`, site frame: x east, y north, z up,
metres) and the scenario (:class:`robocrane.env.Scenario`); boxes are axis-aligned, as in the
environment. Colours: modules beige, walls grey, the guardrail red, timber brown, the crane's carrier
dark grey, the pick-up zone green and the target slots red on their floors (both translucent), the
containers on the ground blue-grey, the target a translucent red container, the hook's planned start a
translucent green one.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from robocrane.viewer.scene import box

__all__ = ["KIND_COLORS", "draw_site"]

#: Colour of each kind of site box (others: grey). None of them is the crane's yellow.
KIND_COLORS = {"module": 0xC8B8A0, "wall": 0x6B6B6B, "guardrail": 0xB03A2E, "timber": 0x6E4B3A}
CARRIER_COLOR = 0x3A3A3A
GROUND_COLOR = 0x8A9A7B
PICKUP_COLOR = 0x27AE60
TARGET_COLOR = 0xE74C3C
CONTAINER_COLOR = 0x5D6D7E
_ZONE_THICKNESS_M = 0.06


def draw_site(vis: Any, site: Any, setup: Any, scenario: Any, *, path: Any | None = None) -> None:
    """Draw ``site`` with the crane at ``setup`` and the containers of ``scenario``.

    Args:
        vis: The meshcat visualizer.
        site: The :class:`~robocrane.env.LiftSite`.
        setup: The crane's :class:`~robocrane.env.Setup` (its carrier, pick-up zone and target slots).
        scenario: The :class:`~robocrane.env.Scenario` (start, target, the other containers' centres).
        path: Planned or flown hook positions ``(N, 3)`` [m], drawn as a line; None for none.
    """
    lo, hi = np.asarray(site.workspace_lo, dtype=float), np.asarray(site.workspace_hi, dtype=float)
    box(vis, "site/ground", (lo[0], lo[1], -0.1), (hi[0], hi[1], 0.0), GROUND_COLOR)
    for i, (b_lo, b_hi, kind) in enumerate(zip(site.box_lo, site.box_hi, site.box_kinds, strict=True)):
        box(vis, f"site/{kind}/{i}", b_lo, b_hi, KIND_COLORS.get(kind, 0x999999))
    for i, (c_lo, c_hi) in enumerate(zip(setup.carrier_lo, setup.carrier_hi, strict=True)):
        box(vis, f"site/carrier/{i}", c_lo, c_hi, CARRIER_COLOR)
    p_lo, p_hi = np.asarray(setup.pickup_lo, dtype=float), np.asarray(setup.pickup_hi, dtype=float)
    box(vis, "site/pickup_zone", (p_lo[0], p_lo[1], 0.0), (p_hi[0], p_hi[1], _ZONE_THICKNESS_M), PICKUP_COLOR, 0.35)
    size = np.asarray(site.container_size, dtype=float)
    half = size / 2
    for i, (x, y, z) in enumerate(np.asarray(setup.slots, dtype=float).tolist()):
        box(vis, f"site/target_zone/{i}", (x - half[0], y - half[1], z), (x + half[0], y + half[1],
                                                                            z + _ZONE_THICKNESS_M), TARGET_COLOR, 0.35)
    for i, centre in enumerate(np.asarray(scenario.others, dtype=float)):
        box(vis, f"site/containers/{i}", centre - half, centre + half, CONTAINER_COLOR)
    for name, hook, color, opacity in (("target", scenario.target, TARGET_COLOR, 0.45),
                                       ("start", scenario.start, PICKUP_COLOR, 0.25)):
        top = np.asarray(hook, dtype=float)  # the hook holds the container's top face centre
        box(vis, f"site/{name}", top - [half[0], half[1], size[2]], top + [half[0], half[1], 0.0], color, opacity)
    if path is not None and len(path) > 1:
        import meshcat.geometry as g

        points = np.asarray(path, dtype=np.float32).T
        vis["robocrane/site/hook_path"].set_object(
            g.Line(g.PointsGeometry(points), g.LineBasicMaterial(color=0x8E44AD, linewidth=2)))
