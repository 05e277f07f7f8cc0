"""One line on stderr when the compiled kernels take a moment to build: the first run after an install.

numba compiles robocrane's kernels on their first call and caches them (in ``__pycache__`` beside the modules,
or numba's user cache where the package folder is not writable); later runs load them in a fraction of a second.
A command that solves wraps its first solve in :func:`compile_notice`, which prints its line only if the call is
still running after ``after_s`` seconds, so a warm run prints nothing.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

MESSAGE = ("robocrane: compiling the kinematics kernels (once, after an install; later runs load them from "
           "the cache)...")


@contextmanager
def compile_notice(after_s: float = 2.0) -> Iterator[None]:
    """Print :data:`MESSAGE` to stderr if the body still runs after ``after_s`` seconds."""
    timer = threading.Timer(after_s, lambda: print(MESSAGE, file=sys.stderr, flush=True))
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
