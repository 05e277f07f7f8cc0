"""IK benchmark (issue 3): robocrane's four backends beside Klampt and roboticstoolbox-python, in one run.

Every solver gets the same targets: the boom-tip positions of ``--targets`` configurations drawn
uniformly within the joint limits (seeded), each solved from the home configuration. A solve counts as
a success when the closed-form FK of its answer is less than 1e-6 m from the target AND every joint is
within its limits (to 1e-9, the dispatcher's rounding tolerance); what a solver reports about itself is
not used. Times are wall-clock per solve (``time.perf_counter``), after one warm-up solve; the solves
of a pass run back to back and are checked after the pass; each statistic is the median over
``--repeat`` passes. The peers are optional: a missing one prints a "not installed" row.

    python benchmarks/bench_ik.py                 # 1,000 targets, 3 passes, markdown table
    python benchmarks/bench_ik.py --targets 200 --repeat 1

Peers, configured as the paper's and their documentation's usage:
- Klampt (``klampt``): the crane URDF loaded into a ``WorldModel``; a position objective on ``boom_tip``;
  the local ``IKSolver`` (100 iterations, tolerance 1e-7) and ``ik.solve_global`` with 100 random restarts
  (its random seed fixed by ``set_random_seed``).
- roboticstoolbox-python: the same URDF; ``ETS.ik_LM`` (Chan's damped LM, C++), position mask, joint
  limits on, ``tol = 1e-13`` on its error energy ``E = e^T e / 2`` (so ``|e| < 4.5e-7 m``), 30 iterations
  per search, with 1 search (no restarts) and with its default 100 searches.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import math
import os
import platform
import statistics
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import robocrane
from robocrane.kinematics.ik import LIMIT_TOL

TOL_M = 1e-6
SolveFn = Callable[[np.ndarray], np.ndarray]


@dataclass
class Row:
    """One solver's line of the table."""

    name: str
    success: float | None = None      # fraction of targets
    median_us: float | None = None
    p95_us: float | None = None
    note: str = ""


def make_targets(crane: robocrane.Crane, n: int, seed: int) -> np.ndarray:
    """Boom-tip positions [m] of ``n`` uniform random in-limit configurations."""
    return crane.position(crane.random_configurations(n, np.random.default_rng(seed)))


def solved(crane: robocrane.Crane, q: np.ndarray, target: np.ndarray) -> bool:
    """The benchmark's success test: closed-form FK within 1e-6 m and every joint within its limits."""
    q = np.asarray(q, dtype=np.float64)
    if q.shape != (7,) or not np.all(np.isfinite(q)):
        return False
    return bool(np.linalg.norm(crane.position(q) - target) < TOL_M and crane.limits.contains(q, tol=LIMIT_TOL))


def measure(name: str, crane: robocrane.Crane, solve: SolveFn, targets: np.ndarray, repeat: int,
            note: str = "") -> Row:
    """Time ``solve`` on every target ``repeat`` times; success over all passes, medians of the pass statistics.

    The solves of a pass run back to back and their answers are checked after the pass: checking
    between solves (numpy calls) would evict the solver's code and data from the caches and time that.
    """
    solve(targets[0])  # warm-up: imports, caches, model loading
    medians, p95s, hits = [], [], 0
    clock = time.perf_counter
    for _ in range(repeat):
        times = np.empty(len(targets))
        answers = []
        for i, target in enumerate(targets):
            start = clock()
            q = solve(target)
            times[i] = clock() - start
            answers.append(q)
        hits += sum(solved(crane, q, target) for q, target in zip(answers, targets, strict=True))
        medians.append(float(np.median(times)) * 1e6)
        p95s.append(float(np.percentile(times, 95)) * 1e6)
    return Row(name, hits / (repeat * len(targets)), statistics.median(medians), statistics.median(p95s), note)


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Silence C-level writes to stdout (file descriptor 1) inside the block."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def robocrane_rows(crane: robocrane.Crane, targets: np.ndarray, repeat: int) -> list[Row]:
    """Each robocrane backend through ``Crane.ik`` (validation and the closed-form re-check included)."""
    rows = []
    for method in ("closed-form", "qp", "pinocchio", "placo"):
        try:
            rows.append(measure(f"robocrane {method}", crane, lambda p, m=method: crane.ik(p, method=m).q,
                                targets, repeat))
        except (ImportError, AttributeError, robocrane.RobocraneError) as exc:
            rows.append(Row(f"robocrane {method}", note=f"unavailable: {exc}"))
    try:  # where the closed form's time goes: the solver alone, without Crane.ik's validation, re-check and result
        from robocrane.kinematics import closed_form as cf

        def kernel(p: np.ndarray) -> np.ndarray:
            x, y, z = p.tolist()
            out = crane.home.copy()
            cf.solve_checked(crane.geometry, x, y, z, cf.NEAREST, 0.0, cf.ANY, cf.SEQUENTIAL, out)
            return out

        rows.append(measure("robocrane closed-form, solver core only", crane, kernel, targets, repeat,
                            "closed_form.solve_checked: no input validation, no IKResult"))
    except (ImportError, AttributeError, robocrane.RobocraneError) as exc:
        rows.append(Row("robocrane closed-form, solver core only", note=f"unavailable: {exc}"))
    for method in ("qp", "pinocchio", "placo"):
        try:
            rows.append(measure(f"robocrane {method}, no restarts", crane,
                                lambda p, m=method: crane.ik(p, method=m, restarts=0).q, targets, repeat,
                                "q0 and q0 facing the target only"))
        except (ImportError, AttributeError, robocrane.RobocraneError) as exc:
            rows.append(Row(f"robocrane {method}, no restarts", note=f"unavailable: {exc}"))
    return rows


def klampt_rows(crane: robocrane.Crane, urdf: Path, targets: np.ndarray,
                repeat: int) -> tuple[list[Row], SolveFn | None]:
    """Klampt's local IK and ``ik.solve_global`` on the crane URDF, and the ``solve_global`` function (None if absent).

    The function keeps the Klampt world alive (its robot lives only as long as the world does).
    """
    names = ("Klampt IKSolver (local)", "Klampt ik.solve_global (100 restarts)")
    try:
        from klampt import IKSolver, WorldModel
        from klampt.model import ik as kik
        from klampt.robotsim import set_random_seed
    except ImportError:
        return [Row(name, note="not installed (pip install klampt)") for name in names], None
    world = WorldModel()
    with quiet_stdout():  # Klampt's URDF parser prints progress lines
        loaded = world.loadElement(str(urdf))
    if loaded < 0:
        return [Row(name, note="could not load the URDF") for name in names], None
    robot = world.robot(0)
    tip = robot.link("boom_tip")
    # Klampt has one DOF per URDF link; joint i of the export moves link "link<i>".
    index = [robot.link(f"link{i}").getIndex() for i in range(1, crane.dof + 1)]
    if min(index) < 0:
        return [Row(name, note="unexpected link names in the URDF") for name in names], None
    home = [0.0] * robot.numLinks()
    for i, value in zip(index, crane.home, strict=True):
        home[i] = float(value)

    def config() -> np.ndarray:
        return np.array(robot.getConfig())[index]

    def local(target: np.ndarray) -> np.ndarray:
        robot.setConfig(home)
        solver = IKSolver(robot)
        solver.add(kik.objective(tip, local=[0.0, 0.0, 0.0], world=target.tolist()))
        solver.setMaxIters(100)
        solver.setTolerance(1e-7)
        solver.solve()
        return config()

    def restarts(target: np.ndarray, _world: object = world) -> np.ndarray:
        robot.setConfig(home)
        kik.solve_global(kik.objective(tip, local=[0.0, 0.0, 0.0], world=target.tolist()), iters=100, tol=1e-7,
                         numRestarts=100)
        return config()

    set_random_seed(0)
    return [measure(names[0], crane, local, targets, repeat),
            measure(names[1], crane, restarts, targets, repeat, "seed 0 via set_random_seed")], restarts


def head_to_head(crane: robocrane.Crane, targets: np.ndarray, ours: SolveFn, theirs: SolveFn,
                 rounds: int) -> tuple[list[float], list[float]]:
    """Pass medians [us] of ``ours`` and ``theirs``, their passes alternated ``rounds`` times.

    The table's rows time each solver's passes back to back, minutes apart from the other solvers',
    and the shared cores drift by up to 50 % within minutes; alternating the passes puts both solvers
    in the same phases of the machine, so the ratio of their medians is the fairer comparison.
    """
    mine, peer = [], []
    for _ in range(rounds):
        mine.append(measure("ours", crane, ours, targets, 1).median_us or math.nan)
        peer.append(measure("theirs", crane, theirs, targets, 1).median_us or math.nan)
    return mine, peer


def interleaved(crane: robocrane.Crane, targets: np.ndarray, ours: SolveFn, theirs: SolveFn,
                rounds: int) -> tuple[list[float], list[float]]:
    """Per-call times [us] of ``ours`` and ``theirs`` interleaved call by call on the same targets (a planner's loop).

    Each target is solved by one, then the other, so both run between other work, as in a planner that calls
    the IK between its own steps (caches and branch predictors are not warmed by a pass of the same calls).
    """
    mine, peer = [], []
    clock = time.perf_counter
    for _ in range(rounds):
        for target in targets:
            start = clock()
            ours(target)
            middle = clock()
            theirs(target)
            end = clock()
            mine.append((middle - start) * 1e6)
            peer.append((end - middle) * 1e6)
    return mine, peer


def rtb_rows(crane: robocrane.Crane, urdf: Path, targets: np.ndarray, repeat: int) -> list[Row]:
    """roboticstoolbox-python's ``ik_LM`` on the crane URDF, without and with its restarts."""
    names = ("roboticstoolbox ik_LM (1 search)", "roboticstoolbox ik_LM (100 searches)")
    try:
        from roboticstoolbox.models.URDF.URDFRobot import URDFRobot
    except ImportError:
        return [Row(name, note="not installed (pip install roboticstoolbox-python)") for name in names]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ets = URDFRobot(str(urdf)).ets(end="boom_tip")
    mask = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    home = crane.home.copy()  # a writable array: the C++ binding rejects read-only ones

    def solver(searches: int) -> SolveFn:
        def solve(target: np.ndarray) -> np.ndarray:
            pose = np.eye(4)
            pose[:3, 3] = target
            return np.asarray(ets.ik_LM(pose, q0=home, ilimit=30, slimit=searches, tol=1e-13, mask=mask,
                                        joint_limits=True).q)
        return solve

    return [measure(names[0], crane, solver(1), targets, repeat),
            measure(names[1], crane, solver(100), targets, repeat, "random restarts (rtb's own generator)")]


def batch_rows(crane: robocrane.Crane, n: int, seed: int, repeat: int) -> list[Row]:
    """``Crane.ik_batch`` on ``n`` reachable targets, batched ``Crane.position`` on as many, and unreachable targets.

    Batched ``Crane.position``, ``ik_batch`` of ``n // 20`` unreachable targets (a failure carries its nearest
    configuration and its reason), the same with every reason read, and ``ik_batch`` of as many reachable
    targets are timed in alternation, ``repeat`` rounds, by the process's CPU time (steadier than the clock on
    shared cores; the unreachable and reachable batches are of one size, so memory affects both alike). Medians.
    """
    rng = np.random.default_rng(seed + 2)
    far = rng.normal(size=(max(n // 20, 1000), 3))
    far *= (25.0 + 10.0 * rng.random(len(far)))[:, None] / np.linalg.norm(far, axis=1)[:, None]  # 25-35 m out
    rows = [batch_row(crane, n, seed, repeat)]
    configs = crane.random_configurations(n, rng)
    near = crane.position(crane.random_configurations(len(far), rng))  # reachable: FK of in-limit configurations
    crane.position(configs[:10])
    tuple(crane.ik_batch(far[:2]).reasons)  # warm-up: the first call loads the compiled kernels
    fk_times, far_times, worded_times, near_times = [], [], [], []
    for _ in range(repeat):
        start = time.perf_counter()
        crane.position(configs)
        fk_times.append(time.perf_counter() - start)
        start = time.process_time()
        result = crane.ik_batch(far)
        far_times.append(time.process_time() - start)
        start = time.process_time()
        worded = crane.ik_batch(far)
        texts = tuple(worded.reasons)
        worded_times.append(time.process_time() - start)
        start = time.process_time()
        reached = crane.ik_batch(near)
        near_times.append(time.process_time() - start)
    assert not result.success.any() and all(texts) and reached.success.all()
    fk = statistics.median(fk_times) / n * 1e6
    rows.append(Row("robocrane Crane.position, batched", None, fk, None, f"{1.0 / fk:.2f} M configurations/s on {n:,}"))
    rows.append(Row("robocrane closed-form, batched, unreachable", 0.0, statistics.median(far_times) / len(far) * 1e6,
                    None, f"{len(far):,} targets 25-35 m from the origin (nearest configuration each), CPU time"))
    rows.append(Row("robocrane closed-form, batched, unreachable, reasons read", 0.0,
                    statistics.median(worded_times) / len(far) * 1e6, None,
                    "the same, and every reason sentence worded (they are worded when first read), CPU time"))
    rows.append(Row("robocrane closed-form, batched, as many reachable", 1.0,
                    statistics.median(near_times) / len(near) * 1e6, None,
                    f"{len(near):,} reachable targets, alternated with the unreachable ones, CPU time"))
    return rows


def batch_row(crane: robocrane.Crane, n: int, seed: int, repeat: int) -> Row:
    """Throughput of ``Crane.ik_batch(..., "closed-form")`` on ``n`` targets [targets/s in the note]."""
    targets = make_targets(crane, n, seed + 1)
    try:
        crane.ik_batch(targets[:100], method="closed-form")
    except (ImportError, AttributeError, robocrane.RobocraneError) as exc:
        return Row("robocrane closed-form, batched", note=f"unavailable: {exc}")
    times, hits = [], 0
    for _ in range(repeat):
        start = time.perf_counter()
        result = crane.ik_batch(targets, method="closed-form")
        times.append(time.perf_counter() - start)
        errors = np.linalg.norm(crane.position(result.q) - targets, axis=-1)
        hits += int(np.sum((errors < TOL_M) & crane.limits.contains(result.q, tol=LIMIT_TOL)))
    rate = n / statistics.median(times)
    return Row("robocrane closed-form, batched", hits / (repeat * n), statistics.median(times) / n * 1e6, None,
               f"{rate / 1e6:.2f} M targets/s on {n:,} targets")


def qp_solver_rows(crane: robocrane.Crane, targets: np.ndarray) -> list[Row]:
    """Time of one QP solve through qpsolvers, DAQP (used) vs proxsuite's proxqp, on the qp backend's QPs."""
    import qpsolvers

    from robocrane.kinematics.backends.qp import build_problem

    problems = [build_problem(crane, crane.home, target) for target in targets[:200]]
    rows = []
    for solver in ("daqp", "proxqp"):
        if solver not in qpsolvers.available_solvers:
            rows.append(Row(f"one qp-backend QP, {solver}", note="not installed"))
            continue
        qpsolvers.solve_problem(problems[0], solver=solver)
        times = []
        for problem in problems:
            start = time.perf_counter()
            qpsolvers.solve_problem(problem, solver=solver)
            times.append(time.perf_counter() - start)
        rows.append(Row(f"one qp-backend QP, {solver}", None, float(np.median(times)) * 1e6,
                        float(np.percentile(times, 95)) * 1e6, "qpsolvers.solve_problem, 7 variables, box bounds"))
    return rows


def version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def environment() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    packages = ("numpy", "pin", "placo", "qpsolvers", "daqp", "proxsuite", "klampt", "roboticstoolbox-python")
    return (f"{cpu}, {platform.system()} {platform.release()}, Python {platform.python_version()}, robocrane "
            f"{robocrane.__version__}; " + ", ".join(f"{p} {version(p)}" for p in packages))


def fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def table(rows: Sequence[Row]) -> str:
    lines = ["| solver | success | median [us] | p95 [us] | notes |", "|---|---:|---:|---:|---|"]
    for row in rows:
        success = "-" if row.success is None else f"{100.0 * row.success:.1f} %"
        lines.append(f"| {row.name} | {success} | {fmt(row.median_us, '.1f')} | {fmt(row.p95_us, '.1f')} | "
                     f"{row.note} |")
    return "\n".join(lines)


def verdicts(rows: Sequence[Row], duel: tuple[list[float], list[float]] | None = None,
             calls: tuple[list[float], list[float]] | None = None) -> list[str]:
    """The issues' targets, each with the measured figure and met / NOT met (head to head where run)."""
    by_name = {row.name: row for row in rows}

    def ok(flag: bool) -> str:
        return "met" if flag else "NOT met"

    out = []
    cf, klampt = by_name.get("robocrane closed-form"), by_name.get("Klampt ik.solve_global (100 restarts)")
    if cf and cf.success is not None:
        out.append(f"- closed-form 100 % success: {100 * cf.success:.1f} %, {ok(cf.success == 1.0)}")
        if duel is not None:
            mine, peer = statistics.median(duel[0]), statistics.median(duel[1])
            out.append(f"- Crane.ik median >= 8x faster than Klampt with restarts (passes alternated): "
                       f"{peer:.1f} us / {mine:.1f} us = {peer / mine:.2f}x, {ok(peer / mine >= 8.0)}")
        if calls is not None:
            mine, peer = statistics.median(calls[0]), statistics.median(calls[1])
            out.append(f"- Crane.ik median >= 5x faster than Klampt with restarts (interleaved call by call): "
                       f"{peer:.1f} us / {mine:.1f} us = {peer / mine:.2f}x, {ok(peer / mine >= 5.0)}")
        elif klampt and klampt.median_us and cf.median_us:
            ratio = klampt.median_us / cf.median_us
            out.append(f"- closed-form single-solve median >= 4x faster than Klampt with restarts: "
                       f"{klampt.median_us:.1f} us / {cf.median_us:.1f} us = {ratio:.2f}x, {ok(ratio >= 4.0)}")
    batch = by_name.get("robocrane closed-form, batched")
    if batch and batch.median_us:
        rate = 1e6 / batch.median_us
        out.append(f"- Crane.ik_batch >= 3M reachable targets/s: {rate / 1e6:.2f} M/s, {ok(rate >= 3e6)}")
        fk = by_name.get("robocrane Crane.position, batched")
        if fk and fk.median_us:
            out.append(f"- (its ratio to batched Crane.position in the same run: {fk.median_us / batch.median_us:.3f})")
        far = by_name.get("robocrane closed-form, batched, unreachable")
        near = by_name.get("robocrane closed-form, batched, as many reachable")
        if far and far.median_us and near and near.median_us:
            ratio = far.median_us / near.median_us
            out.append(f"- an unreachable target costs <= 3x a reachable one (CPU time, as many of each, "
                       f"alternated): {far.median_us:.2f} us / {near.median_us:.2f} us = {ratio:.2f}x, "
                       f"{ok(ratio <= 3.0)}")
            worded = by_name.get("robocrane closed-form, batched, unreachable, reasons read")
            if worded and worded.median_us:
                share = worded.median_us / near.median_us
                out.append(f"- (with its reason read: {worded.median_us:.2f} us = {share:.1f}x)")
    for method in ("qp", "pinocchio", "placo"):
        row = by_name.get(f"robocrane {method}")
        if row and row.success is not None:
            out.append(f"- {method} >= 99.5 % success: {100 * row.success:.1f} %, {ok(row.success >= 0.995)}")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=1000, help="number of targets (default 1000)")
    parser.add_argument("--seed", type=int, default=2026, help="seed of the target sample (default 2026)")
    parser.add_argument("--repeat", type=int, default=3, help="passes per solver; medians reported (default 3)")
    parser.add_argument("--batch", type=int, default=1_000_000, help="targets for the batched closed form")
    parser.add_argument("--rounds", type=int, default=5,
                        help="alternated passes of Crane.ik and Klampt's solve_global for the 8x verdict (0: off)")
    args = parser.parse_args(argv)
    if args.targets < 1 or args.repeat < 1 or args.batch < 100:
        parser.error("--targets and --repeat must be positive, --batch at least 100")
    crane = robocrane.copma510()
    targets = make_targets(crane, args.targets, args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        urdf = crane.to_urdf(Path(tmp) / "copma510.urdf")
        rows = robocrane_rows(crane, targets, args.repeat)
        rows += batch_rows(crane, args.batch, args.seed, args.repeat)
        klampt, klampt_global = klampt_rows(crane, urdf, targets, args.repeat)
        rows += klampt
        rows += rtb_rows(crane, urdf, targets, args.repeat)
        rows += qp_solver_rows(crane, targets)
        duel = calls = None
        if klampt_global is not None and args.rounds > 0:
            duel = head_to_head(crane, targets, lambda p: crane.ik(p, method="closed-form").q, klampt_global,
                                args.rounds)
            calls = interleaved(crane, targets, lambda p: crane.ik(p).q, klampt_global, 1)
    print(f"# IK benchmark: {args.targets} targets (seed {args.seed}), each from home, {args.repeat} passes\n")
    print(f"Machine: {environment()}\n")
    print(f"Command: {' '.join(['python benchmarks/bench_ik.py', *(argv if argv is not None else sys.argv[1:])])}\n")
    print(table(rows))
    if duel is not None:
        mine, peer = duel
        ratios = [b / a for a, b in zip(mine, peer, strict=True)]
        print(f"\nHead to head, passes alternated ({args.rounds} rounds): Klampt ik.solve_global "
              f"{statistics.median(peer):.1f} us, Crane.ik closed-form {statistics.median(mine):.1f} us (medians of "
              f"the pass medians), ratio {statistics.median(peer) / statistics.median(mine):.2f}x (per round "
              f"{min(ratios):.2f}-{max(ratios):.2f}x)")
    if calls is not None:
        print(f"\nInterleaved call by call ({len(calls[0])} calls each): Klampt ik.solve_global "
              f"{statistics.median(calls[1]):.1f} us, Crane.ik {statistics.median(calls[0]):.1f} us (medians)")
    print("\nTargets of issues 3 and 7:")
    print("\n".join(verdicts(rows, duel, calls)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
