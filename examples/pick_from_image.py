"""From a zone camera's picture to the crane's joint command: render, detect, place, pick the nearest, plan.

A scene of three containers in the pick-up zone of setup 3 of ``examples/vision_site.toml`` is rendered
as the zone camera sees it (pyrender, the test lighting), the shipped detector finds the containers,
each is placed on the ground from its box, and the one nearest to the crane's slew axis is planned
for (Action Strategy 1). The script prints the truth beside what the pipeline found.

Run: python examples/pick_from_image.py         (needs pip install "robocrane[vision]")
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from robocrane.localization import Site
from robocrane.vision import load_detector, pick_from_image, render, sample_scene

SITE_FILE = Path(__file__).resolve().parent / "vision_site.toml"
SETUP = 3
SEED = 7


def main() -> None:
    site = Site.from_file(SITE_FILE)
    scene = sample_scene(site, SETUP, np.random.default_rng(SEED))
    picture = render(site, SETUP, scene, SEED, lighting="test")
    found = pick_from_image(site, SETUP, picture.image, load_detector())
    base = site.setup(SETUP).base
    truth = scene.centers[int(np.argmin(np.hypot(scene.centers[:, 0] - base.x, scene.centers[:, 1] - base.y)))]
    chosen = found.located[found.chosen].center
    print(f"{len(found.detections)} containers found; {found.why}")
    print(f"picked centre  {np.round(chosen, 3).tolist()} m (site frame)")
    print(f"true centre    {np.round(truth, 3).tolist()} m: {np.hypot(*(chosen - truth)[:2]):.3f} m apart")
    print(f"joint command  {np.round(found.plan.q, 4).tolist()} (rad, m); IK success: {found.plan.success}")


if __name__ == "__main__":
    main()
