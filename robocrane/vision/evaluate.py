"""Measure the detector on a rendered data set: COCO mAP, box-centre errors, and the pick's position errors.

    python -m robocrane.vision.evaluate --data DIR [--weights FILE] [--site FILE] [--threads 1] [-o report.json]

- ``map50`` and ``map`` (mAP@0.5 and mAP@[.5:.95]) by pycocotools' COCOeval on ``DIR/annotations.json``;
- ``centre_error_px``: for every true box, the distance between its centre and the centre of the best
  detection overlapping it by IoU >= 0.5 (median, 90th percentile, largest), and ``missed``, the true
  boxes with no such detection; ``point_error_px``: for the same matches, the distance between the
  detection's ``center_px`` and the annotated image of the container's centre;
- with ``--site`` (the site the data set was rendered on): ``pick_error_m``, for every image with a
  container, the horizontal distance between the centre of the container :func:`~robocrane.vision.pick_from_image`
  picks and the true centre of the container nearest to the crane's slew axis (the one to pick);
  ``wrong_container`` counts the picks of a box that is not the container to pick's and ``not_found`` the
  images with none found; ``pick_failures`` lists every pick more than 0.3 m off with its cause
  (:func:`pick_cause`): ``"missed"`` (no box the pick considered matches the container to pick, so another box
  was picked), ``"ranked"`` (one does, but another was placed nearer to the slew axis) or ``"placed"`` (the
  right container's box, placed more than 0.3 m off). A box matches the true box it overlaps most, by IoU >= 0.5.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._files import output_file
from robocrane.errors import ModelFileError, NoContainerFoundError, RobocraneError
from robocrane.localization import Site
from robocrane.vision.detector import Detector, load_detector, read_image

__all__ = ["evaluate", "pick_cause"]


def _iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    lt, rb = np.maximum(a[:, None, :2], b[None, :, :2]), np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.clip(rb - lt, 0, None).prod(axis=2)
    area_a, area_b = (a[:, 2:] - a[:, :2]).prod(axis=1), (b[:, 2:] - b[:, :2]).prod(axis=1)
    out: np.ndarray = inter / (area_a[:, None] + area_b[None, :] - inter)
    return out


def pick_cause(truth_boxes: Any, target: int, boxes: Any, chosen: int) -> str:
    """Why the pick of box ``chosen`` of ``boxes`` is not the container to pick, or ``"placed"`` if it is its box.

    Args:
        truth_boxes: ``(n, 4)`` true boxes ``(x1, y1, x2, y2)`` [px] of the picture.
        target: Index in ``truth_boxes`` of the container to pick.
        boxes: ``(m, 4)`` the boxes the pick considered [px].
        chosen: Index in ``boxes`` of the picked one.

    Returns:
        ``"placed"`` if the chosen box matches the target's (it overlaps the target's true box more than any
        other true box, by IoU >= 0.5), ``"ranked"`` if another box does, ``"missed"`` if none does.
    """
    truth = np.asarray(truth_boxes, dtype=np.float64).reshape(-1, 4)
    found = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    overlap = _iou(found, truth)  # (m, n)
    matches_target = (np.argmax(overlap, axis=1) == target) & (overlap[:, target] >= 0.5)
    if matches_target[chosen]:
        return "placed"
    return "ranked" if matches_target.any() else "missed"


def _summary(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "p90": None, "max": None, "count": 0}
    arr = np.array(values)
    return {"median": float(np.median(arr)), "p90": float(np.percentile(arr, 90)), "max": float(arr.max()),
            "count": len(values)}


def evaluate(data_dir: str | Path, detector: Detector, site: Site | None = None) -> dict[str, Any]:
    """The figures of the module docstring for ``detector`` on the data set in ``data_dir``.

    Raises:
        ModelFileError: If ``annotations.json`` is missing or malformed.
    """
    from pycocotools.coco import COCO
    from pycocotools.cocoeval import COCOeval

    root = Path(data_dir)
    try:
        coco_data = json.loads((root / "annotations.json").read_text(encoding="utf-8"))
        images = coco_data["images"]
    except (OSError, ValueError, KeyError) as exc:
        raise ModelFileError(f"{str(root / 'annotations.json')!r} is not a robocrane data set: {exc}") from exc
    truth: dict[int, list[list[float]]] = {im["id"]: [] for im in images}
    for ann in coco_data["annotations"]:
        x, y, w, h = ann["bbox"]
        truth[ann["image_id"]].append([x, y, x + w, y + h, *ann.get("center_px", [np.nan, np.nan]),
                                       ann.get("container", -1)])
    results: list[dict[str, Any]] = []
    centre_errors: list[float] = []
    point_errors: list[float] = []
    pick_errors: list[float] = []
    missed = wrong = not_found = 0
    failures: list[dict[str, Any]] = []
    seconds: list[float] = []
    for im in images:
        picture = read_image(root / "images" / im["file_name"])
        start = time.perf_counter()
        found = detector.detect(picture, min_score=0.05)
        seconds.append(time.perf_counter() - start)
        for d in found:
            x1, y1, x2, y2 = d.bbox.tolist()
            results.append({"image_id": im["id"], "category_id": 1, "bbox": [x1, y1, x2 - x1, y2 - y1],
                            "score": d.score})
        gt_rows = np.array(truth[im["id"]]).reshape(-1, 7)
        gt, gt_points, gt_container = gt_rows[:, :4], gt_rows[:, 4:6], gt_rows[:, 6].astype(int)
        kept_found = [d for d in found if d.score >= detector.threshold]
        kept = np.array([d.bbox for d in kept_found]).reshape(-1, 4)
        if len(gt):
            overlap = _iou(gt, kept) if len(kept) else np.zeros((len(gt), 0))
            for i in range(len(gt)):
                j = int(np.argmax(overlap[i])) if overlap.shape[1] else -1
                if j < 0 or overlap[i, j] < 0.5:
                    missed += 1
                    continue
                centre_errors.append(float(np.hypot(*((gt[i, :2] + gt[i, 2:]) / 2 - (kept[j, :2] + kept[j, 2:]) / 2))))
                if np.all(np.isfinite(gt_points[i])):
                    point_errors.append(float(np.hypot(*(gt_points[i] - kept_found[j].center_px))))
        if site is not None and im.get("containers"):
            from robocrane.vision.pick import pick_from_image

            centres = np.array([c["center"] for c in im["containers"]])
            base = site.setup(im["setup"]).base
            target_index = int(np.argmin(np.hypot(centres[:, 0] - base.x, centres[:, 1] - base.y)))
            target = centres[target_index]
            try:
                picked = pick_from_image(site, im["setup"], picture, detector)
            except NoContainerFoundError:
                not_found += 1
                continue
            chosen = picked.located[picked.chosen].center
            error = float(np.hypot(*(chosen - target)[:2]))
            target_box = int(np.flatnonzero(gt_container == target_index)[0]) if target_index in gt_container else -1
            cause = "missed" if target_box < 0 else pick_cause(gt, target_box, [d.bbox for d in picked.detections],
                                                               picked.chosen)
            wrong += int(cause != "placed")
            pick_errors.append(error)
            if error > 0.3:
                failures.append({"image": im["file_name"], "error_m": error, "cause": cause})
    report: dict[str, Any] = {"data": str(root), "images": len(images), "boxes": len(coco_data["annotations"]),
                              "weights": detector.meta.get("data", ""), "threshold": detector.threshold}
    if results:
        with contextlib.redirect_stdout(io.StringIO()):  # pycocotools prints its progress
            gt_api = COCO()
            gt_api.dataset = coco_data
            gt_api.createIndex()
            dt_api = gt_api.loadRes(results)
            ev = COCOeval(gt_api, dt_api, "bbox")
            ev.evaluate()
            ev.accumulate()
            ev.summarize()
        report["map"], report["map50"], report["map75"] = (float(v) for v in ev.stats[:3])
    else:
        report["map"] = report["map50"] = report["map75"] = 0.0
    report["centre_error_px"] = _summary(centre_errors)
    report["missed"] = missed
    report["point_error_px"] = _summary(point_errors)
    report["detect_ms"] = _summary([1000 * s for s in seconds])
    if site is not None:
        report["pick_error_m"] = _summary(pick_errors)
        report["pick_within_0.3m"] = float(np.mean(np.array(pick_errors) <= 0.3)) if pick_errors else 0.0
        report["wrong_container"] = wrong
        report["not_found"] = not_found
        report["pick_failures"] = failures
    return report


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m robocrane.vision.evaluate``: print (and write) the report as JSON."""
    parser = argparse.ArgumentParser(prog="python -m robocrane.vision.evaluate", description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="data set folder (robocrane render-dataset -o DIR)")
    parser.add_argument("--weights", default=None, help="detector weights (default: the shipped ones)")
    parser.add_argument("--site", default=None, help="the data set's site file: also measure the pick")
    parser.add_argument("--threads", type=int, default=1, help="torch threads")
    parser.add_argument("-o", "--output", default=None, help="also write the report to this JSON file")
    args = parser.parse_args(argv)
    import torch

    torch.set_num_threads(max(1, args.threads))
    try:
        site = Site.from_file(args.site) if args.site else None
        report = evaluate(args.data, load_detector(args.weights), site)
        text = json.dumps(report, indent=2)
        if args.output:
            with output_file(args.output, "the report", make_parents=True) as tmp:
                tmp.write_text(text + "\n", encoding="utf-8")
    except RobocraneError as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 2
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
