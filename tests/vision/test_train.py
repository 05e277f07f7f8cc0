"""Training targets by hand, and a tiny training run that is the same twice for one seed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("pyrender")

from robocrane.localization import Site  # noqa: E402
from robocrane.vision.dataset import render_dataset  # noqa: E402
from robocrane.vision.detector import load_detector  # noqa: E402
from robocrane.vision.model import DIST_UNIT  # noqa: E402
from robocrane.vision.train import TrainConfig, main, targets, train  # noqa: E402

SITE = Path(__file__).resolve().parents[2] / "examples" / "vision_site.toml"


def test_targets_by_hand() -> None:
    # A box from (10, 6) to (50, 30) px: centre (30, 18) px = cell (7, 4) on the stride-4 grid (centres at 4 i + 2).
    # Its container's centre is imaged at (34, 20) px.
    heat, dist, weight, owner, point = targets(np.array([[10.0, 6.0, 50.0, 30.0]]), np.array([[34.0, 20.0]]), 12, 16)
    assert heat[4, 7] == 1.0 and heat.max() == 1.0
    # Cell (7, 4) has its centre at (30, 18): 20 px to the left and right edges, 12 px to the top and bottom.
    assert dist[:, 4, 7].tolist() == pytest.approx([math.log(20 / DIST_UNIT), math.log(12 / DIST_UNIT),
                                                    math.log(20 / DIST_UNIT), math.log(12 / DIST_UNIT)])
    assert weight[4, 7] == 1.0 and owner[4, 7] == 0 and owner[0, 0] == -1
    # From cell (7, 4)'s centre (30, 18) the point is 4 px right and 2 px down; from cell (8, 4)'s (34, 18), 0 and 2.
    assert point[:, 4, 7].tolist() == pytest.approx([4 / DIST_UNIT, 2 / DIST_UNIT])
    assert point[:, 4, 8].tolist() == pytest.approx([0.0, 2 / DIST_UNIT])
    assert point[:, 0, 0].tolist() == [0.0, 0.0]
    # sigma = max(0.7, 40 / 4 / 16 = 0.625) = 0.7 cells in x: the next cell has exp(-1 / (2 * 0.49)).
    assert heat[4, 8] == pytest.approx(math.exp(-1 / (2 * 0.49)), rel=1e-6)
    assert weight[0, 0] == 0.0 and heat[0, 0] < 1e-6


@pytest.fixture(scope="module")
def tiny_set(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("tiny")
    render_dataset(Site.from_file(SITE), 3, 5, out, scale=0.25)
    return out


def test_training_is_reproducible_for_a_seed(tiny_set: Path, tmp_path: Path) -> None:
    config = TrainConfig(epochs=1, batch=2, width=8, input_width=160, warmup=1, threads=1, seed=3, crop=96)
    train(tiny_set, config, tmp_path / "a.pt")
    train(tiny_set, config, tmp_path / "b.pt")
    a, b = (torch.load(tmp_path / f"{k}.pt", weights_only=True)["state_dict"] for k in "ab")
    assert a.keys() == b.keys()
    assert all(torch.equal(a[k], b[k]) for k in a)
    c = TrainConfig(epochs=1, batch=2, width=8, input_width=160, warmup=1, threads=1, seed=4, crop=96)
    train(tiny_set, c, tmp_path / "c.pt")
    other = torch.load(tmp_path / "c.pt", weights_only=True)["state_dict"]
    assert not all(torch.equal(a[k], other[k]) for k in a)
    detector = load_detector(tmp_path / "a.pt")
    assert detector.input_width == 160 and detector.meta["images"] == 3


def test_main_reports_a_bad_data_set(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--data", str(tmp_path), "-o", str(tmp_path / "w.pt")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("Error: ") and "is not a robocrane data set" in err and len(err.splitlines()) == 1
