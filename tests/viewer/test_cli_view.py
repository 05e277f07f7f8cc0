"""``robocrane view``: the written page, the served page and Ctrl-C, and one line with exit 2 for every bad input."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest
from click.testing import CliRunner, Result

pytest.importorskip("meshcat")

from robocrane.cli import cli  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
HEADER = "t,q1,q2,q3,q4,q5,q6,q7"
HOME = "0,-0.7853981633974483,0.7853981633974483,3.2,0,0,0"


def run(*args: str) -> Result:
    return CliRunner().invoke(cli, list(args), prog_name="robocrane")


def assert_one_line_error(result: Result, message: str) -> None:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert result.stderr.splitlines() == [message]


def urls(page: str) -> set[str]:
    return set(re.findall(r"https?://[^\s\"'<>)]+", page))


def commands(page: str) -> list[dict]:
    """The meshcat commands embedded in a written page, decoded."""
    import base64

    import umsgpack

    block = page.split("var robocraneScene = [", 1)[1].split("];", 1)[0]
    return [umsgpack.unpackb(base64.b64decode(text)) for text in re.findall(r'"([A-Za-z0-9+/=]+)"', block)]


def test_help() -> None:
    result = run("view", "--help")
    assert result.exit_code == 0
    assert result.output.startswith("Usage: robocrane view ")
    assert "In Python:" in result.output


def test_configuration_html(tmp_path) -> None:
    out = tmp_path / "crane.html"
    result = run("view", "--theta", "30", "-40", "80", "--d", "5", "1", "1", "0", "--html", str(out))
    assert result.exit_code == 0, result.output
    assert result.stdout == f"Wrote {out} (crane copma510)\n"
    page = out.read_text()
    assert page.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in page
    assert urls(page) <= {"http://www.w3.org/1999/xhtml"}  # meshcat's script names the XHTML namespace only
    assert "<link" not in page and " src=" not in page


def test_lift_html_and_trajectory(tmp_path) -> None:
    out = tmp_path / "lift.html"
    result = run("view", "--case", "2", "--seed", "3", "--html", str(out))
    assert result.exit_code == 0, result.output
    assert re.fullmatch(rf"Wrote {re.escape(str(out))} \(case 2, seed 3, scripted: \d+ steps, success\)\n",
                        result.stdout)
    sent = commands(out.read_text())
    animations = [c for c in sent if c["type"] == "set_animation"]
    assert len(animations) == 1 and sent[-1] is animations[0]  # replayed last, after the objects it moves
    animated = {a["path"] for a in animations[0]["animations"]}
    assert {"/meshcat/robocrane/crane/tele4", "/meshcat/robocrane/rigging/load"} <= animated
    objects = {c["path"] for c in sent if c["type"] == "set_object"}
    assert animated <= objects and "/meshcat/robocrane/site/target" in objects
    traj = tmp_path / "traj.csv"
    traj.write_text(f"{HEADER}\n0,{HOME}\n1.5,0.2,-0.7,0.9,3.6,0.5,0,0\n4,0.6,-0.6,1.0,4.0,1.0,0.5,0\n")
    result = run("view", "--case", "1", "--trajectory", str(traj), "--html", str(out))
    assert result.exit_code == 0, result.output
    assert result.stdout == f"Wrote {out} (case 1, seed 0, trajectory: 2 steps)\n"


@pytest.mark.parametrize(("args", "message"), [
    (["--case", "5"], "Error: Invalid value for '--case': 5 is not in the range 1<=x<=4. "
                      "(see 'robocrane view --help')"),
    (["--case", "two"], "Error: Invalid value for '--case': 'two' is not a valid integer range. "
                        "(see 'robocrane view --help')"),
    (["--theta", "0", "-45", "45", "--case", "1"],
     "Error: give --theta/--d for one configuration or --case for a lift, not both"),
    (["--trajectory", "t.csv"], "Error: --trajectory animates a lift: give --case too (its site and scenario)"),
    (["--d", "3.2", "0", "0", "0"], "Error: --d goes with --theta: give the three angles too"),
    (["--theta", "0", "nan", "45"], "Error: Invalid value for '--theta': value 2 of --theta must be a finite number, "
                                    "got 'nan' (see 'robocrane view --help')"),
])
def test_bad_options(args: list[str], message: str, tmp_path) -> None:
    assert_one_line_error(run("view", *args, "--html", str(tmp_path / "x.html")), message)
    assert not (tmp_path / "x.html").exists()


def test_out_of_limit_joint() -> None:
    result = run("view", "--theta", "0", "30", "45", "--html", "x.html")
    assert result.exit_code == 2 and len(result.stderr.splitlines()) == 1
    assert result.stderr.startswith("Error: ") and "luff" in result.stderr


@pytest.mark.parametrize(("text", "message"), [
    (None, "cannot read the trajectory {path}: No such file or directory"),
    (f"{HEADER}\n0,{HOME}\n1,nan,-0.7,0.7,3.2,0,0,0\n", "trajectory {path}, line 3: q1 = nan is not finite"),
    (f"{HEADER}\n1,{HOME}\n1,{HOME}\n", "trajectory {path}, line 3: the time must increase, got t = 1 s after t = 1 s"),
    ("t,q1,q2,q3\n0,0,0,0\n", "trajectory {path}: the header must be t,q1,q2,q3,q4,q5,q6,q7 (then optionally "
                              "qd1,...,qd7), got t,q1,q2,q3"),
])
def test_bad_trajectory(text: str | None, message: str, tmp_path) -> None:
    path = tmp_path / "traj.csv"
    if text is not None:
        path.write_text(text)
    out = tmp_path / "x.html"
    assert_one_line_error(run("view", "--case", "2", "--trajectory", str(path), "--html", str(out)),
                          "Error: " + message.format(path=path))
    assert not out.exists()


def test_unwritable_html(tmp_path) -> None:
    missing = tmp_path / "no" / "such" / "folder" / "x.html"
    assert_one_line_error(run("view", "--html", str(missing)),
                          f"Error: cannot write the HTML view to {missing}: No such file or directory")
    folder = tmp_path / "folder.html"
    folder.mkdir()
    assert_one_line_error(run("view", "--html", str(folder)),
                          f"Error: Invalid value for '--html': File '{folder}' is a directory. "
                          f"(see 'robocrane view --help')")
    assert folder.is_dir() and list(folder.iterdir()) == []
    blocker = tmp_path / "file"
    blocker.write_text("kept")
    assert_one_line_error(run("view", "--html", str(blocker / "x.html")),
                          f"Error: cannot write the HTML view to {blocker / 'x.html'}: {blocker} exists and is not "
                          f"a folder")
    assert blocker.read_text() == "kept"


def test_unknown_policy_file(tmp_path) -> None:
    pytest.importorskip("torch")  # policy files are read by robocrane.rl (the rl extra)
    result = run("view", "--case", "1", "--policy", str(tmp_path / "nothing.pt"), "--html", str(tmp_path / "x.html"))
    assert result.exit_code == 2 and len(result.stderr.splitlines()) == 1
    assert "nothing.pt" in result.stderr and "Traceback" not in result.output


def test_serves_until_ctrl_c() -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "robocrane", "view"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline() if proc.stdout else ""
        match = re.fullmatch(r"serving the view \(crane copma510\) at (http://127\.0\.0\.1:\d+/) \(Ctrl-C stops\)\n",
                             line)
        assert match, line
        with urllib.request.urlopen(match.group(1), timeout=10) as response:
            page = response.read().decode("utf-8")
        assert page.startswith("<!DOCTYPE html>") and "robocrane view: copma510" in page
        with pytest.raises(urllib.error.HTTPError):
            urllib.request.urlopen(match.group(1) + "other", timeout=10)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130
    assert (out, err) == ("", "robocrane view: stopped (Ctrl-C)\n")
