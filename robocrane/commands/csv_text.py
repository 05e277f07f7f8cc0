"""CSV text of number tables: reading named columns, writing rows of floats, quoting text fields.

Reading: :func:`read_columns` parses a well-formed file with numpy's C reader and falls back to the csv
module's row reader only to name the first malformed entry (its line and column). Writing:
:func:`number_lines` gives each row of a float array as comma-separated numbers in the shortest text that
reads back to the same float (orjson's compiled formatter, about 15x faster than ``repr`` per number);
non-finite values are written as Python writes them (``nan``, ``inf``, ``-inf``).
"""

from __future__ import annotations

import csv
import io
import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import orjson

from robocrane.errors import InvalidInputError


def read_columns(path: Path, columns: Sequence[str], rows: str = "rows") -> np.ndarray:
    """The ``(N, len(columns))`` numbers of a CSV file whose header names ``columns`` (any order, any case).

    ``rows`` names the rows in the error of a file without any ("targets", "waypoints").

    Other columns may be present; they must hold numbers too. Blank lines are skipped and an Excel
    byte-order mark is read.

    Raises:
        InvalidInputError: An unreadable file, a header without the columns, a row of the wrong length, a
            field that is not a finite number (naming its line and column), or no rows.
    """
    try:
        text = path.read_text(encoding="utf-8-sig")  # -sig: Excel's byte-order mark
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"cannot read {path}: {exc}") from exc
    found = parse_plain(text, columns)
    return found if found is not None else read_rows(path, columns, rows)


def parse_plain(text: str, columns: Sequence[str]) -> np.ndarray | None:
    """:func:`read_columns` of a CSV text without quotes, blanks in numbers or other oddities; None otherwise."""
    if '"' in text or "_" in text:  # quoted fields, or numbers like 1_0 that float() would take: the row reader
        return None
    start = 0
    while True:  # the header: the first line that is not blank
        end = text.find("\n", start)
        line = text[start:] if end < 0 else text[start:end]
        if line.strip():
            break
        if end < 0:
            return None
        start = end + 1
    names = [cell.strip().lower() for cell in line.split(",")]
    if not set(columns) <= set(names) or end < 0:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an empty body is a warning of numpy's: the row reader words it
            values = np.loadtxt(io.StringIO(text[end + 1:]), delimiter=",", ndmin=2, comments=None, dtype=np.float64)
    except (ValueError, UserWarning):
        return None
    if values.shape[1] != len(names) or not np.isfinite(values).all():
        return None
    return np.ascontiguousarray(values[:, [names.index(name) for name in columns]])


def read_rows(path: Path, columns: Sequence[str], rows_name: str = "rows") -> np.ndarray:
    """:func:`read_columns` row by row, naming the line (and column) of the first malformed entry."""
    rows: list[tuple[float, ...]] = []
    wanted = ", ".join(columns)
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:  # -sig: Excel's byte-order mark
            reader = csv.reader(handle)
            header = next((row for row in reader if any(cell.strip() for cell in row)), None)
            if header is None:
                raise InvalidInputError(f"{path} is empty: expected a header line naming the columns {wanted}")
            names = [cell.strip().lower() for cell in header]
            if not set(columns) <= set(names):
                raise InvalidInputError(f"{path} line {reader.line_num}: the header must name the columns {wanted}, "
                                        f"got {','.join(header)!r}")
            index = [names.index(name) for name in columns]
            for row in reader:
                if not any(cell.strip() for cell in row):
                    continue
                if len(row) != len(names):
                    raise InvalidInputError(f"{path} line {reader.line_num}: expected {len(names)} fields "
                                            f"({','.join(names)}), got {len(row)}")
                rows.append(tuple(number(row[i], path, reader.line_num, name)
                                  for i, name in zip(index, columns, strict=True)))
    except csv.Error as exc:
        raise InvalidInputError(f"{path}: malformed CSV: {exc}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"cannot read {path}: {exc}") from exc
    if not rows:
        raise InvalidInputError(f"{path} has a header but no {rows_name}")
    return np.array(rows, dtype=np.float64).reshape(len(rows), len(columns))


def number(cell: str, path: Path, line: int, column: str) -> float:
    """The finite number in one CSV field.

    Raises:
        InvalidInputError: Naming the file, line and column when the field is not a finite number.
    """
    try:
        if "_" in cell:  # float() reads "1_0" as 10
            raise ValueError(cell)
        value = float(cell)
    except ValueError:
        raise InvalidInputError(f"{path} line {line}, column {column}: {cell.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise InvalidInputError(f"{path} line {line}, column {column}: {cell.strip()!r} is not a finite number")
    return value


def number_lines(values: np.ndarray) -> list[str]:
    """Each row of the 2-D float array ``values`` as comma-separated numbers, shortest round-trip text.

    ``float(text) == value`` holds for every number (``-0.0`` included); non-finite values read ``nan``,
    ``inf`` and ``-inf`` as Python writes them.
    """
    rows, width = values.shape
    if rows == 0:
        return []
    if width == 0:
        return [""] * rows
    values = np.ascontiguousarray(values, dtype=np.float64)
    text = orjson.dumps(values, option=orjson.OPT_SERIALIZE_NUMPY)  # b"[[a,b],[c,d]]" (non-finite: null)
    lines = text[2:-2].replace(b"],[", b"\n").decode("ascii").split("\n")
    for row in np.flatnonzero(~np.isfinite(values).all(axis=1)).tolist():
        lines[row] = ",".join(map(repr, values[row].tolist()))
    return lines


def csv_field(text: str) -> str:
    """``text`` as one CSV field: quoted (quotes doubled) when it holds a comma, a quote or a line break."""
    if "," in text or '"' in text or "\n" in text or "\r" in text:
        return '"' + text.replace('"', '""') + '"'
    return text
