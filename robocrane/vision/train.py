"""Train the container detector from scratch on a rendered data set (CPU, a few threads).

    python -m robocrane.vision.train --data DIR --seed 0 -o robocrane/vision/weights/detector.pt

``DIR`` is a folder written by ``robocrane render-dataset``. The images are resized once to the
network's input (:func:`robocrane.vision.detector.preprocess`) and their targets computed once
(:func:`targets`); each step takes a batch of random crops (``crop`` px wide, the full height: the cost of a
step falls with the crop while the pixels keep their scale), with random horizontal flips and photometric
jitter (brightness, contrast, colour gains, noise). AdamW with a linear warm-up and a cosine decay. With
the same data, seed and thread count the weights are the same (``tests/vision/test_train.py``).
The weights file is written atomically after every epoch.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._files import output_file
from robocrane.errors import InvalidInputError, ModelFileError, RobocraneError
from robocrane.vision.detector import preprocess, read_image, weights_record
from robocrane.vision.model import DIST_UNIT, STRIDE, ContainerNet

__all__ = ["TrainConfig", "load_training_set", "targets", "train"]

#: Default network input width [px] (a 1280 x 720 image becomes 640 x 360, the size of the training renders).
INPUT_WIDTH = 640
#: Default channel width of the network.
NET_WIDTH = 16
#: Default width of the training crops [input px] (a multiple of 32).
CROP = 256
#: Most boxes per image.
MAX_BOXES = 8


class TrainConfig:
    """Training settings.

    Args:
        epochs: Passes over the data set.
        batch: Images per step.
        lr: Peak learning rate of AdamW.
        weight_decay: AdamW's weight decay.
        warmup: Steps of the linear warm-up.
        seed: Seeds torch and numpy.
        threads: torch threads. 1 by default: on the shared machine a second thread spins at every barrier
            (a step measured 0.38 s of CPU on one thread and 1.36 s on two, under load).
        width: Network channel width.
        input_width: Network input width [px].
        threshold: Score threshold stored with the weights (0.4: of 0.3-0.5, the fewest false and missed boxes
            on the first 250 training images of the shipped weights).
        crop: Width of the random crops trained on [input px], a multiple of 32 (0: whole images). The
            regression of a box the crop cuts is not trained (its far edges are out of sight).
    """

    def __init__(self, epochs: int = 30, batch: int = 16, lr: float = 3e-3, weight_decay: float = 1e-4,
                 warmup: int = 100, seed: int = 0, threads: int = 1, width: int = NET_WIDTH,
                 input_width: int = INPUT_WIDTH, threshold: float = 0.4, crop: int = CROP) -> None:
        self.epochs, self.batch, self.lr, self.weight_decay, self.warmup = epochs, batch, lr, weight_decay, warmup
        self.seed, self.threads, self.width, self.input_width, self.threshold = (seed, threads, width, input_width,
                                                                                 threshold)
        self.crop = crop

    def as_dict(self) -> dict[str, Any]:
        """The settings as a JSON-ready dict."""
        return dict(vars(self))


def targets(boxes: np.ndarray, centres: np.ndarray, grid_h: int, grid_w: int
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The training targets of one image's boxes ``(k, 4)`` [input px] and of the images ``(k, 2)`` [input px]
    of their containers' centres on a ``grid_h x grid_w`` stride-4 grid.

    Returns:
        ``heat (grid_h, grid_w)``: a Gaussian bump per box (sigma = box size / 16 cells, at least 0.7),
        exactly 1 at the cell holding the centre; ``dist (4, grid_h, grid_w)``: log distances / ``DIST_UNIT``
        from each cell centre to the box edges (left, top, right, bottom); ``weight (grid_h, grid_w)``: the
        bump's value where it is at least 0.3 and the cell centre lies inside the box, 0 elsewhere (the cell
        belongs to the box whose bump is highest there); ``owner (grid_h, grid_w)``: that box's index (-1: none);
        ``point (2, grid_h, grid_w)``: the offset from each cell centre to its owner's container centre / ``DIST_UNIT``.
    """
    owner = np.full((grid_h, grid_w), -1, dtype=np.int16)
    heat = np.zeros((grid_h, grid_w), dtype=np.float32)
    dist = np.zeros((4, grid_h, grid_w), dtype=np.float32)
    weight = np.zeros((grid_h, grid_w), dtype=np.float32)
    point = np.zeros((2, grid_h, grid_w), dtype=np.float32)
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 2)
    cy, cx = (np.arange(grid_h, dtype=np.float64) + 0.5) * STRIDE, (np.arange(grid_w, dtype=np.float64) + 0.5) * STRIDE
    for k, (x1, y1, x2, y2) in enumerate(np.asarray(boxes, dtype=np.float64).reshape(-1, 4)):
        centre_x, centre_y = (x1 + x2) / 2 / STRIDE - 0.5, (y1 + y2) / 2 / STRIDE - 0.5
        sx, sy = max(0.7, (x2 - x1) / STRIDE / 16), max(0.7, (y2 - y1) / STRIDE / 16)
        bump = np.exp(-((np.arange(grid_w) - centre_x)[None, :] ** 2 / (2 * sx**2)
                        + (np.arange(grid_h) - centre_y)[:, None] ** 2 / (2 * sy**2))).astype(np.float32)
        iy, ix = int(np.clip(round(centre_y), 0, grid_h - 1)), int(np.clip(round(centre_x), 0, grid_w - 1))
        bump[iy, ix] = 1.0
        heat = np.maximum(heat, bump)
        d = np.stack(np.broadcast_arrays(cx[None, :] - x1, cy[:, None] - y1, x2 - cx[None, :], y2 - cy[:, None]))
        inside = np.all(d > 0.5, axis=0) & (bump >= 0.3) & (bump > weight)
        weight = np.where(inside, bump, weight)
        owner[inside] = k
        dist[:, inside] = np.log(d[:, inside] / DIST_UNIT).astype(np.float32)
        offset = np.stack(np.broadcast_arrays(centres[k, 0] - cx[None, :], centres[k, 1] - cy[:, None]))
        point[:, inside] = (offset[:, inside] / DIST_UNIT).astype(np.float32)
    return heat, dist, weight, owner, point


def load_training_set(data_dir: str | Path, input_width: int) -> dict[str, np.ndarray]:
    """The images of a data set as network inputs (uint8, to save memory) with their targets.

    Raises:
        ModelFileError: If ``annotations.json`` is missing or malformed (an annotation without ``center_px``
            included: a data set rendered before render-dataset wrote it).
        InvalidInputError: If an image cannot be read.
    """
    root = Path(data_dir)
    try:
        coco = json.loads((root / "annotations.json").read_text(encoding="utf-8"))
        images = coco["images"]
        by_image: dict[int, list[list[float]]] = {im["id"]: [] for im in images}
        for ann in coco["annotations"]:
            x, y, w, h = ann["bbox"]
            u, v = ann["center_px"]
            by_image[ann["image_id"]].append([x, y, x + w, y + h, u, v])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ModelFileError(f"{str(root / 'annotations.json')!r} is not a robocrane data set: {exc}") from exc
    inputs, heats, dists, weights, owners, extents, points = [], [], [], [], [], [], []
    for im in images:
        x, scale = preprocess(read_image(root / "images" / im["file_name"]), input_width)
        inputs.append(np.clip(np.rint((x + 0.5) * 255.0), 0, 255).astype(np.uint8))
        rows = np.array(by_image[im["id"]]).reshape(-1, 6) * scale
        boxes = rows[:, :4]
        heat, dist, weight, owner, point = targets(boxes, rows[:, 4:], x.shape[1] // STRIDE, x.shape[2] // STRIDE)
        points.append(point)
        heats.append(heat)
        dists.append(dist)
        weights.append(weight)
        owners.append(owner)
        span = np.full((MAX_BOXES, 2), np.nan)
        span[:len(boxes)] = boxes[:MAX_BOXES, [0, 2]]
        extents.append(span)
    return {"inputs": np.stack(inputs), "heat": np.stack(heats), "dist": np.stack(dists),
            "weight": np.stack(weights), "owner": np.stack(owners), "x_extent": np.stack(extents),
            "point": np.stack(points)}


def focal_loss(logits: Any, target: Any) -> Any:
    """CenterNet's penalty-reduced focal loss (alpha 2, beta 4), per object."""
    import torch

    p = torch.sigmoid(logits).clamp(1e-4, 1 - 1e-4)
    pos = target >= 1.0
    pos_loss = -(torch.log(p) * (1 - p) ** 2)[pos].sum()
    neg_loss = -(torch.log(1 - p) * p**2 * (1 - target) ** 4)[~pos].sum()
    return (pos_loss + neg_loss) / pos.sum().clamp(min=1)


def train(data_dir: str | Path, config: TrainConfig, output: str | Path, log: Any = None) -> dict[str, Any]:
    """Train a detector on ``data_dir`` and write its weights to ``output`` (after each epoch).

    Returns:
        The training record (settings, data set, losses, seconds) stored in the weights' ``meta``.
    """
    import torch

    torch.manual_seed(config.seed)
    torch.set_num_threads(config.threads)
    rng = np.random.default_rng(config.seed)
    data = load_training_set(data_dir, config.input_width)
    n = len(data["inputs"])
    inputs, heat, dist, weight, point = (torch.from_numpy(data[k]) for k in ("inputs", "heat", "dist", "weight",
                                                                             "point"))
    full_w = inputs.shape[-1]
    crop = full_w if config.crop <= 0 or config.crop >= full_w else config.crop
    if crop % 32:
        raise InvalidInputError(f"crop must be a multiple of 32 px, got {config.crop}")
    net = ContainerNet(config.width)
    opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    steps_per_epoch = max(1, n // config.batch)
    total = config.epochs * steps_per_epoch

    def lr_at(step: int) -> float:
        if step < config.warmup:
            return config.lr * (step + 1) / config.warmup
        return config.lr * 0.5 * (1 + math.cos(math.pi * (step - config.warmup) / max(1, total - config.warmup)))

    record: dict[str, Any] = {"config": config.as_dict(), "data": str(data_dir), "images": n, "losses": []}
    start, step = time.perf_counter(), 0
    for epoch in range(config.epochs):
        net.train()
        order = rng.permutation(n)
        running = 0.0
        for b in range(steps_per_epoch):
            rows = torch.from_numpy(order[b * config.batch:(b + 1) * config.batch])
            offsets = rng.integers(0, (full_w - crop) // STRIDE + 1, size=len(rows)) * STRIDE
            x = torch.stack([inputs[r, :, :, o:o + crop] for r, o in zip(rows.tolist(), offsets, strict=True)])
            x = x.float() / 255.0
            cells = [slice(o // STRIDE, (o + crop) // STRIDE) for o in offsets]
            h = torch.stack([heat[r, :, c] for r, c in zip(rows.tolist(), cells, strict=True)])
            d = torch.stack([dist[r, :, :, c] for r, c in zip(rows.tolist(), cells, strict=True)])
            w = torch.stack([weight[r, :, c] for r, c in zip(rows.tolist(), cells, strict=True)])
            pt = torch.stack([point[r, :, :, c] for r, c in zip(rows.tolist(), cells, strict=True)])
            for i, (r, o) in enumerate(zip(rows.tolist(), offsets, strict=True)):
                span = data["x_extent"][r]
                cut = np.flatnonzero((span[:, 0] < o - 0.5) | (span[:, 1] > o + crop + 0.5))
                if len(cut):
                    mask = np.isin(data["owner"][r][:, cells[i]], cut)
                    w[i][torch.from_numpy(mask)] = 0.0
            flip = torch.from_numpy(rng.random(len(rows)) < 0.5)
            x[flip] = x[flip].flip(-1)
            h[flip], w[flip] = h[flip].flip(-1), w[flip].flip(-1)
            d[flip] = d[flip].flip(-1)[:, [2, 1, 0, 3]]
            pt[flip] = pt[flip].flip(-1) * torch.tensor([-1.0, 1.0])[None, :, None, None]
            gain = torch.from_numpy(rng.uniform(0.6, 1.4, (len(rows), 1, 1, 1)).astype(np.float32))
            colour = torch.from_numpy(rng.uniform(0.85, 1.15, (len(rows), 3, 1, 1)).astype(np.float32))
            contrast = torch.from_numpy(rng.uniform(0.7, 1.3, (len(rows), 1, 1, 1)).astype(np.float32))
            mean = x.mean(dim=(1, 2, 3), keepdim=True)
            x = ((x - mean) * contrast + mean) * gain * colour
            sigma = torch.from_numpy(rng.uniform(0, 0.03, (len(rows), 1, 1, 1)).astype(np.float32))
            x = x + sigma * torch.randn_like(x)
            x = x.clamp(0, 1) - 0.5
            for group in opt.param_groups:
                group["lr"] = lr_at(step)
            heat_logits, dist_pred, point_pred = net(x)
            loss_heat = focal_loss(heat_logits[:, 0], h)
            loss_dist = (w[:, None] * (dist_pred - d).abs()).sum() / (4 * w.sum().clamp(min=1e-6))
            loss_point = (w[:, None] * (point_pred - pt).abs()).sum() / (2 * w.sum().clamp(min=1e-6))
            loss = loss_heat + 5.0 * loss_dist + 5.0 * loss_point
            opt.zero_grad()
            loss.backward()
            opt.step()
            running += loss.item()
            step += 1
            if log is not None and step % 20 == 0:
                log(f"epoch {epoch + 1} step {step}/{total} loss {loss.item():.4f} (heat {loss_heat.item():.4f} "
                    f"dist {loss_dist.item():.4f} point {loss_point.item():.4f}) lr {lr_at(step):.2e} "
                    f"{time.perf_counter() - start:.0f} s")
        record["losses"].append(running / steps_per_epoch)
        record["seconds"] = time.perf_counter() - start
        record["epochs_done"] = epoch + 1
        with output_file(output, "the weights", make_parents=True) as tmp:
            torch.save(weights_record(net, config.width, config.input_width, config.threshold, record), tmp)
        if log is not None:
            log(f"epoch {epoch + 1}/{config.epochs}: mean loss {record['losses'][-1]:.4f}, wrote {output}")
    return record


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m robocrane.vision.train``: parse the options, train, write the weights."""
    parser = argparse.ArgumentParser(prog="python -m robocrane.vision.train", description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="data set folder (robocrane render-dataset -o DIR)")
    parser.add_argument("-o", "--output", required=True, help="weights file to write")
    defaults = TrainConfig()
    for name in ("epochs", "batch", "seed", "threads", "width", "input_width", "crop"):
        parser.add_argument("--" + name.replace("_", "-"), type=int, default=getattr(defaults, name))
    for name in ("lr", "weight_decay", "threshold"):
        parser.add_argument("--" + name.replace("_", "-"), type=float, default=getattr(defaults, name))
    args = parser.parse_args(argv)
    config = TrainConfig(epochs=args.epochs, batch=args.batch, lr=args.lr, weight_decay=args.weight_decay,
                         seed=args.seed, threads=args.threads, width=args.width, input_width=args.input_width,
                         threshold=args.threshold, crop=args.crop)
    try:
        if min(config.epochs, config.batch, config.threads, config.width) < 1:
            raise InvalidInputError("epochs, batch, threads and width must be at least 1")
        record = train(args.data, config, args.output, log=lambda line: print(line, flush=True))
    except RobocraneError as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("Interrupted: the weights of the last finished epoch are kept", file=sys.stderr)
        return 130
    print(f"trained {record['epochs_done']} epochs on {record['images']} images in {record['seconds']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
