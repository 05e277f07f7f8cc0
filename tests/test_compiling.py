"""How the CLI runs the kernels: uncompiled for one solve, with the compiled answers; the compile notice, printed
only when numba compiles for longer than its delay."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from numba.core import event

from robocrane.commands.compiling import MESSAGE, compile_notice, interpret_kernels


def test_a_long_compile_prints_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    with compile_notice(after_s=0.05), event.trigger_event("numba:compile", data={}):
        time.sleep(0.3)
    assert capsys.readouterr().err == MESSAGE + "\n"


def test_a_slow_body_without_compiling_prints_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    with compile_notice(after_s=0.05):
        time.sleep(0.3)  # a slow cache load, say: no "numba:compile" event
    assert capsys.readouterr().err == ""


def test_a_short_compile_prints_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    with compile_notice(after_s=0.5), event.trigger_event("numba:compile", data={}):
        pass
    time.sleep(0.7)  # the timer was cancelled with the block
    assert capsys.readouterr().err == ""


# -- interpret_kernels: a command of one solve runs the kernels uncompiled, with the same answers ---------------
#: Runs the CLI as ``robocrane`` does, after starting numba first when told to (as a Python session would: the
#: kernels then stay compiled), and says on stderr, at exit, whether the kernels ran compiled.
RUN_CLI = """
import atexit, sys

def report():
    import robocrane.kinematics.closed_form as cf
    print("kernels: " + ("compiled" if hasattr(cf.solve_checked, "py_func") else "interpreted"), file=sys.stderr)

atexit.register(report)
if sys.argv[1] == "numba-first":
    import numba
from robocrane.cli import main
main(sys.argv[2:])
"""
PICK = ("pick", "--site", str(Path(__file__).parents[1] / "examples" / "site.toml"), "--setup", "3")


def run_cli(*args: str, numba_first: bool = False, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"}
    return subprocess.run([sys.executable, "-c", RUN_CLI, "numba-first" if numba_first else "-", *args],
                          capture_output=True, text=True, env=env, cwd=cwd, timeout=600)


def answer(done: subprocess.CompletedProcess[str]) -> dict[str, object]:
    got = json.loads(done.stdout)
    got.pop("solve_time_s", None)
    return got


@pytest.mark.parametrize("args", [
    ("ik", "6", "2", "8"),
    ("ik", "3", "-4", "2", "--from", "30", "-10", "20", "4", "1", "0", "0"),
    ("ik", "40", "0", "0"),  # unreachable: the nearest reachable point's search too
    (*PICK, "--bbox", "600", "300", "700", "420", "--z", "2.6"),
    (*PICK, "--bbox", "0", "0", "40", "30", "--z", "2.6"),  # a container outside the pick-up zone
])
def test_one_solve_runs_interpreted_with_the_compiled_answer(args: tuple[str, ...]) -> None:
    interpreted, compiled = run_cli(*args, "--json"), run_cli(*args, "--json", numba_first=True)
    assert interpreted.stderr.splitlines()[-1] == "kernels: interpreted"
    assert compiled.stderr.splitlines()[-1] == "kernels: compiled"
    assert answer(interpreted) == answer(compiled)  # JSON keeps every bit of a float
    assert interpreted.returncode == compiled.returncode


def test_a_batch_runs_compiled(tmp_path: Path) -> None:
    (tmp_path / "t.csv").write_text("x,y,z\n6,2,8\n3,-4,2\n")
    done = run_cli("ik", "--batch", "t.csv", "-o", "out.csv", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines()[-1] == "kernels: compiled"


def test_a_process_where_numba_runs_keeps_its_kernels(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("NUMBA_DISABLE_JIT", raising=False)
    assert "numba" in sys.modules  # imported by this test module
    interpret_kernels()
    assert "NUMBA_DISABLE_JIT" not in os.environ
