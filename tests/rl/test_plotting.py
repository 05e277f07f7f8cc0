"""Figure 8 (rl/plotting.py): the plotted curves against hand-normalized and hand-smoothed values."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("matplotlib")

import robocrane.rl.plotting as plotting  # noqa: E402
from robocrane.errors import InvalidInputError, ModelFileError  # noqa: E402
from robocrane.rl.plotting import plot_training  # noqa: E402

NAN = math.nan


def run(returns: list[float], preset: str = "ppo", seed: int = 0) -> dict:
    updates = [{"global_step": 100 * (i + 1), "episode_return": r, "actor_loss": -0.01 * i, "critic_loss": 1.0 + i}
               for i, r in enumerate(returns)]
    return {"settings": {"preset": preset, "case": 1, "seed": seed}, "updates": updates, "path": f"runs/{preset}"}


@pytest.fixture
def drawn(monkeypatch):
    """The figure's lines and legend, read just before it is saved."""
    seen: dict = {}
    real = plotting.save_figure

    def spy(fig, path, **kwargs):
        axes = fig.axes
        seen["lines"] = [[(line.get_xdata().tolist(), line.get_ydata().tolist(), line.get_color())
                          for line in ax.lines] for ax in axes]
        seen["legend"] = [t.get_text() for t in axes[0].get_legend().get_texts()]
        seen["yscale"] = [ax.get_yscale() for ax in axes]
        return real(fig, path, **kwargs)

    monkeypatch.setattr(plotting, "save_figure", spy)
    return seen


def test_returns_are_min_max_normalized_over_all_runs_then_trailing_means(drawn, tmp_path):
    # Returns 0..20 over both runs: normalized [0, .5, nan, 1] and [.25, .75]; a 2-update trailing mean
    # over finite values gives [0, .25, .5, 1] and [.25, .5].
    runs = [run([0.0, 10.0, NAN, 20.0], "ppo", 0), run([5.0, 15.0], "ppo", 1)]
    path = plot_training(runs, tmp_path / "fig.png", labels=["PPO", "PPO"], smooth=2)
    assert path == tmp_path / "fig.png" and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (x0, y0, c0), (x1, y1, c1) = drawn["lines"][0]
    assert x0 == [100, 200, 300, 400] and x1 == [100, 200]
    np.testing.assert_allclose(y0, [0.0, 0.25, 0.5, 1.0])
    np.testing.assert_allclose(y1, [0.25, 0.5])
    assert c0 == c1 and drawn["legend"] == ["PPO"]  # one label, one colour, one legend entry
    np.testing.assert_allclose(drawn["lines"][1][0][1], [0.0, -0.005, -0.015, -0.025])  # actor loss, smoothed
    assert drawn["yscale"] == ["linear", "linear", "log"]


def test_default_labels_name_preset_case_and_seed(drawn, tmp_path):
    plot_training([run([1.0, 2.0], "default", 3), run([1.0], "ppo-i", 0)], tmp_path / "fig.svg")
    assert drawn["legend"] == ["default, case 1, seed 3", "ppo-i, case 1, seed 0"]
    assert drawn["lines"][0][0][2] != drawn["lines"][0][1][2]


def test_runs_without_finished_episodes_plot_nan_without_failing(drawn, tmp_path):
    plot_training([run([NAN, NAN])], tmp_path / "fig.png", smooth=1)
    assert all(math.isnan(v) for v in drawn["lines"][0][0][1])


@pytest.mark.parametrize("kwargs, message", [
    ({"runs": []}, "plot_training needs at least one run"),
    ({"labels": ["a", "b"]}, "plot_training got 2 labels for 1 runs"),
    ({"labels": "a"}, "plot_training got a string for 1 runs"),
    ({"smooth": 0}, "smooth must be a positive integer"),
    ({"smooth": True}, "smooth must be a positive integer"),
])
def test_bad_arguments_are_one_invalid_input_error(tmp_path, kwargs, message):
    args = {"runs": [run([1.0])], "path": tmp_path / "fig.png", **kwargs}
    with pytest.raises(InvalidInputError, match=message):
        plot_training(**args)
    assert not (tmp_path / "fig.png").exists()


def test_an_unwritable_or_unknown_target_leaves_the_existing_file(tmp_path):
    existing = tmp_path / "fig.png"
    existing.write_bytes(b"keep")
    with pytest.raises(ModelFileError, match="is not an image format"):
        plot_training([run([1.0])], tmp_path / "fig.xyz")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ModelFileError, match="cannot write the training figure"):
        plot_training([run([1.0])], blocker / "fig.png")
    assert existing.read_bytes() == b"keep"
