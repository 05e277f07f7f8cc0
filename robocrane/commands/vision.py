"""CLI commands of the vision layer: ``render-dataset`` (synthetic training data) and ``detect`` (boxes in an image).

pyrender, torch and pycocotools are the optional extra ``robocrane[vision]``: they are imported inside the
commands, and a missing install is one line saying what to install.
"""

from __future__ import annotations

from pathlib import Path

import click

from robocrane.commands._common import json_option, print_json, print_table, simple_table
from robocrane.localization import Site


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    for command in (render_dataset_command, detect_command):
        group.add_command(command)


@click.command("render-dataset")
@click.option("--site", "site_path", required=True, type=click.Path(dir_okay=False, path_type=Path), metavar="FILE",
              help="Site file (TOML) whose setups' cameras take the pictures.")
@click.option("--n", "n", type=click.IntRange(min=1), default=2000, show_default=True, help="Number of images.")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Data set seed.")
@click.option("--lighting", type=click.Choice(["train", "test"]), default="train", show_default=True,
              help="Lighting set: test lighting lies outside every training range (docs/vision.md).")
@click.option("--scale", type=click.FloatRange(0.05, 1.0), default=1.0, show_default=True,
              help="Picture size relative to the camera's (0.5: half the width and height, 4x faster).")
@click.option("-o", "--output", required=True, type=click.Path(file_okay=False, path_type=Path), metavar="DIR",
              help="Output folder: DIR/images/*.png and DIR/annotations.json (COCO).")
def render_dataset_command(site_path: Path, n: int, seed: int, lighting: str, scale: float, output: Path) -> None:
    """Render a synthetic data set of the zone cameras' views with exact container boxes (COCO).

    Each image shows 0-3 containers in a setup's pick-up zone with the building, the crane's carrier and
    material stacks, under randomized light, colours, textures, noise and camera jitter; the boxes are
    the containers' corners projected by the camera of equation 7.

    \b
    Example:   robocrane render-dataset --site examples/vision_site.toml --n 2000 --seed 0 --scale 0.5 -o data/train
    In Python: robocrane.vision.render_dataset(Site.from_file(path), 2000, 0, "data/train", scale=0.5)
    """
    from robocrane.vision.dataset import render_dataset

    site = Site.from_file(site_path)
    step = max(1, n // 20)

    def progress(done: int) -> None:
        if done % step == 0 or done == n:
            click.echo(f"  {done}/{n} images", err=True)

    path = render_dataset(site, n, seed, output, lighting=lighting, scale=scale, progress=progress)
    click.echo(f"Wrote {n} images to {output / 'images'} and {path}")


@click.command("detect")
@click.argument("image", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--weights", type=click.Path(dir_okay=False, path_type=Path), default=None, metavar="FILE",
              help="Detector weights (default: the weights shipped in the package).")
@click.option("--min-score", type=click.FloatRange(0.0, 1.0), default=None, metavar="S",
              help="Keep boxes scoring at least S (default: the detector's threshold).")
@json_option
def detect_command(image: Path, weights: Path | None, min_score: float | None, as_json: bool) -> None:
    """Find the containers in a camera image: boxes [x1, y1, x2, y2] in pixels with scores.

    Exit 0 with the boxes, 1 when no container is found, 2 when the file is not a usable image or the
    weights file is not a detector. --json prints {"boxes": [{"bbox": [x1, y1, x2, y2], "score": s}]}.

    \b
    Example:   robocrane detect view.png --json
    In Python: robocrane.vision.load_detector().detect(robocrane.vision.read_image("view.png"))
    """
    from robocrane.vision.detector import load_detector, read_image

    picture = read_image(image)
    detector = load_detector(weights)
    found = detector.detect(picture, min_score=min_score)
    if as_json:
        print_json({"boxes": [{"bbox": [round(float(v), 2) for v in d.bbox], "score": round(d.score, 4)}
                              for d in found]})
    else:
        table = simple_table("#", "x1", "y1", "x2", "y2", "score")
        for i, d in enumerate(found, 1):
            table.add_row(str(i), *(f"{float(v):.1f}" for v in d.bbox), f"{d.score:.3f}")
        print_table(table, f"Containers in {image}")
    if not found:
        click.echo(f"Error: no container found in {image}", err=True)
        raise click.exceptions.Exit(1)
