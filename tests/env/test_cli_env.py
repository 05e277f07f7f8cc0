"""``robocrane env check`` and ``robocrane env render`` through click's runner."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from click.testing import CliRunner

from robocrane.cli import cli


def test_env_check_one_case() -> None:
    result = CliRunner().invoke(cli, ["env", "check", "--case", "1", "--steps", "50", "--json"])
    assert result.exit_code == 0, result.output
    assert '"passed": true' in result.output and '"warnings": []' in result.output


def test_env_check_table_fits_80_columns_issue_14() -> None:
    result = CliRunner().invoke(cli, ["env", "check", "--case", "1", "--steps", "20"], terminal_width=80)
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    row = next(line.split() for line in lines if line.strip().startswith("1 "))
    assert row[1] == "passed" and row[-1].count("/") == 1  # "kept/drawn" in one cell, not wrapped
    assert len([line for line in lines if line.strip()]) == 4  # title, header, rule, the one row


def test_env_render_writes_an_image(tmp_path: Path) -> None:
    out = tmp_path / "episode.png"
    result = CliRunner().invoke(cli, ["env", "render", "--case", "2", "--seed", "0", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "the scripted planner" in result.output and "reached the target" in result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    result = CliRunner().invoke(cli, ["env", "render", "--policy", "random", "-o", str(tmp_path / "r.png")])
    assert result.exit_code == 0 and "random actions" in result.output


def test_env_bad_input_exits_2() -> None:
    result = CliRunner().invoke(cli, ["env", "render", "--case", "7", "-o", "x.png"])
    assert result.exit_code == 2 and "Traceback" not in result.output


def test_env_render_to_a_place_it_cannot_write_is_one_line(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    for out, reason in ((blocker / "episode.png", f"{blocker} exists and is not a folder"),
                        (tmp_path / "episode.xyz", "'.xyz' is not an image format matplotlib writes")):
        result = CliRunner().invoke(cli, ["env", "render", "--case", "1", "-o", str(out)])
        assert result.exit_code == 2 and "Traceback" not in result.output
        assert result.stderr.splitlines() == [f"Error: cannot write the episode figure to {out}: {reason}"
                                              + (" (use .png, .svg or .pdf)" if out.suffix == ".xyz" else "")]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]  # nothing written


def test_without_gymnasium_the_cli_names_the_extra() -> None:
    # sys.modules["gymnasium"] = None makes every import of it fail, as without the env extra
    code = "import sys; sys.modules['gymnasium'] = None\nfrom robocrane.cli import main\nmain(['env', 'check'])"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1
    assert 'pip install "robocrane[env]"' in proc.stderr and "Traceback" not in proc.stderr


def test_import_robocrane_does_not_load_gymnasium() -> None:
    code = "import sys, robocrane; robocrane.copma510(); print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "False"
