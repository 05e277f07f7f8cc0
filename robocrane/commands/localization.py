"""CLI commands of the localization layer: ``pick`` (Action Strategy 1) and ``plot`` (crane pictures).

Each command parses its arguments, makes one library call and renders the answer; the geometry lives
in :mod:`robocrane.localization` and the drawing in :mod:`robocrane.plotting`.
"""

from __future__ import annotations

from pathlib import Path

import click

from robocrane.commands._common import (
    EXIT_FAILURE,
    crane_option,
    fmt_float,
    fmt_joint,
    fmt_point,
    joint_options,
    json_option,
    numbers_callback,
    parse_number,
    print_json,
    print_table,
    q_from_theta_d,
    q_si,
    radians_option,
    simple_table,
)
from robocrane.commands.compiling import compile_notice, interpret_kernels
from robocrane.kinematics.backends import BACKENDS
from robocrane.kinematics.crane import Crane
from robocrane.localization import PickPlan, Site, plan_pick


def register(group: click.Group) -> None:
    """Add this module's commands to the ``robocrane`` group."""
    for command in (pick, plot):
        group.add_command(command)



def _number_callback(ctx: click.Context, param: click.Parameter, value: str | None) -> float | None:
    """Click callback for a one-number option of ``type=str``: a finite float, one clear message otherwise."""
    if value is None:
        return None
    return parse_number(value, param.opts[0] if isinstance(param, click.Option) else str(param.name))


# -- pick --------------------------------------------------------------------------------------
@click.command("pick")
@click.option("--site", "site_path", required=True, type=click.Path(dir_okay=False, path_type=Path), metavar="FILE",
              help="Site file (TOML) with the setup positions, pick-up zones and cameras.")
@click.option("--setup", "setup_id", required=True, type=int, metavar="N", help="Setup position the crane stands at.")
@click.option("--bbox", nargs=4, default=None, metavar="X1 Y1 X2 Y2", callback=numbers_callback,
              help="Detection box in that setup's camera image, top-left and bottom-right corners [px].")
@click.option("--z", "z", default=None, type=str, metavar="Z", callback=_number_callback,
              help="With --bbox: lidar height of the box centre's point, e.g. the container top [m, site frame].")
@click.option("--image", "image", type=click.Path(dir_okay=False, path_type=Path), default=None, metavar="FILE",
              help="Instead of --bbox and --z: the setup camera's picture; the detector finds the containers and "
                   "the nearest to the crane is picked (needs robocrane[vision]).")
@click.option("--weights", type=click.Path(dir_okay=False, path_type=Path), default=None, metavar="FILE",
              help="With --image: detector weights (default: the shipped ones).")
@click.option("--clearance", default="2.0", show_default=True, type=str, metavar="M",
              callback=_number_callback,
              help="Height of the hook's approach point above that point (with --image: above the container's "
                   "top) [m].")
@click.option("--from", "q_from", nargs=7, default=None, metavar="T1 T2 T3 D4 D5 D6 D7", callback=numbers_callback,
              help="Current configuration: the command stays close to it [deg, m]. Default: home.")
@radians_option
@click.option("--method", type=click.Choice(list(BACKENDS)), default="closed-form", show_default=True,
              help="IK backend.")
@json_option
def pick(site_path: Path, setup_id: int, bbox: tuple[float, ...] | None, z: float | None, image: Path | None,
         weights: Path | None, clearance: float, q_from: tuple[float, ...] | None, radians: bool, method: str,
         as_json: bool) -> None:
    """Detection box (or camera picture) to joint command: localize the container, approach it from above, solve
    the IK.

    With --bbox: the box centre's pixel ray meets the plane at the lidar height Z (equation 7), the
    hook's approach point is CLEARANCE above it, and the IK puts the boom tip there from the setup's
    base pose. With --image: the detector finds the containers, each is placed on the zone's ground
    from its box, the one nearest to the crane's slew axis is picked (the command says which and why)
    and the hook approaches CLEARANCE above its top. Exit 0 with the joint command, 1 when the point is
    out of reach from that setup (the setups that can reach it are named) or no container is found,
    2 on bad input. --json prints SI units ([rad], [m]).

    \b
    Example:   robocrane pick --site examples/site.toml --setup 3 --bbox 600 300 700 420 --z 2.6
               robocrane pick --site examples/vision_site.toml --setup 3 --image view.png
    In Python: robocrane.localization.plan_pick(Site.from_file(path), 3, bbox, z=2.6, q0=q)
               robocrane.vision.pick_from_image(Site.from_file(path), 3, image)
    """
    if image is None and (bbox is None or z is None):
        raise click.UsageError("give --bbox and --z, or --image")
    if image is not None and (bbox is not None or z is not None):
        raise click.UsageError("--image finds the box and the height itself: give either --image or --bbox and --z")
    interpret_kernels()  # one solve: numba's start would cost more than it (robocrane.commands.compiling)
    site = Site.from_file(site_path)
    q0 = None if q_from is None else q_si(site.crane, q_from, radians)
    extra: dict[str, object] = {}
    if image is not None:
        from robocrane.vision.detector import load_detector, read_image
        from robocrane.vision.pick import pick_from_image

        picture = read_image(image)
        detector = load_detector(weights)
        with compile_notice():
            found = pick_from_image(site, setup_id, picture, detector, clearance=clearance, q0=q0, method=method)
        plan = found.plan
        extra = {"detections": [{"bbox": d.bbox, "score": d.score, "center_px": d.center_px,
                                 "center_site": loc.center, "yaw": loc.yaw,
                                 "radial": float(r)} for d, loc, r in zip(found.detections, found.located,
                                                                         found.radial, strict=True)],
                 "chosen": found.chosen, "why": found.why,
                 "dropped": [{"bbox": d.bbox, "score": d.score, "center_px": d.center_px} for d in found.dropped]}
    else:
        assert bbox is not None and z is not None  # checked above
        with compile_notice():
            plan = plan_pick(site, setup_id, bbox, z, clearance=clearance, q0=q0, method=method)
    if as_json:
        print_json({"success": plan.success, "setup": plan.setup_id, "bbox": plan.bbox, "pixel": plan.pixel,
                    "point_site": plan.point_site, "approach_site": plan.approach_site,
                    "target_crane": plan.target_crane, "joint_names": list(site.crane.joint_names), "q": plan.q,
                    "tip_site": plan.tip_site, "position_error": plan.ik.position_error, "method": plan.ik.method,
                    "in_zone": plan.in_zone, "reason": plan.reason, "reachable_setups": list(plan.reachable_setups),
                    "nearest_crane": plan.nearest_crane, "nearest_site": plan.nearest_site, **extra})
    else:
        if extra:
            click.echo(f"{found.why}.")
        _print_plan(site.crane, plan)
    if not plan.in_zone:
        click.echo(f"Note: the localized point lies outside the pick-up zone of setup {plan.setup_id}.", err=True)
    if not plan.success:
        click.echo(f"Error: {plan.reason}", err=True)
        raise click.exceptions.Exit(EXIT_FAILURE)


def _print_plan(crane: Crane, plan: PickPlan) -> None:
    summary = simple_table("", "", show_header=False)
    summary.add_row("box centre [px]", "(" + ", ".join(fmt_float(float(v), 2) for v in plan.pixel) + ")")
    summary.add_row("container point, site [m]", fmt_point(plan.point_site, 3))
    summary.add_row("approach point, site [m]", fmt_point(plan.approach_site, 3))
    summary.add_row("boom-tip target, crane [m]", fmt_point(plan.target_crane, 3))
    if plan.nearest_site is not None and plan.nearest_crane is not None:
        summary.add_row("nearest reachable, site [m]", fmt_point(plan.nearest_site, 3))
        summary.add_row("nearest reachable, crane [m]", fmt_point(plan.nearest_crane, 3))
    summary.add_row("method", plan.ik.method)
    summary.add_row("position error [m]", f"{plan.ik.position_error:.3g}")
    print_table(summary, f"Pick from setup {plan.setup_id}")
    title = "Joint command" if plan.success else "Joints (best configuration found, not a command)"
    joints = simple_table("joint", "value", "unit")
    for name, kind, value in zip(crane.joint_names, crane.joint_kinds, plan.q.tolist(), strict=True):
        joints.add_row(name, *fmt_joint(value, kind))
    print_table(joints, title)


# -- plot --------------------------------------------------------------------------------------
@click.command("plot")
@joint_options
@radians_option
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False, path_type=Path), metavar="FILE",
              help="Image file to write (.png, .svg or .pdf).")
@crane_option
def plot(theta: tuple[float, ...], d: tuple[float, ...] | None, radians: bool, output: Path, crane: Crane) -> None:
    """Draw the crane in side and top view (booms, joints, boom tip, reach envelope) to an image file.

    \b
    Example:   robocrane plot --theta 30 -45 60 --d 4 1 1 0 -o crane.png
    In Python: robocrane.plotting.plot_crane(crane, q, "crane.png")
    """
    q = q_from_theta_d(crane, theta, d, radians)
    crane.check_limits(q)
    from robocrane.plotting import plot_crane

    path = plot_crane(crane, q, output)
    click.echo(f"Wrote {path}")
