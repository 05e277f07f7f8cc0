"""The ``robocrane`` command line: a thin click + rich layer over the library.

The group lives here; the commands live in :mod:`robocrane.commands` (one module per layer), and are
the only place besides this one that imports click or rich. Every error is caught once, here, and
printed as one line with the exit code of docs/conventions.md: invalid input, malformed files and
unwritable outputs (a full disk, ``> /dev/full``) exit 2, any other robocrane error exits 1, Ctrl-C
exits 130, and a closed pipe (``| head``) ends quietly with 141, as a Unix tool killed by SIGPIPE.
Usage errors of a subcommand (a missing value, a bad number) are printed as one line too.
"""

from __future__ import annotations

import errno
import importlib
import os
import sys
from typing import Any

import click

from robocrane import __version__
from robocrane.errors import InvalidInputError, ModelFileError, RobocraneError

#: Exit codes shared by every command (the table in docs/conventions.md).
EXIT_FAILURE = 1  # the request was valid but could not be met (unreachable target, failed check)
EXIT_USAGE = 2  # invalid input: counts, NaN, out-of-limit joints, malformed files, unwritable output
EXIT_INTERRUPTED = 130  # Ctrl-C: 128 + SIGINT, as the shell reports a command killed by it
EXIT_CLOSED_PIPE = 141  # stdout closed by its reader: 128 + SIGPIPE, as the shell reports for Unix tools


#: The modules of :mod:`robocrane.commands` and the commands each registers. A module is imported when one of its
#: commands runs (or the help lists them all): ``robocrane ik`` does not import the RL, planning or motion
#: commands and what they import (tests/test_cli.py checks this table against the modules).
COMMAND_MODULES: dict[str, tuple[str, ...]] = {
    "kinematics": ("fk", "info", "urdf"),
    "ik": ("ik", "workspace"),
    "localization": ("pick", "plot"),
    "motion": ("trajectory", "plot-trajectory"),
    "env": ("env",),
    "rl": ("train", "evaluate", "lift", "plot-training"),
    "planning": ("benchmark",),
    "sweep": ("sweep",),
    "view": ("view",),
    "vision": ("render-dataset", "detect"),
}
MODULE_OF = {command: module for module, commands in COMMAND_MODULES.items() for command in commands}


class RobocraneGroup(click.Group):
    """A click group that turns robocrane errors into one clean line and an exit code.

    Its commands are registered by their modules on first use (:data:`COMMAND_MODULES`).
    """

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(MODULE_OF)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in self.commands and cmd_name in MODULE_OF:
            importlib.import_module(f"robocrane.commands.{MODULE_OF[cmd_name]}").register(self)
        return super().get_command(ctx, cmd_name)

    def invoke(self, ctx: click.Context) -> Any:
        try:
            result = super().invoke(ctx)
            sys.stdout.flush()  # a failing stdout (a full disk) fails here, not silently at exit
            return result
        except KeyboardInterrupt as exc:
            _silence_stdout()
            detail = f": {exc}" if str(exc) else ""
            click.echo(f"Interrupted{detail}", err=True)
            ctx.exit(EXIT_INTERRUPTED)
        except OSError as exc:
            # Files robocrane writes fail as ModelFileError; a bare OSError is the output stream itself.
            _silence_stdout()
            if exc.errno == errno.EPIPE:
                ctx.exit(EXIT_CLOSED_PIPE)
            where = "stdout" if exc.filename is None else str(exc.filename)
            click.echo(f"Error: cannot write {where}: {exc.strerror or exc}", err=True)
            ctx.exit(EXIT_USAGE)
        except click.exceptions.NoArgsIsHelpError:
            raise  # prints the help text, as click does
        except click.UsageError as exc:
            # A bad option or argument of a subcommand: one line (click would add the usage block).
            if exc.ctx is not None:
                where = exc.ctx.command_path
            else:  # click's parser raises some errors without a context: name the subcommand ourselves
                where = " ".join(filter(None, (ctx.command_path, ctx.invoked_subcommand)))
            click.echo(f"Error: {exc.format_message()} (see '{where} --help')", err=True)
            ctx.exit(exc.exit_code)
        except (InvalidInputError, ModelFileError) as exc:
            click.echo(f"Error: {exc}", err=True)
            ctx.exit(EXIT_USAGE)
        except RobocraneError as exc:
            click.echo(f"Error: {exc}", err=True)
            ctx.exit(EXIT_FAILURE)


def _silence_stdout() -> None:
    """Point stdout at the null device: the output still buffered cannot fail again when Python exits."""
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    try:
        fd = sys.stdout.fileno()
    except (OSError, ValueError):  # not a real file (click's test runner): nothing is flushed at exit
        return
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, fd)
    os.close(null)


@click.group(cls=RobocraneGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="robocrane")
def cli() -> None:
    """Kinematics, IK, localization and lifting-path planning for robotized cranes."""


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``robocrane`` console script."""
    cli.main(args=argv if argv is not None else sys.argv[1:], prog_name="robocrane")


if __name__ == "__main__":  # pragma: no cover
    main()
