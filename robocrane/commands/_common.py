"""Helpers shared by the command modules: option decorators, number parsing and output.

Every command module may import this one (and nothing here imports a command module):

- :func:`crane_option` adds ``--crane FILE`` and hands the command a loaded :class:`~robocrane.Crane`.
- :func:`json_option` adds ``--json``; :func:`radians_option` adds ``--radians``.
- :func:`numbers_callback` turns the strings of an ``nargs`` option or argument into finite floats,
  with one clear message for text, NaN, infinity or a missing value.
- :func:`print_json`, :func:`stdout_console`, :func:`stderr_console`, :func:`simple_table`,
  :func:`print_table` and the ``fmt_*`` functions render results.

Errors raised from these helpers are :class:`click.BadParameter` (a usage error) or robocrane errors;
the group in :mod:`robocrane.cli` prints either as one line and exits 2.
"""

from __future__ import annotations

import errno
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import click
import numpy as np
from rich import box
from rich.console import Console
from rich.table import Table

from robocrane.kinematics.crane import Crane, copma510

F = TypeVar("F", bound=Callable[..., Any])

#: Exit code of a valid request that could not be met (as ``robocrane.cli.EXIT_FAILURE``).
EXIT_FAILURE = 1
#: Numbers at least this large [any unit] are printed in exponent form.
LARGE = 1e9


# -- option decorators -----------------------------------------------------------------------
def _load_crane(ctx: click.Context, param: click.Parameter, value: Path | None) -> Crane:
    return copma510() if value is None else Crane.from_file(value)


def crane_option(func: F) -> F:
    """Add ``--crane FILE``: the command receives ``crane`` (a :class:`Crane`, COPMA 510 by default)."""
    return click.option(
        "--crane", "crane", type=click.Path(dir_okay=False, path_type=Path), default=None,
        callback=_load_crane, metavar="FILE",
        help="Crane description (TOML, laid out like the built-in copma510.toml). Default: the COPMA 510.",
    )(func)


def json_option(func: F) -> F:
    """Add ``--json``: the command receives ``as_json`` (bool)."""
    return click.option("--json", "as_json", is_flag=True, help="Print JSON (SI units) instead of a table.")(func)


def radians_option(func: F) -> F:
    """Add ``--radians``: the command receives ``radians`` (bool); angles are in degrees otherwise."""
    return click.option("--radians", is_flag=True, help="Angles are given in radians (default: degrees).")(func)


def joint_options(func: F) -> F:
    """Add ``--theta T1 T2 T3`` (required) and ``--d D4 D5 D6 D7`` (default: retracted) for one configuration."""
    func = click.option("--d", "d", nargs=4, default=None, metavar="D4 D5 D6 D7", callback=numbers_callback,
                        help="Telescope extensions d4 d5 d6 d7 [m]. Default: retracted (the lower limits).")(func)
    return click.option("--theta", nargs=3, required=True, metavar="T1 T2 T3", callback=numbers_callback,
                        help="Slew, luff and fold angles theta1 theta2 theta3 [deg, or rad with --radians].")(func)


def q_si(crane: Crane, values: Sequence[float], radians: bool) -> list[float]:
    """Joint values as typed (degrees unless ``radians``, metres) -> SI, using the crane's joint kinds."""
    return [v if radians or kind == "prismatic" else math.radians(v)
            for v, kind in zip(values, crane.joint_kinds, strict=True)]


def q_from_theta_d(crane: Crane, theta: Sequence[float], d: Sequence[float] | None, radians: bool) -> list[float]:
    """The configuration of ``--theta`` and ``--d`` in SI; a missing ``--d`` means the retracted telescope."""
    extensions = list(d) if d is not None else crane.limits.lower[3:].tolist()
    return q_si(crane, [*theta, *extensions], radians)


# -- parsing ---------------------------------------------------------------------------------
def parse_number(text: str, what: str) -> float:
    """``text`` as a finite float.

    Args:
        text: The token as typed.
        what: What the number is, for the message ("value 2 of --theta").

    Raises:
        click.BadParameter: On text, NaN or infinity, or an option where a number belongs.
    """
    try:
        if "_" in text:  # float() reads "1_0" as 10, a typo more likely than a digit separator
            raise ValueError(text)
        value = float(text)
    except ValueError:
        if text.startswith("-") and len(text) > 1:
            raise click.BadParameter(f"{what} is missing: found the option {text!r} where a number belongs") from None
        raise click.BadParameter(f"{what} must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise click.BadParameter(f"{what} must be a finite number, got {text!r}")
    return value


def parse_numbers(texts: Sequence[str], what: str, count: int | None = None) -> tuple[float, ...]:
    """Finite floats from tokens, checking their count when ``count`` is given.

    Raises:
        click.BadParameter: Naming the offending value and its position (1-based).
    """
    if count is not None and len(texts) != count:
        got = " ".join(texts) if texts else "nothing"
        raise click.BadParameter(f"expected {count} numbers ({what}), got {len(texts)}: {got}")
    return tuple(parse_number(t, f"value {i} of {what}") for i, t in enumerate(texts, start=1))


def numbers_callback(ctx: click.Context, param: click.Parameter, value: Any) -> tuple[float, ...] | None:
    """Click callback for an ``nargs`` option or argument of ``type=str``: the values as finite floats."""
    if value is None:
        return None
    name = param.opts[0] if isinstance(param, click.Option) else (param.metavar or str(param.name))
    return parse_numbers(tuple(value), name)


# -- output ----------------------------------------------------------------------------------
class _PipeConsole(Console):
    """A rich console that lets a closed pipe reach the group in robocrane.cli (rich would exit 1 itself)."""

    def on_broken_pipe(self) -> None:
        raise BrokenPipeError(errno.EPIPE, "Broken pipe")


def stdout_console() -> Console:
    """A rich console on the current stdout (created per call, so click's test runner captures it)."""
    return _PipeConsole(highlight=False, markup=False, soft_wrap=False)


def stderr_console() -> Console:
    """A rich console on the current stderr (progress bars, notes that must not mix with the output)."""
    return _PipeConsole(stderr=True, highlight=False, markup=False)


def simple_table(*columns: str, left: int = 1, show_header: bool = True) -> Table:
    """A rich table with the light ``SIMPLE`` box: the first ``left`` columns left-aligned, the rest right.

    Cells and column names are printed literally: the consoles of this module have rich markup off,
    so a unit such as "[m]" is not read as a markup tag.
    """
    table = Table(box=box.SIMPLE, show_header=show_header)
    for i, name in enumerate(columns):
        table.add_column(name, justify="left" if i < left else "right")
    return table


def print_table(table: Table, title: str = "") -> None:
    """Print an optional title line (literally, unwrapped) and ``table`` on stdout."""
    console = stdout_console()
    if title:
        console.print(title, soft_wrap=True)
    console.print(table)


def to_jsonable(value: Any) -> Any:
    """``value`` with numpy arrays and scalars turned into lists, floats, ints and bools."""
    if isinstance(value, np.ndarray):
        return (value + 0.0).tolist() if value.dtype.kind == "f" else value.tolist()  # + 0.0: no "-0.0"
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def print_json(value: Any) -> None:
    """Print ``value`` as indented JSON on stdout (floats at full precision, so they round-trip)."""
    click.echo(json.dumps(to_jsonable(value), indent=2))


def fmt_float(value: float, digits: int = 6) -> str:
    """``value`` with ``digits`` decimals, never printing "-0.000000"; from 1e9 on in exponent form (1.000000e+308).

    A fixed-point 1e308 would print 309 digits (``fk --no-limits --d 1e308 ...``, issue 14).
    """
    text = f"{value:.{digits}e}" if abs(value) >= LARGE else f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def fmt_short(value: float) -> str:
    """``value`` with up to 6 significant digits ("%g"), never printing "-0"."""
    text = f"{value:.6g}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def fmt_joint(value: float, kind: str, digits: int = 6) -> tuple[str, str]:
    """A joint value for tables: (number, unit), degrees for revolute joints and metres for prismatic ones."""
    if kind == "prismatic":
        return fmt_float(value, digits), "m"
    return fmt_float(math.degrees(value), digits), "deg"


def fmt_point(point: Sequence[float] | np.ndarray, digits: int = 6) -> str:
    """A point as "(x, y, z)" with ``digits`` decimals."""
    return "(" + ", ".join(fmt_float(float(v), digits) for v in point) + ")"
