"""Mutation run over numba kernels, which mutmut skips (it leaves decorated functions alone).

Each mutant is one operator change inside one function (``+`` for ``-``, ``<`` for ``<=``, ``and`` for
``or``, a dropped ``not``, a number plus one, a dropped assignment), written into a scratch copy of the
repository; the given tests then run there with ``NUMBA_DISABLE_JIT=1`` (plain Python, no recompiling;
``--jit`` keeps the JIT on and recompiles every mutant), stopping at the first failure. A mutant the tests
do not fail survives. The unmutated tests must pass first. Used by docs/testing.md::

    python tools/mutate_kernels.py robocrane/kinematics/closed_form.py recheck checked \\
        -- tests/kinematics/test_closed_form_kernels.py tests/kinematics/test_recheck.py
"""

from __future__ import annotations

import argparse
import ast
import copy
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SWAP_BIN = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult, ast.BitOr: ast.BitAnd,
            ast.BitAnd: ast.BitOr}
SWAP_CMP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq,
            ast.NotEq: ast.Eq}


def sites(func: ast.FunctionDef) -> list[tuple[int, str]]:
    """``(node index in ast.walk order, kind)`` of every mutation of ``func``'s body."""
    out = []
    for i, node in enumerate(ast.walk(func)):
        if isinstance(node, (ast.BinOp, ast.AugAssign)) and type(node.op) in SWAP_BIN:
            out.append((i, "op"))
        elif isinstance(node, ast.Compare):
            out += [(i, f"cmp{j}") for j, op in enumerate(node.ops) if type(op) in SWAP_CMP]
        elif isinstance(node, ast.BoolOp):
            out.append((i, "bool"))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            out.append((i, "not"))
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float):
            out.append((i, "const"))
        elif isinstance(node, (ast.If, ast.For)):
            out += [(i, f"drop{j}") for j, s in enumerate(node.body) if isinstance(s, (ast.Assign, ast.AugAssign))]
            if isinstance(node, ast.If):
                out += [(i, f"dropelse{j}") for j, s in enumerate(node.orelse)
                        if isinstance(s, (ast.Assign, ast.AugAssign))]
    return out


def mutate(func: ast.FunctionDef, index: int, kind: str) -> ast.FunctionDef:
    new = copy.deepcopy(func)
    node = list(ast.walk(new))[index]
    if kind == "op":
        node.op = SWAP_BIN[type(node.op)]()
    elif kind.startswith("cmp"):
        j = int(kind[3:])
        node.ops[j] = SWAP_CMP[type(node.ops[j])]()
    elif kind == "bool":
        node.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
    elif kind == "not":
        for parent in ast.walk(new):
            for name, value in ast.iter_fields(parent):
                if value is node:
                    setattr(parent, name, node.operand)
    elif kind == "const":
        node.value = node.value + 1
    elif kind.startswith("dropelse"):
        node.orelse[int(kind[8:])] = ast.Pass()
    elif kind.startswith("drop"):
        node.body[int(kind[4:])] = ast.Pass()
    return ast.fix_missing_locations(new)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("functions", nargs="+")
    parser.add_argument("--budget", type=float, default=600.0, help="seconds of machine time")
    parser.add_argument("--only", action="append", default=[], help="run only this mutant (NAME:LINE:KIND)")
    parser.add_argument("--jit", action="store_true", help="keep numba's JIT on (recompiles every mutant)")
    args, tests = parser.parse_known_args()
    tests = [t for t in tests if t != "--"]
    source = (ROOT / args.file).read_text()
    lines = source.splitlines(keepends=True)
    tree = ast.parse(source)
    funcs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    scratch = Path(tempfile.mkdtemp(prefix="mutate_kernels_"))
    shutil.copytree(ROOT / "robocrane", scratch / "robocrane", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "tests", scratch / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    for extra in ("pyproject.toml",):
        shutil.copy(ROOT / extra, scratch / extra)
    env = dict(os.environ, PYTHONPATH=str(scratch), OMP_NUM_THREADS="1")
    if not args.jit:
        env["NUMBA_DISABLE_JIT"] = "1"
    command = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:xdist", "-p", "no:cacheprovider", *tests]
    start = time.monotonic()
    killed = survived = 0
    if subprocess.run(command, cwd=scratch, env=env, capture_output=True).returncode != 0:
        print("the tests fail without a mutant: nothing to measure")
        shutil.rmtree(scratch, ignore_errors=True)
        return 1
    try:
        for name in args.functions:
            func = funcs[name]
            first = func.decorator_list[0].lineno if func.decorator_list else func.lineno
            indent = " " * func.col_offset
            for index, kind in sites(func):
                if time.monotonic() - start > args.budget:
                    print("budget spent")
                    return 0
                new = mutate(func, index, kind)
                where = list(ast.walk(new))[index]
                label = f"{name}:{getattr(where, 'lineno', '?')}:{kind}"
                if args.only and label not in args.only:
                    continue
                body = ast.unparse(new).splitlines()
                text = "".join(lines[:first - 1]) + "".join(f"{indent}{line}\n" for line in body) + \
                    "".join(lines[func.end_lineno:])
                (scratch / args.file).write_text(text)
                done = subprocess.run(command, cwd=scratch, env=env, capture_output=True, text=True, timeout=300)
                if done.returncode == 0:
                    survived += 1
                    old = ast.unparse(list(ast.walk(func))[index])
                    print(f"SURVIVED {label}: {old[:90]!r} -> {ast.unparse(where)[:90]!r}", flush=True)
                else:
                    killed += 1
                    print(f"killed   {label}", flush=True)
        return 0
    finally:
        (scratch / args.file).write_text(source)
        total = killed + survived
        print(f"{killed} killed, {survived} survived of {total} ({100 * killed / max(total, 1):.1f} %), "
              f"{time.monotonic() - start:.0f} s")
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    raise SystemExit(main())
