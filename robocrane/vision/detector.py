"""The container detector: read an image, run :class:`~robocrane.vision.model.ContainerNet`, give boxes in pixels.

``load_detector()`` loads the weights shipped in the package (``robocrane/vision/weights/detector.pt``,
made by ``python -m robocrane.vision.train``, docs/vision.md) or a weights file; ``Detector.detect``
takes an ``(height, width, 3)`` uint8 RGB image of any size: it is resized to ``input_width`` pixels
wide (the aspect kept, :func:`preprocess`), and the boxes come back in the image's own pixels.
Nothing is downloaded: the weights are a file in the package.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import BackendUnavailableError, InvalidInputError, ModelFileError

__all__ = ["MIN_IMAGE_SIDE", "Detection", "Detector", "load_detector", "preprocess", "read_image",
           "shipped_weights_path"]

#: Smallest image side the detector accepts [px].
MIN_IMAGE_SIDE = 32
#: The weights file's format tag.
WEIGHTS_FORMAT = "robocrane-container-detector"


@dataclass(frozen=True)
class Detection:
    """One detected container.

    Attributes:
        bbox: ``(x1, y1, x2, y2)`` [px] in the image.
        score: Confidence in [0, 1].
        center_px: ``(u, v)`` [px]: where the container's own centre (its 3D centre, not the box's) is in the
            image; :func:`~robocrane.vision.locate.locate_container` places the container from it.
    """

    bbox: FloatArray
    score: float
    center_px: FloatArray


def _torch() -> Any:
    try:
        import torch
    except ImportError as exc:  # pragma: no cover - the extra is installed in CI
        raise BackendUnavailableError('the detector needs torch: pip install "robocrane[vision]"') from exc
    return torch


def read_image(path: str | os.PathLike[str]) -> np.ndarray:
    """An image file as ``(height, width, 3)`` uint8 RGB.

    Raises:
        InvalidInputError: If the file does not exist, is empty, is not an image PIL can read, or is
            smaller than ``MIN_IMAGE_SIDE`` pixels on a side.
    """
    from PIL import Image, UnidentifiedImageError

    file = Path(path)
    if not file.is_file():
        raise InvalidInputError(f"image file {str(file)!r} does not exist" if not file.exists()
                                else f"{str(file)!r} is not a file")
    if file.stat().st_size == 0:
        raise InvalidInputError(f"image file {str(file)!r} is empty (0 bytes)")
    try:
        with Image.open(file) as img:
            img.load()
            rgb = np.asarray(img.convert("RGB"))
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise InvalidInputError(f"{str(file)!r} is not an image that can be read ({exc})") from exc
    return check_image(rgb, repr(str(file)))


def check_image(image: Any, what: str = "the image") -> np.ndarray:
    """``image`` as a ``(height, width, 3)`` uint8 array, both sides at least ``MIN_IMAGE_SIDE`` px.

    Raises:
        InvalidInputError: On another shape, dtype or a smaller image.
    """
    arr = np.asarray(image)
    if arr.ndim != 3 or arr.shape[2] != 3 or arr.dtype != np.uint8:
        raise InvalidInputError(f"{what} must be a (height, width, 3) uint8 RGB image, got shape {arr.shape} "
                                f"dtype {arr.dtype}")
    height, width = arr.shape[:2]
    if min(height, width) < MIN_IMAGE_SIDE:
        raise InvalidInputError(f"{what} is {width}x{height} px; the detector needs at least "
                                f"{MIN_IMAGE_SIDE}x{MIN_IMAGE_SIDE} px")
    return arr


def preprocess(image: np.ndarray, input_width: int) -> tuple[np.ndarray, float]:
    """The network input of an image: resized to ``input_width`` px wide (aspect kept, PIL's antialiased
    bilinear filter), padded right and below to multiples of 32 with mid-grey, scaled to [-0.5, 0.5].

    Returns:
        ``((3, H, W) float32 array, scale)``; an image pixel ``p`` is at ``p * scale`` in the input.
    """
    from PIL import Image

    height, width = image.shape[:2]
    scale = input_width / width
    new_h = max(1, round(height * scale))
    small = np.asarray(Image.fromarray(image).resize((input_width, new_h), Image.Resampling.BILINEAR), dtype=np.float32)
    pad_h, pad_w = -(-new_h // 32) * 32, -(-input_width // 32) * 32
    out = np.zeros((3, pad_h, pad_w), dtype=np.float32)
    out[:, :new_h, :input_width] = small.transpose(2, 0, 1) / 255.0 - 0.5
    return out, scale


class Detector:
    """A loaded detector.

    Args:
        net: The network (a :class:`~robocrane.vision.model.ContainerNet`).
        input_width: Width of the network input [px].
        threshold: Default smallest score of a kept box.
        meta: What the weights file says about its training.
        flip: Also run the mirrored picture and average the two outputs (test-time flip: the boxes' noise
            falls, the time doubles).
    """

    def __init__(self, net: Any, input_width: int, threshold: float, meta: dict[str, Any] | None = None,
                 flip: bool = True) -> None:
        self.net = net.eval()
        self.input_width = int(input_width)
        self.threshold = float(threshold)
        self.meta = dict(meta or {})
        self.flip = bool(flip)

    def detect(self, image: Any, min_score: float | None = None) -> list[Detection]:
        """The containers in ``image`` (``(height, width, 3)`` uint8 RGB), best first.

        Raises:
            InvalidInputError: On a malformed or too small image, or a score outside [0, 1].
        """
        from robocrane.vision.model import decode

        torch = _torch()
        arr = check_image(image)
        threshold = self.threshold if min_score is None else float(min_score)
        if not 0.0 <= threshold <= 1.0:
            raise InvalidInputError(f"min_score must be in [0, 1], got {min_score!r}")
        x, scale = preprocess(arr, self.input_width)
        with torch.inference_mode():
            batch = torch.from_numpy(x)[None]
            if self.flip:  # the mirrored picture too: the maps of both, averaged, halve the regression's noise
                batch = torch.cat([batch, batch.flip(-1)])
            heat, dist, point = self.net(batch)
            if self.flip:  # mirrored: left and right distances swap, the point's x offset changes sign
                heat = (heat[:1] + heat[1:].flip(-1)) / 2
                dist = (dist[:1] + dist[1:].flip(-1)[:, [2, 1, 0, 3]]) / 2
                point = (point[:1] + point[1:].flip(-1) * torch.tensor([-1.0, 1.0])[None, :, None, None]) / 2
            boxes, scores, points = decode(heat[0], dist[0], point[0], threshold)
        height, width = arr.shape[:2]
        out = boxes.numpy().astype(np.float64) / scale
        out = np.clip(out, 0.0, [width, height, width, height])
        centres = points.numpy().astype(np.float64) / scale
        return [Detection(bbox=b, score=float(s), center_px=c)
                for b, s, c in zip(out, scores.tolist(), centres, strict=True)
                if b[2] - b[0] > 1.0 and b[3] - b[1] > 1.0]


def shipped_weights_path() -> Path:
    """The weights file shipped in the package."""
    return Path(str(resources.files("robocrane.vision") / "weights" / "detector.pt"))


def load_detector(path: str | os.PathLike[str] | None = None) -> Detector:
    """The detector of a weights file (the shipped one when None).

    Raises:
        ModelFileError: If the file is missing or is not a robocrane detector's weights (corrupt,
            another format, tensors that do not fit the network).
    """
    from robocrane.vision.model import ContainerNet

    torch = _torch()
    file = shipped_weights_path() if path is None else Path(path)
    if not file.is_file():
        raise ModelFileError(f"weights file {str(file)!r} does not exist")
    try:
        data = torch.load(file, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for a corrupt file: one message for all
        raise ModelFileError(f"weights file {str(file)!r} is not readable torch weights ({type(exc).__name__})") \
            from exc
    if not isinstance(data, dict) or data.get("format") != WEIGHTS_FORMAT:
        raise ModelFileError(f"weights file {str(file)!r} is not a robocrane container detector "
                             f"(no format tag {WEIGHTS_FORMAT!r})")
    try:
        net = ContainerNet(int(data["width"]))
        net.load_state_dict(data["state_dict"])
        detector = Detector(net, int(data["input_width"]), float(data["threshold"]), data.get("meta"))
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise ModelFileError(f"weights file {str(file)!r} does not fit the detector network: "
                             f"{str(exc).splitlines()[0]}") from exc
    return detector


def weights_record(net: Any, width: int, input_width: int, threshold: float, meta: dict[str, Any]) -> dict[str, Any]:
    """What a weights file holds (:func:`load_detector` reads it back)."""
    return {"format": WEIGHTS_FORMAT, "width": int(width), "input_width": int(input_width),
            "threshold": float(threshold), "state_dict": net.state_dict(), "meta": meta}
