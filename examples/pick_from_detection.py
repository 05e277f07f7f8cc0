"""From a (synthetic) container detection to the crane's joint command: Action Strategy 1, end to end.

A container stands in the pick-up zone of setup 3 of ``examples/site.toml``. Its top centre is
projected with the zone camera (equation 7) and a detection box is drawn around that pixel, as a
detector would report it. The pipeline then back-projects the box centre onto the lidar height,
adds the hook clearance, converts the point to the crane's frame and solves the IK.

Run: python examples/pick_from_detection.py
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from robocrane.localization import Site, plan_pick

SITE_FILE = Path(__file__).resolve().parent / "site.toml"
SETUP = 3
CONTAINER_HEIGHT = 2.6  # [m], a 6 m x 2.5 m x 2.6 m modular container
CLEARANCE = 2.0  # [m], hook approach point above the container top


def main() -> None:
    site = Site.from_file(SITE_FILE)
    setup = site.setup(SETUP)
    # The ground truth of the synthetic scene: the container's top centre, 1 m off the zone centre.
    top_centre = setup.zone.center + np.array([1.0, -0.5, CONTAINER_HEIGHT])
    u, v = setup.camera.project(top_centre)
    bbox = (u - 70.0, v - 45.0, u + 70.0, v + 45.0)  # the detector's box [px], centred on the container
    lidar_z = setup.zone.z + CONTAINER_HEIGHT  # what the zone's lidar reads: the container top [m]

    plan = plan_pick(site, SETUP, bbox, lidar_z, clearance=CLEARANCE, q0=site.crane.home)

    print(f"site {site.name!r}, setup {SETUP}: crane at ({setup.base.x:g}, {setup.base.y:g}) m, "
          f"heading {math.degrees(setup.base.heading):g} deg")
    print("detection box [px]:    " + ", ".join(f"{c:.1f}" for c in bbox))
    print(f"box centre [px]:       ({plan.pixel[0]:.2f}, {plan.pixel[1]:.2f})")
    print(f"container top, site:   {np.round(plan.point_site, 6).tolist()} m "
          f"(truth {np.round(top_centre, 6).tolist()})")
    print(f"approach point, site:  {np.round(plan.approach_site, 6).tolist()} m")
    print(f"boom-tip target, crane frame: {np.round(plan.target_crane, 6).tolist()} m")
    if not plan.success:
        raise SystemExit(f"pick failed: {plan.reason}")
    print("joint command:")
    for name, kind, value in zip(site.crane.joint_names, site.crane.joint_kinds, plan.q, strict=True):
        shown, unit = (value, "m") if kind == "prismatic" else (math.degrees(value), "deg")
        print(f"  {name:6s} {shown:10.4f} {unit}")
    miss = float(np.linalg.norm(plan.tip_site - plan.approach_site))
    print(f"boom tip by FK, site: {np.round(plan.tip_site, 6).tolist()} m; {miss:.2e} m from the approach point")
    if miss > 1e-6:
        raise SystemExit("the boom tip misses the approach point")


if __name__ == "__main__":
    main()
