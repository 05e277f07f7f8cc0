"""Training sweeps on Ray: each task of a sweep file runs as a Ray task, its results collected in ``summary.json``.

:func:`run_sweep` starts a local Ray instance (and stops it at the end), connects to a cluster given its
address, or uses the Ray connection the caller already made. Each task asks for one CPU and runs
:func:`train_task`, the training entry point of ``robocrane train`` (:func:`robocrane.rl.runs.run_training`),
into its run folder ``OUT/<task id>``; the driver writes ``OUT/summary.json`` atomically after every task
that ends. A task whose summary entry says it finished, with the settings asked now, is skipped: running a
sweep again runs what is left (unfinished runs start over, so a result does not depend on when the sweep was
interrupted). A failed task is recorded with its error; the others go on. docs/sweeps.md has the format.
"""

from __future__ import annotations

import json
import logging
import math
import os
import secrets
import socket
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robocrane._files import make_folder, output_file
from robocrane.errors import BackendUnavailableError, ModelFileError, RobocraneError
from robocrane.rl.sweep_file import Sweep, SweepTask

__all__ = ["SUMMARY_NAME", "SweepCounts", "SweepResult", "evals_summary", "progress_printer", "read_summary",
           "run_sweep", "train_task"]

#: The summary file inside a sweep's folder.
SUMMARY_NAME = "summary.json"
#: ``summary.json``'s format tag and version.
SUMMARY_FORMAT, SUMMARY_VERSION = "robocrane-sweep", 1
#: The success ratio whose first evaluation ``steps_to_97`` records.
THRESHOLD = 0.97
#: Seconds between two looks at the running tasks (the progress display's refresh).
POLL_S = 0.5

#: ``(task, run folder) -> result fields``; runs inside a Ray worker.
TaskFn = Callable[[SweepTask, Path], dict[str, Any]]


@dataclass(frozen=True)
class SweepCounts:
    """Where a sweep stands (what the progress display shows)."""

    total: int
    """Tasks of the sweep."""
    skipped: int
    """Tasks finished by an earlier run of the sweep (not run again)."""
    done: int
    """Tasks finished now or before (``skipped`` included)."""
    running: int
    """Tasks a Ray worker has started and not yet finished."""
    failed: int
    """Tasks that ended with an error."""


def progress_printer() -> Callable[[SweepCounts], None]:
    """A progress callback for :func:`run_sweep` printing one plain line on stderr whenever the counts change.

    For scripts and logs; ``robocrane sweep`` shows a live bar instead.
    """
    last = [""]

    def show(counts: SweepCounts) -> None:
        line = (f"{counts.done + counts.failed}/{counts.total} ended: {counts.done} done, {counts.running} running, "
                f"{counts.failed} failed")
        if line != last[0]:
            print(line, file=sys.stderr, flush=True)
            last[0] = line

    return show


@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_sweep` did: the summary entry of every task of the sweep, in the sweep's order."""

    entries: list[dict[str, Any]]
    summary_path: Path
    counts: SweepCounts


def evals_summary(evals: list[dict[str, Any]]) -> dict[str, Any]:
    """The summary fields of a run's periodic validation evaluations (``history.json``'s ``evals``).

    ``test`` and ``test_success`` are ``None`` here: :func:`train_task` fills them from the final policy's
    evaluation on the test pool (docs/sweeps.md).
    """
    from robocrane.rl.history import steps_to_success

    final = evals[-1] if evals else None
    reached = steps_to_success(evals, THRESHOLD)
    at = next((e for e in evals if e["global_step"] == reached), None)
    timing = ("global_step", "train_time_s", "train_cpu_s")
    return {
        "validation": None if final is None else {k: v for k, v in final.items() if k not in timing},
        "validation_success": None if final is None else final["success"],
        "best_validation_success": max((e["success"] for e in evals), default=None),
        "test": None,
        "test_success": None,
        "steps_to_97": reached,
        "train_time_to_97_s": None if at is None else at.get("train_time_s"),
        "train_cpu_to_97_s": None if at is None else at.get("train_cpu_s"),
        "train_time_s": None if final is None else final.get("train_time_s"),
        "train_cpu_s": None if final is None else final.get("train_cpu_s"),
    }


def train_task(task: SweepTask, run_dir: Path) -> dict[str, Any]:
    """The default task: ``robocrane train`` of one grid point into ``run_dir`` (an unfinished run starts over).

    Raises:
        InvalidInputError: For an override value the config refuses (the task is recorded as failed).
    """
    from robocrane.rl.config import PPOConfig
    from robocrane.rl.overrides import parse_overrides
    from robocrane.rl.runs import RunSettings, run_training

    config = PPOConfig.preset(task.preset).replace(**parse_overrides(task.overrides))
    settings = RunSettings(case=task.case, steps=task.steps, seed=task.seed, preset=task.preset,
                           eval_every=task.eval_every, eval_episodes=task.eval_episodes,
                           checkpoint_every=task.checkpoint_every, stop_success=task.stop_at)
    summary = run_training(settings, config, run_dir, force=True)
    entry = {"config": config.to_dict(), "global_step": summary.global_step, **evals_summary(summary.evals)}
    if task.test_episodes:  # the final policy on the test pool: reported, never chosen on
        from robocrane.rl.checkpoint import load_policy
        from robocrane.rl.evaluation import evaluate

        test = evaluate(load_policy(run_dir / "policy.pt"), task.case, task.test_episodes, pool="test")
        entry["test"], entry["test_success"] = test.to_dict(), test.success
    return entry


def read_summary(out_dir: str | os.PathLike[str]) -> dict[str, Any] | None:
    """``OUT/summary.json`` as written by :func:`run_sweep`, or ``None`` when there is none.

    Raises:
        ModelFileError: For a file that is not a sweep summary (it is never overwritten).
    """
    path = Path(out_dir) / SUMMARY_NAME
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFileError(f"{path} is not a readable sweep summary ({exc}): move it away or pick another "
                             "folder") from exc
    if not (isinstance(data, dict) and data.get("format") == SUMMARY_FORMAT and isinstance(data.get("tasks"), list)):
        raise ModelFileError(f"{path} is not a robocrane sweep summary: move it away or pick another folder")
    return data


def run_sweep(sweep: Sweep, out_dir: str | os.PathLike[str], *, address: str | None = None,
              num_cpus: int | None = None, task_fn: TaskFn = train_task,
              progress: Callable[[SweepCounts], None] | None = None) -> SweepResult:
    """Run every task of ``sweep`` not finished yet as a Ray task (one CPU each) and write ``OUT/summary.json``.

    Args:
        sweep: The tasks (:func:`robocrane.rl.sweep_file.load_sweep`).
        out_dir: The sweep's folder: one run folder per task (``OUT/<task id>``) and ``summary.json``. On a
            cluster it must be a path every node writes to (a shared file system).
        address: A Ray cluster's address (``ray start --head`` prints it); ``None`` starts a local Ray
            instance for the sweep and stops it at the end. A Ray connection made by the caller is used as is.
        num_cpus: CPUs of the local instance (default all of the machine's).
        task_fn: What a task runs (default :func:`train_task`); it runs in a Ray worker, so it must pickle.
        progress: Called with the counts whenever they change (and every half second while tasks run).

    Returns:
        Every task's summary entry, the summary's path and the final counts.

    Raises:
        BackendUnavailableError: Without Ray installed (``pip install "robocrane[sweep]"``).
        ModelFileError: For an unwritable folder or an ``OUT/summary.json`` that is not a sweep summary.
        RobocraneError: When the cluster at ``address`` cannot be reached.
        KeyboardInterrupt: On Ctrl-C, with one sentence saying what finished; the tasks still running are
            cancelled, Ray is stopped, and the summary keeps every task that ended.
    """
    folder = make_folder(Path(out_dir).resolve(), "the sweep folder")
    book = _Book(folder, sweep, read_summary(folder))
    todo = [task for task in sweep.tasks if not book.finished(task)]
    book.write()
    report = progress or (lambda counts: None)
    if not todo:
        report(book.counts(running=0))
        return book.result()
    ray = _import_ray()
    owns_connection = not ray.is_initialized()
    if owns_connection:
        _connect(ray, address, num_cpus)
    refs: dict[Any, SweepTask] = {}
    try:
        report(book.counts(running=0))
        board = ray.remote(num_cpus=0)(_Board).remote()
        remote = ray.remote(num_cpus=1, max_retries=0)(_execute)
        refs = {remote.remote(task_fn, task, str(folder), board): task for task in todo}
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=len(refs), timeout=POLL_S)
            for ref in ready:
                task = refs.pop(ref)
                book.record(task, _outcome(ray, ref, task))
            if ready:
                book.write()
            started = set(ray.get(board.started.remote())) if refs else set()
            report(book.counts(running=sum(task.id in started for task in refs.values())))
    except KeyboardInterrupt:
        for ref in refs:
            try:
                ray.cancel(ref, force=True)
            except Exception:  # noqa: BLE001 (a task that ended meanwhile cannot be cancelled: nothing to do)
                pass
        counts = book.counts(running=0)
        raise KeyboardInterrupt(f"sweep stopped: {counts.done} of {counts.total} tasks finished, {counts.failed} "
                                f"failed ({folder / SUMMARY_NAME}); run it again to run the rest") from None
    finally:
        if owns_connection:
            ray.shutdown()
    return book.result()


class _Board:
    """A Ray actor the tasks tell when they start, so the driver can count the running ones."""

    def __init__(self) -> None:
        self.ids: list[str] = []

    def start(self, task_id: str) -> None:
        self.ids.append(task_id)

    def started(self) -> list[str]:
        return self.ids


def _execute(task_fn: TaskFn, task: SweepTask, out_dir: str, board: Any) -> dict[str, Any]:
    """The Ray task: run ``task_fn`` and time it; an error becomes the entry's ``error``."""
    board.start.remote(task.id)
    wall, cpu = time.perf_counter(), time.process_time()
    try:
        result, error = task_fn(task, Path(out_dir) / task.id), None
    except RobocraneError as exc:
        result, error = {}, str(exc)
    except Exception as exc:  # noqa: BLE001 (any failure is the task's result; the sweep goes on)
        result, error = {}, f"{type(exc).__name__}: {exc}"
    return {"status": "finished" if error is None else "failed", "error": error,
            "wall_s": time.perf_counter() - wall, "cpu_s": time.process_time() - cpu,
            "node": socket.gethostname(), **result}


def _outcome(ray: Any, ref: Any, task: SweepTask) -> dict[str, Any]:
    """The task's entry, or a failed one when Ray itself lost it (a crashed or killed worker)."""
    try:
        outcome: dict[str, Any] = ray.get(ref)
    except Exception as exc:  # noqa: BLE001 (ray.exceptions.RayError and its subclasses)
        cause = getattr(exc, "cause", None) or exc
        first = str(cause).strip().splitlines()
        return {"status": "failed", "error": f"{type(cause).__name__}: {first[0] if first else ''}".rstrip(": ")}
    return outcome


class _Book:
    """The summary's entries: the earlier summary's, then this sweep's as its tasks end."""

    def __init__(self, folder: Path, sweep: Sweep, previous: dict[str, Any] | None):
        self.folder, self.sweep = folder, sweep
        self.entries: dict[str, dict[str, Any]] = {e["id"]: e for e in (previous or {}).get("tasks", [])
                                                   if isinstance(e, dict) and "id" in e}
        self.skipped = {task.id for task in sweep.tasks if self.finished(task)}
        for task in sweep.tasks:
            if task.id not in self.skipped:
                self.entries[task.id] = self._entry(task, {"status": "pending"})

    def finished(self, task: SweepTask) -> bool:
        entry = self.entries.get(task.id)
        return bool(entry and entry.get("status") == "finished" and entry.get("settings") == task.settings())

    def _entry(self, task: SweepTask, outcome: dict[str, Any]) -> dict[str, Any]:
        return {"id": task.id, "status": outcome["status"], "error": outcome.get("error"),
                "settings": task.settings(), "run_dir": task.id, **{k: v for k, v in outcome.items()
                                                                     if k not in ("status", "error")}}

    def record(self, task: SweepTask, outcome: dict[str, Any]) -> None:
        self.entries[task.id] = self._entry(task, outcome)

    def counts(self, running: int) -> SweepCounts:
        statuses = [self.entries[task.id]["status"] for task in self.sweep.tasks]
        return SweepCounts(total=len(statuses), skipped=len(self.skipped), done=statuses.count("finished"),
                           running=running, failed=statuses.count("failed"))

    def write(self) -> None:
        data = {"format": SUMMARY_FORMAT, "version": SUMMARY_VERSION, "engine": "ray", "sweep": self.sweep.source,
                "tasks": list(self.entries.values())}
        with output_file(self.folder / SUMMARY_NAME, "the sweep summary") as temporary:
            temporary.write_text(json.dumps(_finite(data), indent=1), encoding="utf-8")

    def result(self) -> SweepResult:
        return SweepResult([self.entries[task.id] for task in self.sweep.tasks], self.folder / SUMMARY_NAME,
                           self.counts(running=0))


def _finite(value: Any) -> Any:
    """NaN and infinities as ``null``: ``summary.json`` is strict JSON, readable by any JSON reader."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as exc:
        raise BackendUnavailableError(f'sweeps run on Ray: pip install "robocrane[sweep]" ({exc})') from exc
    return ray


def _connect(ray: Any, address: str | None, num_cpus: int | None) -> None:
    """Start a local Ray instance, or connect to ``address``; no usage statistics are sent anywhere."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    quiet = {"logging_level": logging.WARNING, "log_to_driver": False}
    try:
        if address is None:
            # The local instance's own token (Ray's token authentication): without one, Ray's first run on a
            # machine writes a token to ~/.ray/auth_token and says so in a line on stderr, before any progress.
            if not (os.environ.get("RAY_AUTH_TOKEN") or os.environ.get("RAY_AUTH_TOKEN_PATH")):
                os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
            ray.init(num_cpus=num_cpus, include_dashboard=False, **quiet)
        else:
            ray.init(address=address, **quiet)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        where = "start a local Ray instance" if address is None else f"connect to the Ray cluster at {address!r}"
        raise RobocraneError(f"cannot {where}: {exc}") from exc
