"""A rendered data set: ``DIR/images/*.png`` and ``DIR/annotations.json`` in the COCO detection format.

Image ``i`` of a data set of seed ``S`` is drawn from ``numpy.random.default_rng([S, i])``: the setup
(uniform over the site's setups), the number of containers (0 with probability 0.05, 1: 0.15, 2: 0.2,
3: 0.6; three as the lifting environment places them), the scene and the render seed. So a data set is
reproducible for its seed, and image ``i`` does not depend on ``n``.

The COCO file has ``images`` (``id``, ``file_name``, ``width``, ``height``, and robocrane's
``setup``, ``seed``, ``lighting`` and the scene's ``containers``: centre [m] and yaw [rad]),
``annotations`` (``id``, ``image_id``, ``category_id`` 1, ``bbox`` [x, y, w, h] px, ``area``,
``iscrowd`` 0, ``container``: the index in the image's ``containers``, and ``center_px``: the image [px] of
that container's centre by the camera that took the picture, the point the detector learns to find for
the pick) and one category, ``container``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._files import output_file
from robocrane.errors import InvalidInputError
from robocrane.localization import Site
from robocrane.vision.render import Render, render
from robocrane.vision.scene import CONTAINER_SIZE, Scene, sample_scene

__all__ = ["CONTAINER_COUNTS", "coco_record", "dataset_image", "render_dataset"]

#: Probability of 0, 1, 2 and 3 containers in an image.
CONTAINER_COUNTS = (0.05, 0.15, 0.2, 0.6)
#: ``annotations.json`` is rewritten (atomically) after every this many images: an interrupted run leaves a
#: data set of the images done, the same as a run asked for that many.
CHECKPOINT_EVERY = 100
#: The one category.
CATEGORY = {"id": 1, "name": "container", "supercategory": "object"}


def render_dataset(site: Site, n: int, seed: int, out_dir: str | os.PathLike[str], *, lighting: str = "train",
                   scale: float = 1.0, progress: Callable[[int], None] | None = None) -> Path:
    """Render ``n`` images of ``site``'s zone cameras to ``out_dir`` and write their COCO annotations.

    Args:
        site: A localization site with cameras.
        n: Number of images (>= 1).
        seed: Data set seed.
        out_dir: Output folder (created); ``images/`` and ``annotations.json`` go in it.
        lighting: The lighting set ("train" or "test", see :mod:`robocrane.vision.randomization`).
        scale: Picture size relative to the camera's (0.5 renders four times faster: the training set
            of docs/vision.md; the detector resizes every picture to its input width anyway).
        progress: Called with the number of images done after each image.

    Returns:
        The path of ``annotations.json`` (rewritten atomically every ``CHECKPOINT_EVERY`` images and at the end).

    Raises:
        InvalidInputError: On a bad count or seed.
        ModelFileError: When a file cannot be written.
    """
    for name, value, low in (("n", n, 1), ("seed", seed, 0)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise InvalidInputError(f"{name} must be a whole number >= {low}, got {value!r}")
    root = Path(out_dir)
    images_dir = root / "images"
    images: list[dict[str, Any]] = []
    annotations: list[dict[str, Any]] = []
    from PIL import Image

    for i in range(int(n)):
        setup_id, scene, render_seed, picture = dataset_image(site, seed, i, lighting=lighting, scale=scale)
        name = f"{i:06d}.png"
        with output_file(images_dir / name, "the image", make_parents=True) as tmp:
            Image.fromarray(picture.image).save(tmp, format="PNG")
        height, width = picture.image.shape[:2]
        images.append({"id": i + 1, "file_name": name, "width": width, "height": height, "setup": setup_id,
                       "seed": render_seed, "lighting": lighting, "scale": scale,
                       "containers": [{"center": c.tolist(), "yaw": float(y)}
                                      for c, y in zip(scene.centers, scene.yaws, strict=True)]})
        centres_px = picture.camera.project(scene.centers[picture.indices]).reshape(-1, 2)
        for box, index, centre_px in zip(picture.boxes, picture.indices, centres_px, strict=True):
            annotations.append(coco_record(len(annotations) + 1, i + 1, box, int(index), centre_px))
        if progress is not None:
            progress(i + 1)
        if (i + 1) % CHECKPOINT_EVERY == 0 and i + 1 < n:
            _write_coco(site, seed, lighting, images, annotations, root)
    return _write_coco(site, seed, lighting, images, annotations, root)


def dataset_image(site: Site, seed: int, index: int, *, lighting: str = "train",
                  scale: float = 1.0) -> tuple[int, Scene, int, Render]:
    """Image ``index`` of the data set of ``seed``, drawn from ``numpy.random.default_rng([seed, index])``.

    Returns:
        ``(setup_id, scene, render_seed, picture)``: the same picture :func:`render_dataset` writes as image
        ``index`` (its file ``f"{index:06d}.png"``).
    """
    rng = np.random.default_rng([int(seed), int(index)])
    setup_id = site.ids[int(rng.integers(len(site.ids)))]
    count = int(rng.choice(len(CONTAINER_COUNTS), p=CONTAINER_COUNTS))
    scene = sample_scene(site, setup_id, rng, n_containers=count)
    render_seed = int(rng.integers(2**31))
    return setup_id, scene, render_seed, render(site, setup_id, scene, render_seed, lighting=lighting, scale=scale)


def _write_coco(site: Site, seed: int, lighting: str, images: list[dict[str, Any]],
                annotations: list[dict[str, Any]], root: Path) -> Path:
    coco = {"info": {"description": f"robocrane renders of site {site.name!r}, seed {seed}, lighting {lighting}",
                     "container_size": list(CONTAINER_SIZE)},
            "images": images, "annotations": annotations, "categories": [CATEGORY]}
    target = root / "annotations.json"
    with output_file(target, "the annotations", make_parents=True) as tmp:
        tmp.write_text(json.dumps(coco), encoding="utf-8")
    return target


def coco_record(ann_id: int, image_id: int, box: Any, container: int, center_px: Any) -> dict[str, Any]:
    """One COCO annotation of box ``(x1, y1, x2, y2)`` [px] (``bbox`` is ``[x, y, width, height]``) and of the
    image ``(u, v)`` [px] of its container's centre."""
    x1, y1, x2, y2 = (float(v) for v in box)
    u, v = (float(c) for c in center_px)
    return {"id": ann_id, "image_id": image_id, "category_id": 1, "bbox": [x1, y1, x2 - x1, y2 - y1],
            "area": (x2 - x1) * (y2 - y1), "iscrowd": 0, "container": container, "center_px": [u, v]}
