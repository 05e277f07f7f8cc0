"""The compile notice of the CLI: printed only when numba compiles for longer than its delay."""

from __future__ import annotations

import time

import pytest
from numba.core import event

from robocrane.commands.compiling import MESSAGE, compile_notice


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
