"""How the pick's choices play out on a rendered data set: the smallest score considered and the fit test.

    python tools/vision_pick_study.py --data data/val --site examples/vision_site.toml [--limit N]

For every image with a container, the shipped detector's boxes from a score of 0.1 are placed on the ground
(:func:`robocrane.vision.locate.locate_container`, as ``pick --image`` does), once; then for every smallest score
of ``--scores`` and every largest fit residual of ``--residuals`` (:func:`robocrane.vision.pick.fits_container`;
1 keeps every box) the container nearest to the slew axis among the boxes kept is picked, and the study prints
how many picks land within 0.3 m of the true centre of the container nearest to the slew axis, and which miss.
It also prints, for the boxes from a score of 0.1, the fit residuals of the boxes that match a true box (IoU >=
0.5) and of those that do not. The choices of docs/vision.md were made with it on the validation renders (seed 2),
never on the test renders (seed 1).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from robocrane.localization import Site
from robocrane.vision.detector import load_detector, read_image
from robocrane.vision.evaluate import pick_cause
from robocrane.vision.locate import locate_container
from robocrane.vision.pick import fits_container


def main() -> None:
    """Place every box once, then print the picks of every choice."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="data set folder (robocrane render-dataset -o DIR)")
    parser.add_argument("--site", required=True, help="the site file the data set was rendered on")
    parser.add_argument("--limit", type=int, default=0, help="only the first N images (0: all)")
    parser.add_argument("--scores", default="0.1,0.15,0.2,0.25,0.3,0.35,0.4", help="smallest scores to try")
    parser.add_argument("--residuals", default="0.03,0.05,0.07,1", help="largest fit residuals to try")
    args = parser.parse_args()
    torch.set_num_threads(1)
    site = Site.from_file(args.site)
    detector = load_detector()
    root = Path(args.data)
    coco = json.loads((root / "annotations.json").read_text(encoding="utf-8"))
    images = coco["images"][:args.limit] if args.limit else coco["images"]
    boxes: dict[int, list[list[float]]] = {}
    for ann in coco["annotations"]:
        x, y, w, h = ann["bbox"]
        boxes.setdefault(ann["image_id"], []).append([x, y, x + w, y + h, ann["container"]])
    cases = []  # per image: (name, true centre to pick, true boxes, target box, [(score, fits(r), centre, radial)])
    residuals: dict[bool, list[float]] = {True: [], False: []}
    for im in images:
        if not im["containers"]:
            continue
        setup = site.setup(im["setup"])
        centres = np.array([c["center"] for c in im["containers"]])
        axis = np.array([setup.base.x, setup.base.y])
        target = int(np.argmin(np.hypot(*(centres[:, :2] - axis).T)))
        truth = np.array(boxes.get(im["id"], [])).reshape(-1, 5)
        target_box = int(np.flatnonzero(truth[:, 4] == target)[0]) if target in truth[:, 4] else -1
        rows = []
        for d in detector.detect(read_image(root / "images" / im["file_name"]), min_score=0.1):
            loc = locate_container(setup.camera, d.bbox, setup.zone.z, zone=setup.zone, center_px=d.center_px)
            size = max(float(d.bbox[2] - d.bbox[0]), float(d.bbox[3] - d.bbox[1]), 1.0)
            matched = any(pick_cause(truth[:, :4], k, [d.bbox], 0) == "placed" for k in range(len(truth)))
            residuals[matched].append(loc.residual / size)
            rows.append((d, loc, float(np.hypot(*(loc.center[:2] - axis)))))
        cases.append((im["file_name"], centres[target], truth[:, :4], target_box, rows))
    for kind, values in ((True, "matching a true box"), (False, "matching none")):
        arr = np.sort(residuals[kind])
        print(f"fit residual / box size of the {len(arr)} boxes {values}: median {np.median(arr):.3f}, "
              f"largest {arr.max():.3f}" if len(arr) else f"no boxes {values}")
        if not kind:
            print("  " + " ".join(f"{v:.3f}" for v in arr))
    for score in (float(v) for v in args.scores.split(",")):
        for residual in (float(v) for v in args.residuals.split(",")):
            misses = []
            for name, truth_centre, truth_boxes, target_box, rows in cases:
                kept = [(i, r) for i, (d, loc, r) in enumerate(rows)
                        if d.score >= score and fits_container(d, loc, residual)]
                if not kept:
                    misses.append(f"{name}: none")
                    continue
                chosen = min(kept, key=lambda item: item[1])[0]
                error = float(np.hypot(*(rows[chosen][1].center[:2] - truth_centre[:2])))
                if error > 0.3:
                    cause = "missed" if target_box < 0 else pick_cause(
                        truth_boxes, target_box, [rows[i][0].bbox for i, _ in kept], [i for i, _ in kept].index(chosen))
                    misses.append(f"{name}: {error:.2f} m {cause}")
            print(f"score >= {score:.2f}, residual <= {residual:.2f}: {len(cases) - len(misses)} of {len(cases)} "
                  f"within 0.3 m; {'; '.join(misses)}")


if __name__ == "__main__":
    main()
