"""How commands run robocrane's compiled kernels: interpreted for a command of a few solves, and one line on
stderr when the kernels take a moment to build (the first run after an install).

A command that solves one target (``ik X Y Z``, ``pick``) calls :func:`interpret_kernels` first. Starting numba's
compiled code costs about 0.7 s in every process, however warm the cache: numba's import (0.25 s) and, with the
first kernel loaded from the cache, its whole target registry (0.45 s, scipy.linalg's import among it), against
0.1 ms for a solve interpreted. The kernels are plain Python, so uncompiled they are the same code giving the same
answers (``NUMBA_DISABLE_JIT=1``, as CI runs the kinematics' tests too); commands that solve many (``ik --batch``,
the environment, the planners) keep them compiled.

numba compiles robocrane's kernels on their first call and caches them (in ``__pycache__`` beside the modules,
or numba's user cache where the package folder is not writable); later runs load them in a fraction of a second.
A command that solves wraps its first solve in :func:`compile_notice`: when numba starts compiling (a cache miss,
numba's "numba:compile" event; loading from the cache is no such event, however slow the machine) and is still at
it ``after_s`` seconds later, the line is printed.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

MESSAGE = ("robocrane: compiling the kinematics kernels (once, after an install; later runs load them from "
           "the cache)...")


def interpret_kernels() -> None:
    """Run robocrane's kernels uncompiled in this process if numba has not started in it yet.

    numba reads ``NUMBA_DISABLE_JIT`` once, at its import, and robocrane's kernel modules import numba when first
    used, so a command calls this before its first solve. Where numba has started already (a Python session, a
    test process), the kernels stay as they are, compiled or not: one process never mixes the two.
    """
    if "numba" not in sys.modules:
        os.environ["NUMBA_DISABLE_JIT"] = "1"


@contextmanager
def compile_notice(after_s: float = 2.0) -> Iterator[None]:
    """Print :data:`MESSAGE` to stderr if numba compiles within the body for more than ``after_s`` seconds."""
    from numba.core import event

    timer = threading.Timer(after_s, lambda: print(MESSAGE, file=sys.stderr, flush=True))
    timer.daemon = True

    class FirstCompile(event.Listener):
        def on_start(self, event: Any) -> None:
            if not timer.is_alive() and not timer.finished.is_set():
                timer.start()

        def on_end(self, event: Any) -> None:
            pass

    try:
        with event.install_listener("numba:compile", FirstCompile()):
            yield
    finally:
        timer.cancel()
