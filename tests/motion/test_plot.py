"""plot_trajectory: the figure is written atomically, and a wrong utilization or suffix is one clear error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.motion import swing, time_parametrize
from robocrane.motion.plot import plot_trajectory


@pytest.fixture(scope="module")
def traj(crane: robocrane.Crane) -> robocrane.Trajectory:
    end = crane.home.copy()
    end[0] += 0.5
    end[4] += 1.0
    return time_parametrize(crane, [crane.home, end])


def test_the_figure_is_written(traj: robocrane.Trajectory, tmp_path: Path) -> None:
    path = tmp_path / "t.svg"
    out = plot_trajectory(traj, path, swing=swing(traj, 6.5), utilization=np.full(traj.t.shape, 0.4), mass_kg=2700)
    assert out == path
    text = path.read_text()
    assert text.startswith("<?xml") and "peak 0.40" in text  # the utilization panel's title
    plot_trajectory(traj, tmp_path / "bare.png")  # neither swing nor utilization: their panels stay empty
    assert (tmp_path / "bare.png").read_bytes()[:4] == b"\x89PNG"


def test_bad_figure_input(traj: robocrane.Trajectory, tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError, match=r"utilization must hold one value per sample \(\d+\), got shape \(3,"):
        plot_trajectory(traj, tmp_path / "t.png", utilization=[0.1, 0.2, 0.3])
    with pytest.raises(ModelFileError, match="'.txt' is not an image format matplotlib writes"):
        plot_trajectory(traj, tmp_path / "t.txt")
    with pytest.raises(InvalidInputError, match="plot_trajectory takes a Trajectory"):
        plot_trajectory("traj.csv", tmp_path / "t.png")  # type: ignore[arg-type]
    assert sorted(p.name for p in tmp_path.iterdir()) == []
