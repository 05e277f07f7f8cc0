"""The localization commands of the CLI (pick, plot): exit codes and output.

The expected pixels and points are built here from the site's camera by hand-checked geometry
(tests/localization/test_camera.py pins the camera itself); the CLI must reproduce the library's plan.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result

from robocrane.cli import cli
from robocrane.localization import Site

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "site.toml"

TWO_SETUPS = """
name = "two"
[[setups]]
id = 1
base = { x = 0.0, y = 0.0, heading_deg = 0.0 }
zone = { x_min = 4.0, x_max = 12.0, y_min = -4.0, y_max = 4.0 }
[setups.camera]
fx = 900.0
fy = 900.0
cx = 640.0
cy = 360.0
width = 1280
height = 720
position = [20.0, 0.0, 10.0]
look_at = [25.0, 0.0, 0.0]
[[setups]]
id = 2
base = { x = 30.0, y = 0.0, heading_deg = 180.0 }
zone = { x_min = 18.0, x_max = 26.0, y_min = -4.0, y_max = 4.0 }
[setups.camera]
fx = 900.0
fy = 900.0
cx = 640.0
cy = 360.0
position = [20.0, 0.0, 10.0]
look_at = [25.0, 0.0, 0.0]
"""


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), prog_name="robocrane")


def detection(setup_id: int, point: list[float]) -> list[str]:
    uv = Site.from_file(EXAMPLE).setup(setup_id).camera.project(point)
    return [f"{uv[0] - 50:.9f}", f"{uv[1] - 30:.9f}", f"{uv[0] + 50:.9f}", f"{uv[1] + 30:.9f}"]


def test_pick_json_lands_on_the_approach_point() -> None:
    top = [27.0, -4.5, 2.6]
    result = run("pick", "--site", str(EXAMPLE), "--setup", "3", "--bbox", *detection(3, top), "--z", "2.6",
                 "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["success"] is True and data["setup"] == 3 and data["in_zone"] is True
    np.testing.assert_allclose(data["point_site"], top, atol=1e-6)
    np.testing.assert_allclose(data["approach_site"], [27.0, -4.5, 4.6], atol=1e-6)
    # Setup 3 stands at (18, -4) facing -x: site (27, -4.5) is 9 m behind it and 0.5 m to its left.
    np.testing.assert_allclose(data["target_crane"], [-9.0, 0.5, 4.6], atol=1e-6)
    assert np.linalg.norm(np.array(data["tip_site"]) - [27.0, -4.5, 4.6]) < 1e-6
    assert len(data["q"]) == 7 and data["reason"] == "" and data["reachable_setups"] == []


def test_pick_table_in_degrees_and_metres() -> None:
    result = run("pick", "--site", str(EXAMPLE), "--setup", "3", "--bbox", *detection(3, [27.0, -4.5, 2.6]),
                 "--z", "2.6", "--clearance", "3")
    assert result.exit_code == 0, result.output
    assert "Pick from setup 3" in result.stdout and "Joint command" in result.stdout
    assert "(27.000, -4.500, 5.600)" in result.stdout  # the approach point with a 3 m clearance
    for name, unit in (("slew", "deg"), ("luff", "deg"), ("tele4", "m")):
        assert any(line.split()[:1] == [name] and line.split()[-1] == unit for line in result.stdout.splitlines())


def test_pick_from_the_current_configuration() -> None:
    bbox = detection(3, [27.0, -4.5, 2.6])
    first = json.loads(run("pick", "--site", str(EXAMPLE), "--setup", "3", "--bbox", *bbox, "--z", "2.6",
                           "--json").stdout)
    q = first["q"]
    typed = [f"{math.degrees(v):.12f}" for v in q[:3]] + [f"{v:.12f}" for v in q[3:]]
    again = run("pick", "--site", str(EXAMPLE), "--setup", "3", "--bbox", *bbox, "--z", "2.6", "--json",
                "--from", *typed)
    assert again.exit_code == 0, again.output
    np.testing.assert_allclose(json.loads(again.stdout)["q"], q, atol=1e-6)


def test_pick_out_of_reach_exits_1_and_names_the_setups(tmp_path: Path) -> None:
    site = tmp_path / "two.toml"
    site.write_text(TWO_SETUPS)
    camera = Site.from_file(site).setup(1).camera
    u, v = camera.project([25.0, 0.0, 0.0])
    result = run("pick", "--site", str(site), "--setup", "1", "--bbox", str(u - 40), str(v - 40), str(u + 40),
                 str(v + 40), "--z", "0")
    assert result.exit_code == 1
    assert "out of reach from setup 1" in result.stderr
    assert "setup positions 2 can reach it" in result.stderr
    assert "Traceback" not in result.output
    as_json = run("pick", "--site", str(site), "--setup", "1", "--bbox", str(u - 40), str(v - 40), str(u + 40),
                  str(v + 40), "--z", "0", "--json")
    assert as_json.exit_code == 1
    assert json.loads(as_json.stdout)["reachable_setups"] == [2]


@pytest.mark.parametrize(("args", "message"), [
    (["--setup", "9", "--bbox", "500", "200", "600", "300", "--z", "2.6"], "has no setup position 9"),
    (["--setup", "3", "--bbox", "500", "200", "600", "nan", "--z", "2.6"], "value 4 of --bbox must be a finite"),
    (["--setup", "3", "--bbox", "500", "200", "600", "--z", "2.6"], "--bbox"),
    (["--setup", "3", "--bbox", "600", "200", "500", "300", "--z", "2.6"], "x1 <= x2 and y1 <= y2"),
    (["--setup", "3", "--bbox", "1300", "200", "1400", "300", "--z", "2.6"], "outside the 1280x720 image"),
    (["--setup", "3", "--bbox", "500", "200", "600", "300", "--z", "20"], "behind the camera"),
    (["--setup", "3", "--bbox", "500", "200", "600", "300", "--z", "abc"], "--z must be a number"),
    (["--setup", "3", "--bbox", "500", "200", "600", "300", "--z", "2", "--clearance", "-1"],
     "clearance must be a non-negative"),
    (["--setup", "3", "--bbox", "500", "200", "600", "300", "--z", "2", "--from", "0", "0"], "--from"),
])
def test_pick_bad_input_exits_2(args: list[str], message: str) -> None:
    result = run("pick", "--site", str(EXAMPLE), *args)
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert "Traceback" not in result.output


def test_pick_bad_site_file_exits_2(tmp_path: Path) -> None:
    missing = run("pick", "--site", str(tmp_path / "none.toml"), "--setup", "1", "--bbox", "1", "1", "2", "2",
                  "--z", "0")
    assert missing.exit_code == 2 and "site file not found" in missing.stderr
    bad = tmp_path / "bad.toml"
    bad.write_text(TWO_SETUPS.replace(
        "look_at = [25.0, 0.0, 0.0]", "rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 5]]", 1))
    result = run("pick", "--site", str(bad), "--setup", "1", "--bbox", "1", "1", "2", "2", "--z", "0")
    assert result.exit_code == 2
    assert "setup #1 (id 1) camera: camera rotation (camera-to-world) is not a rotation matrix" in result.stderr


def test_plot_writes_a_png(tmp_path: Path) -> None:
    out = tmp_path / "crane.png"
    result = run("plot", "--theta", "30", "-45", "60", "--d", "4", "1", "1", "0", "-o", str(out))
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == f"Wrote {out}"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from matplotlib.image import imread

    height, width = imread(out).shape[:2]
    assert (width, height) == (1800, 825)  # 12 x 5.5 in at 150 dpi: side and top view


def test_plot_radians_and_default_extensions(tmp_path: Path) -> None:
    out = tmp_path / "crane.svg"
    result = run("plot", "--theta", "0", str(-math.pi / 4), str(math.pi / 4), "--radians", "-o", str(out))
    assert result.exit_code == 0, result.output
    assert out.read_text().lstrip().startswith("<?xml")


@pytest.mark.parametrize(("args", "message"), [
    (["--theta", "0", "-45", "45", "--d", "4", "1", "1", "9"], "tele4 = 9 m is above its upper limit 2.6 m"),
    (["--theta", "0", "-45"], "--theta"),
    (["--theta", "0", "-45", "x"], "value 3 of --theta must be a number"),
])
def test_plot_bad_input_exits_2(tmp_path: Path, args: list[str], message: str) -> None:
    result = run("plot", *args, "-o", str(tmp_path / "c.png"))
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert not (tmp_path / "c.png").exists()
