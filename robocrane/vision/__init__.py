"""From a camera image to a container (optional extra ``robocrane[vision]``: pyrender, torch, pycocotools).

- :func:`sample_scene`, :class:`Scene`, :func:`container_boxes`: what a zone camera sees, and the exact boxes
  of equation 7;
- :func:`render` (pyrender, headless): a randomized picture of a scene; :func:`render_dataset`: a COCO data set;
- :func:`load_detector`, :class:`Detector`, :func:`read_image`: the container detector and its shipped weights;
- :func:`locate_container`: a container's place on the ground from its box;
- :func:`pick_from_image`: picture -> detections -> the nearest container -> :class:`~robocrane.localization.PickPlan`.

``import robocrane.vision`` loads numpy and scipy only: pyrender and torch load on first use.
"""

from robocrane.vision.dataset import render_dataset
from robocrane.vision.detector import Detection, Detector, load_detector, read_image
from robocrane.vision.locate import Located, locate_container
from robocrane.vision.pick import ImagePick, pick_from_image
from robocrane.vision.render import Render, render
from robocrane.vision.scene import CONTAINER_SIZE, Scene, container_boxes, sample_scene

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
