"""robocrane.plotting: the drawn points are the FK points, files are written, bad input is refused."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError, ModelFileError

pytest.importorskip("matplotlib")
from matplotlib.figure import Figure  # noqa: E402

from robocrane.plotting import crane_points, default_label, draw_crane, plot_crane  # noqa: E402

Q = [math.radians(35), math.radians(-15), math.radians(95), 5.0, 2.0, 1.0, 0.0]


def test_crane_points_follow_the_geometry(crane: robocrane.Crane) -> None:
    points = crane_points(crane, Q)
    assert points.shape == (7, 3)
    np.testing.assert_allclose(points[0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(points[1], [0.0, 0.0, crane.l1], atol=1e-12)                  # luff pivot
    np.testing.assert_allclose(np.linalg.norm(points[2] - points[1]), crane.l3, atol=1e-12)   # inner boom
    np.testing.assert_allclose(np.linalg.norm(np.diff(points[2:], axis=0), axis=1), Q[3:], atol=1e-12)  # d4..d7
    np.testing.assert_allclose(points[-1], crane.position(Q), atol=1e-12)


def test_draw_crane_puts_the_tip_at_the_fk_position(crane: robocrane.Crane) -> None:
    fig = Figure()
    ax_side, ax_top = fig.subplots(1, 2)
    draw_crane(crane, Q, ax_side, ax_top, envelope=True, label="reach")
    tip = crane.position(Q)
    signed_radius = tip[0] * math.cos(Q[0]) + tip[1] * math.sin(Q[0])
    stars = [line for line in ax_side.lines if line.get_marker() == "*"]
    assert len(stars) == 1
    np.testing.assert_allclose([stars[0].get_xdata()[0], stars[0].get_ydata()[0]], [signed_radius, tip[2]],
                               atol=1e-12)
    top_star = next(line for line in ax_top.lines if line.get_marker() == "*")
    np.testing.assert_allclose([top_star.get_xdata()[0], top_star.get_ydata()[0]], tip[:2], atol=1e-12)
    assert "reach" in ax_side.get_legend_handles_labels()[1]
    assert ax_side.get_xlabel() == "signed radius R [m]" and ax_top.get_ylabel() == "y [m]"


def test_draw_crane_makes_its_own_figure(crane: robocrane.Crane) -> None:
    ax_side, ax_top = draw_crane(crane, crane.home, envelope=False)
    assert ax_side.figure is ax_top.figure
    assert default_label(np.asarray(crane.home)) == "theta = (0, -45, 45) deg, d = (3.2, 0.0, 0.0, 0.0) m"


def test_plot_crane_writes_a_png(crane: robocrane.Crane, tmp_path: Path) -> None:
    path = plot_crane(crane, [crane.home, Q], tmp_path / "crane.png", labels=["home", "reach"], dpi=60)
    assert path == tmp_path / "crane.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    single = plot_crane(crane, crane.home, tmp_path / "one.svg", envelope=False)
    assert single.read_text().lstrip().startswith("<?xml")


def test_plot_crane_bad_input(crane: robocrane.Crane, tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError, match="q has 2 values but 7 are expected"):
        plot_crane(crane, [[0.0, 1.0]], tmp_path / "x.png")
    with pytest.raises(InvalidInputError, match="got 1 labels for 2 configurations"):
        plot_crane(crane, [crane.home, Q], tmp_path / "x.png", labels=["one"])
    with pytest.raises(InvalidInputError, match="one configuration"):
        draw_crane(crane, [crane.home, Q])
    with pytest.raises(ModelFileError, match="cannot write the figure"):
        plot_crane(crane, crane.home, tmp_path / "missing" / "x.png", envelope=False)


def test_importing_plotting_does_not_load_matplotlib() -> None:
    code = "import sys, json, robocrane.plotting; print(json.dumps('matplotlib' in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    assert json.loads(out.stdout) is False


def test_workspace_top_view_reach_matches_the_exact_test(crane: robocrane.Crane) -> None:
    from robocrane.plotting import _horizontal_reach

    inner, outer = _horizontal_reach(crane, 0.05)
    # Independent check: the greatest horizontal reach is attained with the outer boom horizontal
    # (theta2 + theta3 = 90 deg) and the inner boom as close to horizontal as the fold window allows.
    q = crane.home.copy()
    q[1], q[2] = 0.0, math.radians(90.0)
    q[3:] = crane.limits.upper[3:]
    assert outer == pytest.approx(float(np.hypot(*crane.position(q)[:2])), abs=0.06)
    assert 0.0 <= inner < outer
    assert crane.reachable([outer - 0.1, 0.0, crane.position(q)[2]])
    assert not crane.reachable([outer + 0.1, 0.0, crane.position(q)[2]])


def test_plot_workspace_writes_a_png(crane: robocrane.Crane, tmp_path: Path) -> None:
    from robocrane.plotting import plot_workspace

    path = plot_workspace(crane, tmp_path / "ws.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ModelFileError):
        plot_workspace(crane, tmp_path / "missing" / "ws.png")


def test_workspace_side_view_is_the_envelope_over_every_slew_angle_issue_14(crane: robocrane.Crane) -> None:
    from matplotlib.path import Path as PolygonPath

    from robocrane.plotting import workspace_figure

    ax_side = workspace_figure(crane, step_m=0.05).axes[0]
    polygons = [PolygonPath(patch.get_xy()) for patch in ax_side.patches]
    assert "every slew angle" in ax_side.get_title()
    labels = ax_side.get_legend_handles_labels()[1]
    assert "reachable at the home slew angle" in labels and "reachable after slewing 180 deg" in labels
    # Independent reference: the exact 3-D test on points of the drawn plane (slew 0: R along x).
    rng = np.random.default_rng(14)
    r = rng.uniform(-20.0, 20.0, 4000)
    z = rng.uniform(-17.0, 23.0, 4000)
    reference = crane.reachable(np.stack([r, np.zeros_like(r), z], axis=-1))
    drawn = np.zeros(r.size, dtype=bool)
    for polygon in polygons:
        drawn |= polygon.contains_points(np.stack([r, z], axis=-1))
    # Points within 2 cm of a boundary may fall either side of the sampled polylines.
    near = np.zeros(r.size, dtype=bool)
    for dr, dz in ((0.02, 0.0), (-0.02, 0.0), (0.0, 0.02), (0.0, -0.02)):
        near |= crane.reachable(np.stack([r + dr, np.zeros_like(r), z + dz], axis=-1)) != reference
    assert reference.sum() > 1000
    assert np.array_equal(drawn[~near], reference[~near])
    assert crane.reachable([-14.0, 0.0, 0.0])  # reached by slewing 180 deg, not at slew 0 (the issue's case)
    assert any(polygon.contains_point((-14.0, 0.0)) for polygon in polygons)
