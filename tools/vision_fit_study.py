"""How well a container is placed from exact (or noisy) detector outputs: the box alone, or the box and its centre.

    python tools/vision_fit_study.py --data data/test --site examples/vision_site.toml [--noise 2] [--limit 150]

For every annotation of a rendered data set (``robocrane render-dataset``), the exact box and the exact
image of the container's centre (``center_px``), each coordinate plus Gaussian noise of ``--noise``
pixels, are placed on the ground by :func:`robocrane.vision.locate.locate_container` with the site file's
camera, as ``pick --image`` does: the picture was taken by a camera jittered within
``CAMERA_JITTER`` (docs/vision.md), which the pick does not know, so even exact inputs carry that error.
Printed per method: the horizontal distance to the true centre (median, 90th percentile, largest) and
the share within 0.3 m, and how far the jitter moved the image of the centre. No detector runs: this
measures the fit, not the network.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from robocrane.localization import Site
from robocrane.vision.locate import POINT_WEIGHT, locate_container


def main() -> None:
    """Fit every annotation both ways and print the error figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="data set folder with annotations.json (with center_px)")
    parser.add_argument("--site", required=True, help="the site file the data set was rendered on")
    parser.add_argument("--noise", type=float, default=0.0, help="noise sigma on every box edge and point [px]")
    parser.add_argument("--limit", type=int, default=0, help="only the first N images (0: all)")
    parser.add_argument("--seed", type=int, default=5, help="seed of the noise")
    parser.add_argument("--point-weight", type=float, default=POINT_WEIGHT, help="weight of the point's residuals")
    args = parser.parse_args()
    site = Site.from_file(args.site)
    coco = json.loads((Path(args.data) / "annotations.json").read_text(encoding="utf-8"))
    images = {im["id"]: im for im in (coco["images"][:args.limit] if args.limit else coco["images"])}
    rng = np.random.default_rng(args.seed)
    errors: dict[str, list[float]] = {"box": [], "box + point": [], "point (equation 7)": []}
    shifts: list[float] = []
    for ann in coco["annotations"]:
        im = images.get(ann["image_id"])
        if im is None:
            continue
        setup = site.setup(im["setup"])
        scale = float(im.get("scale", 1.0))
        x, y, w, h = ann["bbox"]
        box = np.array([x, y, x + w, y + h]) / scale + args.noise * rng.standard_normal(4)
        point = np.array(ann["center_px"]) / scale + args.noise * rng.standard_normal(2)
        truth = np.array(im["containers"][ann["container"]]["center"])
        shifts.append(float(np.hypot(*(np.array(ann["center_px"]) / scale - setup.camera.project(truth)))))
        placed = {"box": locate_container(setup.camera, box, setup.zone.z, zone=setup.zone).center,
                  "box + point": locate_container(setup.camera, box, setup.zone.z, zone=setup.zone,
                                                  center_px=point, point_weight=args.point_weight).center,
                  "point (equation 7)": setup.camera.back_project(point, truth[2])}
        for name, centre in placed.items():
            errors[name].append(float(np.hypot(*(centre - truth)[:2])))
    print(f"{len(errors['box'])} containers of {args.data}, noise {args.noise} px, the site file's camera; "
          f"point weight {args.point_weight}")
    print(f"the camera jitter moves the centre's image by {np.median(shifts):.2f} px (median), "
          f"{np.max(shifts):.2f} px at most (full-size pixels)")
    for name, values in errors.items():
        arr = np.array(values)
        print(f"{name:>19}: median {np.median(arr):.3f} m, p90 {np.percentile(arr, 90):.3f} m, "
              f"max {arr.max():.3f} m, within 0.3 m {100 * np.mean(arr <= 0.3):.1f} %")


if __name__ == "__main__":
    main()
