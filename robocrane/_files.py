"""Writing output files, shared by every layer: atomically, and a failed write is one :class:`ModelFileError`.

Every file robocrane writes (CSV, JSON, figures, URDF, checkpoints, run records) goes through
:func:`output_file`: the content is written to a temporary file in the target's folder and renamed over the
target only once it is complete, so an interrupted or failed write leaves the old file, or nothing (issue 14).
The command line prints the error as one line (exit 2) instead of a traceback; library callers catch one
exception type for every file robocrane writes.
"""

from __future__ import annotations

import os
import secrets
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from robocrane.errors import ModelFileError

__all__ = ["check_known_keys", "make_folder", "open_output", "output_file", "save_figure"]


@contextmanager
def output_file(path: str | os.PathLike[str], what: str, *, make_parents: bool = False) -> Iterator[Path]:
    """A temporary path to write inside the block, renamed over ``path`` when the block ends without error.

    The temporary file lies in the target's folder (a rename within one file system is atomic) and is
    removed when the block raises, Ctrl-C included. A target that exists and is not a regular file (a
    device such as ``/dev/null``, a named pipe) cannot be replaced: it is written in place. A symbolic
    link to a file keeps pointing at it: the file it names is replaced. The new file keeps the mode of the
    file it replaces (or gets the usual mode, 0666 less the umask).

    Args:
        path: The file to write.
        what: What is written, for the message ("the figure", "the checkpoint").
        make_parents: Create the missing parent folders first.

    Raises:
        ModelFileError: ``cannot write <what> to <path>: <reason>`` when the folders cannot be created,
            ``path`` is a folder, or the block raises ``OSError`` (a missing or read-only folder, a file in the
            place of a folder, a full disk).
    """
    target = Path(path)
    try:
        if make_parents:
            target.parent.mkdir(parents=True, exist_ok=True)
        final = Path(os.path.realpath(target)) if target.is_symlink() else target
        if final.is_dir():
            raise IsADirectoryError(21, "Is a directory", str(target))
        if final.exists() and not final.is_file():  # a device or a pipe: no rename possible
            yield final
            return
        temporary = _create_temporary(final)
        try:
            yield temporary
            if final.exists():
                os.chmod(temporary, stat.S_IMODE(final.stat().st_mode))
            os.replace(temporary, final)
        except BaseException:
            temporary.unlink(missing_ok=True)
            raise
    except OSError as exc:
        raise ModelFileError(f"cannot write {what} to {target}: {_reason(exc)}") from exc


def _create_temporary(final: Path) -> Path:
    """An empty new file beside ``final`` (hidden, named after it), created with mode 0666 less the umask."""
    for _ in range(100):
        temporary = final.with_name(f".{final.name}.{secrets.token_hex(4)}.tmp")
        try:
            os.close(os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return temporary
    raise FileExistsError(17, "no free temporary name", str(final))


@contextmanager
def open_output(path: str | os.PathLike[str], what: str, *, newline: str | None = None) -> Iterator[IO[str]]:
    """A text file (UTF-8) to write inside the block, written through :func:`output_file` (atomically).

    Raises:
        ModelFileError: As :func:`output_file`, also when writing or closing the file fails.
    """
    with output_file(path, what) as temporary:
        with open(temporary, "w", encoding="utf-8", newline=newline) as handle:
            yield handle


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

    The format is checked before anything is written, so an unknown suffix leaves the disk as it was; the
    file is written atomically (:func:`output_file`).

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
        fig.savefig(out, format=suffix, dpi="figure" if dpi is None else dpi)  # out is a temporary name
    return target


def check_known_keys(table: dict[str, Any], keys: tuple[str, ...], where: str) -> None:
    """Refuse the keys of a file's ``table`` outside ``keys``: a misspelt key would otherwise be ignored silently.

    Raises:
        ModelFileError: ``<where>: unknown key(s) ...; the keys are ...``.
    """
    unknown = [str(key) for key in table if key not in keys]
    if unknown:
        raise ModelFileError(f"{where}: unknown key(s) {', '.join(unknown)}; the keys are {', '.join(keys)}")
