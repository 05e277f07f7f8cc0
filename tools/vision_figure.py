"""Draw docs/img/vision.png: a render of the test lighting with its true boxes and the detector's.

The picture is setup 3 of examples/vision_site.toml (seed 2026, test lighting: a seed and a light no
training image has); true boxes (from equation 7) in green with the image of each container's centre
(a dot), the shipped detector's boxes in yellow with their scores and its centre points (a cross), and
the container that ``pick --image`` picks marked.

    python tools/vision_figure.py [-o docs/img/vision.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from robocrane.localization import Site
from robocrane.vision import load_detector, pick_from_image, render, sample_scene

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Render, detect, draw."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default=str(ROOT / "docs" / "img" / "vision.png"))
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--setup", type=int, default=3)
    args = parser.parse_args()
    site = Site.from_file(ROOT / "examples" / "vision_site.toml")
    scene = sample_scene(site, args.setup, np.random.default_rng(args.seed))
    picture = render(site, args.setup, scene, args.seed, lighting="test")
    found = pick_from_image(site, args.setup, picture.image, load_detector())
    image = Image.fromarray(picture.image)
    draw = ImageDraw.Draw(image)
    points = picture.camera.project(scene.centers[picture.indices]).reshape(-1, 2)
    for box, (u, v) in zip(picture.boxes, points, strict=True):
        draw.rectangle([float(c) for c in box], outline=(0, 255, 0), width=5)
        draw.ellipse([u - 6, v - 6, u + 6, v + 6], fill=(0, 255, 0))
    for i, d in enumerate(found.detections):
        x1, y1, x2, y2 = (float(v) for v in d.bbox)
        draw.rectangle([x1, y1, x2, y2], outline=(255, 230, 0), width=2)
        u, v = (float(c) for c in d.center_px)
        draw.line([u - 9, v, u + 9, v], fill=(255, 230, 0), width=2)
        draw.line([u, v - 9, u, v + 9], fill=(255, 230, 0), width=2)
        label = f"{d.score:.2f}" + ("  picked: nearest to the crane" if i == found.chosen else "")
        draw.rectangle([x1, y1 - 16, x1 + 7 * len(label) + 6, y1], fill=(255, 230, 0))
        draw.text((x1 + 3, y1 - 14), label, fill=(0, 0, 0))
    image.convert("P", palette=Image.Palette.ADAPTIVE, colors=256).save(args.output, optimize=True)  # a small file
    print(f"wrote {args.output}: {len(picture.boxes)} true boxes, {len(found.detections)} detected; {found.why}")


if __name__ == "__main__":
    main()
