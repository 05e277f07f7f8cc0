"""From a camera image to a container (optional extra ``robocrane[vision]``: pyrender, torch, pycocotools).

- :func:`sample_scene`, :class:`Scene`, :func:`container_boxes`: what a zone camera sees, and the exact boxes
  of equation 7;
- :func:`render` (pyrender, headless): a randomized picture of a scene; :func:`render_dataset`: a COCO data set;
- :func:`load_detector`, :class:`Detector`, :func:`read_image`: the container detector and its shipped weights;
- :func:`locate_container`: a container's place on the ground from its box;
- :func:`pick_from_image`: picture -> detections -> the nearest container -> :class:`~robocrane.localization.PickPlan`.

Names load on first use (PEP 562), so ``import robocrane.vision`` imports neither torch nor pyrender.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    "CONTAINER_SIZE",
    "Detection",
    "Detector",
    "ImagePick",
    "Located",
    "Render",
    "Scene",
    "container_boxes",
    "load_detector",
    "locate_container",
    "pick_from_image",
    "read_image",
    "render",
    "render_dataset",
    "sample_scene",
]

_LAZY = {
    "CONTAINER_SIZE": "scene", "Scene": "scene", "container_boxes": "scene", "sample_scene": "scene",
    "Render": "render", "render": "render", "render_dataset": "dataset",
    "Detection": "detector", "Detector": "detector", "load_detector": "detector", "read_image": "detector",
    "Located": "locate", "locate_container": "locate", "ImagePick": "pick", "pick_from_image": "pick",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f"robocrane.vision.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'robocrane.vision' has no attribute {name!r}")
