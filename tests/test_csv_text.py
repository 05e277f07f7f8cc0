"""robocrane.commands.csv_text: the number table reader and the shortest round-trip row writer."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest

from robocrane.commands.csv_text import csv_field, number_lines, read_columns
from robocrane.errors import InvalidInputError


def test_number_lines_read_back_to_the_same_floats() -> None:
    rng = np.random.default_rng(3)
    values = np.concatenate([rng.normal(size=(500, 4)) * 10.0 ** rng.integers(-20, 20, size=(500, 4)),
                             [[0.0, -0.0, 5e-324, 1.7976931348623157e308]]])
    lines = number_lines(values)
    assert len(lines) == len(values)
    back = np.array([[float(cell) for cell in line.split(",")] for line in lines])
    assert np.array_equal(back, values)
    assert np.array_equal(np.signbit(back), np.signbit(values))  # -0.0 stays negative


def test_number_lines_are_no_longer_than_repr() -> None:
    values = np.array([[0.1, 5.8, 2.2887833992611187e-16, -0.7853981633974483, 1.0]])
    texts = number_lines(values)[0].split(",")
    assert all(len(text) <= len(repr(v)) for text, v in zip(texts, values[0].tolist(), strict=True))
    assert texts[0] == "0.1" and texts[1] == "5.8" and texts[4] == "1.0"


def test_number_lines_write_non_finite_values_as_python_does() -> None:
    values = np.array([[1.5, math.nan], [math.inf, -math.inf], [2.0, 3.0]])
    assert number_lines(values) == ["1.5,nan", "inf,-inf", "2.0,3.0"]


def test_number_lines_of_empty_shapes() -> None:
    assert number_lines(np.empty((0, 3))) == []
    assert number_lines(np.empty((2, 0))) == ["", ""]
    assert number_lines(np.array([[7.0]])) == ["7.0"]


def test_csv_field_quotes_only_what_csv_needs() -> None:
    fields = ["plain", "a, b", 'say "x"', "two\nlines", ""]
    line = ",".join(csv_field(text) for text in fields)
    assert next(csv.reader(io.StringIO(line, newline=""))) == fields
    assert csv_field("plain") == "plain"


@pytest.mark.parametrize("text", ["q1,t\n1,2\n3,4\n", '"q1","t"\n1,2\n3,4\n', "\n\nT, Q1\r\n2,1\r\n\r\n4,3\r\n"])
def test_read_columns_takes_the_named_columns_in_the_asked_order(tmp_path: Path, text: str) -> None:
    path = tmp_path / "table.csv"
    path.write_text(text, newline="")
    assert read_columns(path, ("t", "q1")).tolist() == [[2.0, 1.0], [4.0, 3.0]]


def test_read_columns_names_the_missing_rows(tmp_path: Path) -> None:
    path = tmp_path / "table.csv"
    path.write_text("t,q1\n")
    with pytest.raises(InvalidInputError, match="has a header but no waypoints"):
        read_columns(path, ("t", "q1"), rows="waypoints")
