"""Milliseconds per detection of a 640 x 480 image on one core (the target of issue 19: at most 100 ms).

The image is a render of examples/vision_site.toml's setup 3 through a 640 x 480 camera at the same
place (fx = fy = 450 px, test lighting, fixed seed), so the detector sees containers. ``detect`` runs
the whole path: the resize to the network's input (its input width, the aspect kept), the network (the
picture and its mirror), the decoding. torch runs on one thread. Each call is timed on two clocks, the
process's CPU time (the speed on a core of its own, what the target means on a shared machine) and wall
time; the medians are printed with the load average.

    python benchmarks/bench_detect.py                 # as in docs/vision.md
    python benchmarks/bench_detect.py --rounds 5
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import torch

from robocrane.localization import Camera, SetupPosition, Site
from robocrane.vision import load_detector, render, sample_scene

SITE = Path(__file__).resolve().parents[1] / "examples" / "vision_site.toml"
SEED = 20261221
TARGET_MS = 100.0


def image_640x480() -> np.ndarray:
    """A 640 x 480 render of setup 3's zone."""
    site = Site.from_file(SITE)
    setup = site.setup(3)
    camera = Camera.from_pose([[450.0, 0.0, 320.0], [0.0, 450.0, 240.0], [0.0, 0.0, 1.0]], setup.camera.position,
                              look_at=setup.zone.center, image_size=(640, 480))
    small = Site([SetupPosition(3, setup.base, setup.zone, camera, setup.name)], site.crane, "bench-640x480")
    scene = sample_scene(small, 3, np.random.default_rng(SEED))
    return render(small, 3, scene, SEED, lighting="test").image


def main() -> None:
    """Time the detector and print the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=30, help="timed calls (after 3 warm-up calls)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    image = image_640x480()
    detector = load_detector()
    for _ in range(3):
        found = detector.detect(image)
    cpu, wall = [], []
    for _ in range(args.rounds):
        c, w = time.process_time(), time.perf_counter()
        found = detector.detect(image)
        cpu.append(1000 * (time.process_time() - c))
        wall.append(1000 * (time.perf_counter() - w))
    print(f"machine: {platform.machine()} {platform.processor() or ''}, torch {torch.__version__}, 1 thread, "
          f"load average {os.getloadavg()[0]:.2f}")
    print(f"image 640x480, {len(found)} containers found, {args.rounds} calls")
    print(f"detect: {statistics.median(cpu):.1f} ms CPU, {statistics.median(wall):.1f} ms wall (median); "
          f"target <= {TARGET_MS:.0f} ms")


if __name__ == "__main__":
    main()
