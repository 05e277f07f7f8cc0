"""One line on stderr when the compiled kernels take a moment to build: the first run after an install.

numba compiles robocrane's kernels on their first call and caches them (in ``__pycache__`` beside the modules,
or numba's user cache where the package folder is not writable); later runs load them in a fraction of a second.
A command that solves wraps its first solve in :func:`compile_notice`: when numba starts compiling (a cache miss,
numba's "numba:compile" event; loading from the cache is no such event, however slow the machine) and is still at
it ``after_s`` seconds later, the line is printed.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

MESSAGE = ("robocrane: compiling the kinematics kernels (once, after an install; later runs load them from "
           "the cache)...")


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
