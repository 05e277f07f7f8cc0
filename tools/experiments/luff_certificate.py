"""Experiment (session 5, not part of the library): a certificate for the nearest feasible luff, against the search.

``NearestLuff.search`` (robocrane/kinematics/batch_luff.py) answers the rows of the vector env's first IK stage that
are off the shortcut: every breakpoint of every row, each tested for feasibility, the nearest feasible one taken.
The certificate below proves the answer instead. Each limit violated at the current luff (an extension circle, a fold
line) is violated on the whole arc around it between two of its breakpoints, so every luff between the highest lower
end and the lowest upper end of these arcs is infeasible; the nearer of the two ends, when it is feasible, is the
nearest feasible luff. The ends are the search's own breakpoint columns (same operations), so the answer is the
search's bit for bit, up to a tie within rounding.

The script records the vector env's first-stage calls under random actions (case 3, 600 steps at 64 and 256
environments after 200 of warm-up), then checks every certified answer against the search and times both. It is
kept to reproduce docs/benchmarks.md ("What the 256-environment target measures"): the certificate answers about
95 % of the rows, every one the search's, but costs about 1.4x the search (it needs more numpy calls, and at these
sizes a call costs its fixed overhead).

    python tools/experiments/luff_certificate.py
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from robocrane.env import make_vec
from robocrane.kinematics.batch_luff import NearestLuff
from robocrane.kinematics.batch_nearest import NearestBatch, nearest_solver
from robocrane.kinematics.planar import EPS_M, EPS_RAD, TAU


def certificate_constants(nl: NearestLuff) -> tuple[np.ndarray, np.ndarray, tuple[Any, ...]]:
    """Per breakpoint pair: the flat column of its violated arc's end below and above, and the fold lines taking part.

    Pair ``p`` is the limit ``cos(t2 - base_p) <= arg_p`` (the minimum extension: its violated arc is
    ``base -+ acos(arg)``) or ``>= arg_p`` (the maximum extension and the fold lines' lower sides: the violated arc
    runs from ``base + acos`` up to ``base - acos`` one turn later). Fold lines take part only when every fold line
    must hold (a window up to 180 deg).
    """
    lim = nl.lim
    upper = [False, True]  # Dmin: cos <= arg; Dmax: cos >= arg
    sides = {a: sign > 0 for a, _, _, sign in lim.fold_lines}
    folds = [(j, sides[a]) for j, (a, _) in enumerate(lim.fold_breaks) if lim.fold_all]
    upper += [sides.get(a, True) for a, _ in lim.fold_breaks]
    lo_cols = np.array([2 * p + int(up) for p, up in enumerate(upper)])
    hi_cols = np.array([2 * p + 1 - int(up) for p, up in enumerate(upper)])
    lines = {a: (cos_a, sin_a, lim.l3 * cos_a) for a, cos_a, sin_a, _ in lim.fold_lines}
    cert_folds = tuple((2 + j, *lines[lim.fold_breaks[j][0]], lower) for j, lower in folds)
    return lo_cols, hi_cols, cert_folds


def certify(nl: NearestLuff, consts: Any, p_r: np.ndarray, p_z: np.ndarray,
            start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The search's answer for the rows a certificate proves, and which rows those are (arguments as ``search``)."""
    lim = nl.lim
    lo_cols, hi_cols, cert_folds = consts
    n_rows = p_r.shape[0]
    rho2 = p_r * p_r
    rho2 += p_z * p_z
    base = rho2 + lim.l3sq
    ends = np.empty((n_rows, nl.n_pairs, 2))  # the search's breakpoint columns, mapped as there
    inv = 1.0 / np.sqrt(rho2)
    arg = rho2[:, None] * nl.pair_a
    arg += nl.pair_b
    arg *= nl.pair_k
    arg *= inv[:, None]
    nl._pairs(ends, -np.arctan2(p_z, p_r)[:, None] - nl.pair_shift, arg)
    ends -= lim.t2_mid
    ends -= TAU * np.rint(ends / TAU)
    ends += lim.t2_mid
    c, s = np.cos(start), np.sin(start)
    a = p_r * c
    a -= p_z * s
    w2 = base - nl.two_l3 * a
    violated = np.empty((n_rows, nl.n_pairs), dtype=bool)
    np.less(w2, lim.w2_lo, out=violated[:, 0])
    np.greater(w2, lim.w2_hi, out=violated[:, 1])
    violated[:, 2:] = False
    if cert_folds:
        b = p_r * s
        b += p_z * c
        for col, cos_a, sin_a, l3c, lower in cert_folds:
            g = (a * cos_a - b * sin_a) - l3c
            if lower:
                np.less(g, -EPS_M, out=violated[:, col])
            else:
                np.greater(g, EPS_M, out=violated[:, col])
    flat = ends.reshape(n_rows, 2 * nl.n_pairs)
    lo_end, hi_end = flat[:, lo_cols], flat[:, hi_cols]
    gap = np.empty((2, n_rows, nl.n_pairs))  # distance from start to each violated arc's end below and above
    np.subtract(start[:, None], lo_end, out=gap[0])
    np.subtract(hi_end, start[:, None], out=gap[1])
    unsure = (np.abs(gap) < 1e-9) & violated  # an end at start within rounding
    gap[0][lo_end < lim.t2_lo - EPS_RAD] = np.inf  # the arc reaches past the window: nothing that way
    gap[1][hi_end > lim.t2_hi + EPS_RAD] = np.inf
    gap[gap < 0.0] = np.inf  # the end's representative lies a turn away, past the window
    gap[:, ~violated] = 0.0
    reach = gap.max(axis=2)  # NaN (no arc: a target at the pivot, arg out of range) stays NaN: not certified
    up = reach[1] < reach[0]
    rows = np.arange(n_rows)
    luff = np.where(up, hi_end[rows, gap[1].argmax(axis=1)], lo_end[rows, gap[0].argmax(axis=1)])
    sure = up | (reach[0] < reach[1])
    sure &= ~unsure.any(axis=(0, 2))
    sure &= nl.feasible(p_r, p_z, base, luff)
    at_start = nl._lengths_and_lines(p_r, p_z, base, c, s, lim.w2_lo, lim.w2_hi, -EPS_M)
    np.copyto(luff, start, where=at_start)
    sure |= at_start
    return luff, sure


def record_calls(size: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The (tips, starts) of the vector env's first-stage IK over 600 random steps after 200 of warm-up."""
    envs = make_vec(3, size, seed=1)
    calls: list[tuple[np.ndarray, np.ndarray]] = []
    original = NearestBatch.solve_mixed

    def record(self: NearestBatch, points: np.ndarray, q0: np.ndarray, *args: Any, **kwargs: Any) -> Any:
        calls.append((points.copy(), q0.copy()))
        return original(self, points, q0, *args, **kwargs)

    NearestBatch.solve_mixed = record  # type: ignore[method-assign]
    try:
        envs.reset()
        for action in np.random.default_rng(0).uniform(-1, 1, (800, size, 3)):
            envs.step(action)
    finally:
        NearestBatch.solve_mixed = original  # type: ignore[method-assign]
    return calls[200:]


def main() -> None:
    np.seterr(all="ignore")
    for size in (64, 256):
        calls = record_calls(size)
        nb = nearest_solver(make_vec(3, 1).world.kin.constants)
        consts = certificate_constants(nb.luff)
        total = certified = equal = 0
        t_search = t_cert = 0.0
        for tips, q0 in calls:
            near, ok, _, _, _, _ = nb._prelude(tips, q0)
            out, _ = nb._finish(near, near[4])
            cols = near.take(np.flatnonzero(ok > nb._fast(out, ok)), axis=1)
            t = time.perf_counter()
            luff, found = nb.luff.search(cols[0], cols[1], cols[4])
            t_search += time.perf_counter() - t
            t = time.perf_counter()
            proven, sure = certify(nb.luff, consts, cols[0], cols[1], cols[4])
            t_cert += time.perf_counter() - t
            total += cols.shape[1]
            certified += int(sure.sum())
            equal += int((sure & found & (proven == luff)).sum())
        n = len(calls)
        print(f"{size} envs: rows off the shortcut {total / n:.2f}/step, certified {certified / total:.3f}, equal to "
              f"the search {equal}/{certified}; search {t_search / n * 1e6:.1f} us/step, certify "
              f"{t_cert / n * 1e6:.1f} us/step")


if __name__ == "__main__":
    main()
