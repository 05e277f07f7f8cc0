"""Writing output files, shared by every layer: a failed write is one :class:`ModelFileError` naming the file.

The command line prints that error as one line (exit 2) instead of a traceback; library callers catch one
exception type for every file robocrane writes (figures, URDF, checkpoints, run records).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from robocrane.errors import ModelFileError

__all__ = ["check_known_keys", "make_folder", "output_file", "save_figure"]


@contextmanager
def output_file(path: str | os.PathLike[str], what: str, *, make_parents: bool = False) -> Iterator[Path]:
    """``path`` as a :class:`~pathlib.Path` to write inside the block; an ``OSError`` there is a ModelFileError.

    Args:
        path: The file to write.
        what: What is written, for the message ("the figure", "the checkpoint").
        make_parents: Create the missing parent folders first.

    Raises:
        ModelFileError: ``cannot write <what> to <path>: <reason>`` when the folders cannot be created or the
            block raises ``OSError`` (a missing or read-only folder, a directory in the file's place, a full disk).
    """
    target = Path(path)
    try:
        if make_parents:
            target.parent.mkdir(parents=True, exist_ok=True)
        yield target
    except OSError as exc:
        raise ModelFileError(f"cannot write {what} to {target}: {_reason(exc)}") from exc


def make_folder(path: str | os.PathLike[str], what: str) -> Path:
    """Create the folder ``path`` (and its parents) if missing.

    Raises:
        ModelFileError: ``cannot create <what> <path>: <reason>``.
    """
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ModelFileError(f"cannot create {what} {folder}: {_reason(exc)}") from exc
    return folder


def _reason(exc: OSError) -> str:
    """The OS's reason; where a file stands in the place of a folder of the path, that file."""
    if isinstance(exc, (FileExistsError, NotADirectoryError)) and exc.filename:
        for part in (Path(exc.filename), *Path(exc.filename).parents):
            if part.exists() and not part.is_dir():
                return f"{part} exists and is not a folder"
    return exc.strerror or str(exc)


def save_figure(fig: Any, path: str | os.PathLike[str], *, what: str = "the figure", dpi: float | None = None,
                make_parents: bool = False) -> Path:
    """Write the matplotlib figure ``fig`` to ``path``, its format from the suffix (.png, .svg, .pdf, ...).

    The format is checked before anything is written, so an unknown suffix leaves the disk as it was.

    Raises:
        ModelFileError: For a suffix matplotlib cannot write, or when writing fails (:func:`output_file`).
    """
    target = Path(path)
    formats = fig.canvas.get_supported_filetypes()
    suffix = target.suffix.lower().lstrip(".")
    if suffix not in formats:
        shown = f"'.{suffix}'" if suffix else "no suffix"
        raise ModelFileError(f"cannot write {what} to {target}: {shown} is not an image format matplotlib writes "
                             f"(use .png, .svg or .pdf)")
    with output_file(target, what, make_parents=make_parents) as out:
        fig.savefig(out, dpi="figure" if dpi is None else dpi)
    return target


def check_known_keys(table: dict[str, Any], keys: tuple[str, ...], where: str) -> None:
    """Refuse the keys of a file's ``table`` outside ``keys``: a misspelt key would otherwise be ignored silently.

    Raises:
        ModelFileError: ``<where>: unknown key(s) ...; the keys are ...``.
    """
    unknown = [str(key) for key in table if key not in keys]
    if unknown:
        raise ModelFileError(f"{where}: unknown key(s) {', '.join(unknown)}; the keys are {', '.join(keys)}")
