"""A rendered data set: ``DIR/images/*.png`` and ``DIR/annotations.json`` in the COCO detection format.

Image ``i`` of a data set of seed ``S`` is drawn from ``numpy.random.default_rng([S, i])``: the setup
(uniform over the site's setups), the number of containers (0 with probability 0.05, 1: 0.15, 2: 0.2,
3: 0.6; three as the lifting environment places them), the scene and the render seed. So a data set is
reproducible for its seed, and image ``i`` does not depend on ``n``.

The COCO file has ``images`` (``id``, ``file_name``, ``width``, ``height``, and robocrane's
``setup``, ``seed``, ``lighting`` and the scene's ``containers``: centre [m] and yaw [rad]),
``annotations`` (``id``, ``image_id``, ``category_id`` 1, ``bbox`` [x, y, w, h] px, ``area``,
``iscrowd`` 0, and ``container``: the index in the image's ``containers``) and one category, ``container``.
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
from robocrane.vision.render import render
from robocrane.vision.scene import CONTAINER_SIZE, sample_scene

__all__ = ["CONTAINER_COUNTS", "coco_record", "render_dataset"]

#: Probability of 0, 1, 2 and 3 containers in an image.
CONTAINER_COUNTS = (0.05, 0.15, 0.2, 0.6)
#: The one category.
CATEGORY = {"id": 1, "name": "container", "supercategory": "object"}


def render_dataset(site: Site, n: int, seed: int, out_dir: str | os.PathLike[str], *, lighting: str = "train",
                   progress: Callable[[int], None] | None = None) -> Path:
    """Render ``n`` images of ``site``'s zone cameras to ``out_dir`` and write their COCO annotations.

    Args:
        site: A localization site with cameras.
        n: Number of images (>= 1).
        seed: Data set seed.
        out_dir: Output folder (created); ``images/`` and ``annotations.json`` go in it.
        lighting: The lighting set ("train" or "test", see :mod:`robocrane.vision.randomization`).
        progress: Called with the number of images done after each image.

    Returns:
        The path of ``annotations.json`` (written last, atomically).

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
        rng = np.random.default_rng([int(seed), i])
        setup_id = site.ids[int(rng.integers(len(site.ids)))]
        count = int(rng.choice(len(CONTAINER_COUNTS), p=CONTAINER_COUNTS))
        scene = sample_scene(site, setup_id, rng, n_containers=count)
        render_seed = int(rng.integers(2**31))
        picture = render(site, setup_id, scene, render_seed, lighting=lighting)
        name = f"{i:06d}.png"
        with output_file(images_dir / name, "the image", make_parents=True) as tmp:
            Image.fromarray(picture.image).save(tmp, format="PNG")
        height, width = picture.image.shape[:2]
        images.append({"id": i + 1, "file_name": name, "width": width, "height": height, "setup": setup_id,
                       "seed": render_seed, "lighting": lighting,
                       "containers": [{"center": c.tolist(), "yaw": float(y)}
                                      for c, y in zip(scene.centers, scene.yaws, strict=True)]})
        for box, index in zip(picture.boxes, picture.indices, strict=True):
            annotations.append(coco_record(len(annotations) + 1, i + 1, box, int(index)))
        if progress is not None:
            progress(i + 1)
    coco = {"info": {"description": f"robocrane renders of site {site.name!r}, seed {seed}, lighting {lighting}",
                     "container_size": list(CONTAINER_SIZE)},
            "images": images, "annotations": annotations, "categories": [CATEGORY]}
    target = root / "annotations.json"
    with output_file(target, "the annotations", make_parents=True) as tmp:
        tmp.write_text(json.dumps(coco), encoding="utf-8")
    return target


def coco_record(ann_id: int, image_id: int, box: Any, container: int) -> dict[str, Any]:
    """One COCO annotation of box ``(x1, y1, x2, y2)`` [px]: ``bbox`` is ``[x, y, width, height]``."""
    x1, y1, x2, y2 = (float(v) for v in box)
    return {"id": ann_id, "image_id": image_id, "category_id": 1, "bbox": [x1, y1, x2 - x1, y2 - y1],
            "area": (x2 - x1) * (y2 - y1), "iscrowd": 0, "container": container}
