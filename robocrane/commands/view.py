"""CLI command of the viewer: ``robocrane view``, the crane or a lift in 3D in a browser.

meshcat is the optional extra ``robocrane[view]`` (and a lift needs ``robocrane[env]``): both are imported
inside the command, and a missing install gives one line saying what to install.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from robocrane.commands._common import crane_option, numbers_callback, q_from_theta_d, radians_option
from robocrane.errors import InvalidInputError

#: Exit code after Ctrl-C (128 + SIGINT), as shells report it.
EXIT_INTERRUPTED = 130


def register(group: click.Group) -> None:
    """Add this module's command to the ``robocrane`` group."""
    group.add_command(view_command)


@click.command("view")
@crane_option
@click.option("--theta", nargs=3, default=None, metavar="T1 T2 T3", callback=numbers_callback,
              help="One configuration: slew, luff and fold [deg, or rad with --radians]. Default: the home pose.")
@click.option("--d", "d", nargs=4, default=None, metavar="D4 D5 D6 D7", callback=numbers_callback,
              help="Telescope extensions d4 d5 d6 d7 [m] (with --theta). Default: retracted.")
@radians_option
@click.option("--case", type=click.IntRange(1, 4), default=None, help="A lift of this case study (1-4).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Picks the lift's scenario (as robocrane lift --seed).")
@click.option("--policy", default="scripted", show_default=True, metavar="scripted|shipped|FILE",
              help="Who drives the lift: the scripted planner, the case's shipped PPO policy, or a policy file.")
@click.option("--trajectory", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Animate this joint trajectory (CSV: t,q1..q7[,qd1..qd7]; s, rad, m) instead of a policy.")
@click.option("--html", "html", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write one self-contained HTML file (opens without a server) instead of serving.")
@click.option("--port", type=click.IntRange(0, 65535), default=0, show_default=True,
              help="Port on 127.0.0.1 to serve on without --html (0: a free port).")
def view_command(crane: Any, theta: tuple[float, ...] | None, d: tuple[float, ...] | None, radians: bool,
                 case: int | None, seed: int, policy: str, trajectory: Path | None, html: Path | None,
                 port: int) -> None:
    """Show the crane, or a lift on its site, in 3D in a browser (meshcat).

    With --theta (or nothing): one configuration of the crane with its rope and hook. With --case: the
    site, the containers, the target and the crane animated through one lift (the environment's steps
    under --policy, or --trajectory's joint path). --html writes one HTML file that opens in any browser
    without a server; without --html the page is served on 127.0.0.1 until Ctrl-C.

    \b
    Example:   robocrane view --case 2 --seed 3 --html lift.html
               robocrane view --theta 30 -40 80 --d 5 1 1 0
    In Python: robocrane.viewer.write_html(robocrane.viewer.show_lift(2, 3), "lift.html")
    """
    try:
        vis, what = _draw(crane, theta, d, radians, case, seed, policy, trajectory)
        _output(vis, what, html, port)
    except KeyboardInterrupt:
        click.echo("robocrane view: stopped (Ctrl-C)", err=True)
        raise click.exceptions.Exit(EXIT_INTERRUPTED) from None


def _draw(crane: Any, theta: tuple[float, ...] | None, d: tuple[float, ...] | None, radians: bool,
          case: int | None, seed: int, policy: str, trajectory: Path | None) -> tuple[Any, str]:
    from robocrane.viewer import draw_lift, record_lift, show

    if case is None:
        if trajectory is not None:
            raise InvalidInputError("--trajectory animates a lift: give --case too (its site and scenario)")
        if d is not None and theta is None:
            raise InvalidInputError("--d goes with --theta: give the three angles too")
        q = list(crane.home) if theta is None else q_from_theta_d(crane, theta, d, radians)
        return show(crane, q), f"crane {crane.name}"
    if theta is not None or d is not None:
        raise InvalidInputError("give --theta/--d for one configuration or --case for a lift, not both")
    record = record_lift(case, seed, policy, trajectory, crane=crane)
    ending = "" if record.outcome == "trajectory" else f", {record.outcome}"
    return draw_lift(record), f"case {case}, seed {seed}, {record.source}: {record.steps} steps{ending}"


def _output(vis: Any, what: str, html: Path | None, port: int) -> None:
    from robocrane.viewer import write_html
    from robocrane.viewer.serve import serve

    if html is not None:
        written = write_html(vis, html)
        click.echo(f"Wrote {written} ({what})")
        return
    server = serve(vis, port)
    try:
        click.echo(f"serving the view ({what}) at {server.url} (Ctrl-C stops)")
        server.serve_forever()
    finally:
        server.server_close()
