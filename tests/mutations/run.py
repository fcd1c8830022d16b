"""Mutation check: does the test suite catch deliberate bugs? (opt-in; docs/reliability.md)

    .venv/bin/python tests/mutations/run.py                 # every mutant of mutants.toml
    .venv/bin/python tests/mutations/run.py --lock /work/suite.lock   # each mutant under a lock
    .venv/bin/python tests/mutations/run.py --only swap-contacts drop-pyramid-factor
    .venv/bin/python tests/mutations/run.py --list          # names and files, nothing run
    .venv/bin/python tests/mutations/run.py --check         # only: does every snippet match once?

For each mutant of ``tests/mutations/mutants.toml``, one at a time: copy the tree (the files git
tracks or would track, as they are in this checkout, uncommitted edits included) into a temporary
directory, apply the mutant's one search/replace there, and run pytest in the copy with
``-x -p no:cacheprovider`` and the copy's ``src`` first on ``PYTHONPATH``, in two stages:

1. the mutant's ``first`` test files (the tests of the code it breaks);
2. only if they all pass: the rest of the suite (``tests`` and ``src/mcdpr``, the doctests).

The mutant is *killed* when pytest reports a failure (exit code 1) in either stage or dies of a
signal (a mutated compiled kernel writing out of bounds; that stage is then run again with
``NUMBA_BOUNDSCHECK=1`` to name the test that meets it), *survived* when the whole suite passes,
and an *error* when its snippet does not occur exactly once in the
file, when pytest ends otherwise (collection error, usage error, no tests) or on the timeout.
``--full`` skips stage 1 (the whole suite at once, as the default suite runs). Your own checkout
is never modified; the copies are deleted afterwards (``--keep`` keeps the last one).
``--lock PATH`` holds an exclusive ``flock`` on PATH while a mutant's stage 2 runs (the rest of
the suite), so that on a shared machine no two full suites run at once; stage 1 is a few test
files, like any targeted test run, and does not wait for it.

numba's compiled kernels are cached in one directory shared by the mutants of a run (each copy is
made at the same path, so unmutated kernels compile once per run). numba checks only the stamp of
a kernel's own file, so a kernel could run stale code when a mutant changes a constant or a
compiled function of another file: that can only hide a bug, never invent one, so every mutant
that survives is run again with a fresh cache before it is reported (``--fresh-cache`` does that
for all of them).

Exit code 0 when every mutant was killed, 1 otherwise. ``--json PATH`` writes the results.
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MUTANTS = Path(__file__).resolve().parent / "mutants.toml"


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str
    search: str
    replace: str
    why: str
    first: tuple[str, ...] = ()


@dataclass
class Result:
    name: str
    file: str
    outcome: str  # "killed", "survived" or "error"
    seconds: float
    detail: str = ""
    first_failure: str = ""
    command: list[str] = field(default_factory=list)
    stage: str = ""  # "first" (the mutant's own test files) or "suite" (the rest of the suite)


def load_mutants(path: Path = MUTANTS) -> list[Mutant]:
    """The mutants of ``path``, in file order; names must be unique."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    out = []
    for entry in data.get("mutant", []):
        out.append(
            Mutant(
                name=entry["name"],
                file=entry["file"],
                search=entry["search"],
                replace=entry["replace"],
                why=entry["why"],
                first=tuple(entry.get("first", ())),
            )
        )
    names = [m.name for m in out]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise SystemExit(f"{path}: duplicate mutant names {duplicates}")
    return out


def snippet_problem(mutant: Mutant, root: Path = ROOT) -> str:
    """Why the mutant cannot be applied to the tree at ``root`` ("" when it can)."""
    path = root / mutant.file
    if not path.is_file():
        return f"{mutant.file}: no such file"
    count = path.read_text(encoding="utf-8").count(mutant.search)
    if count != 1:
        return f"{mutant.file}: the snippet occurs {count} times (expected once); refresh the mutant"
    if mutant.search == mutant.replace:
        return "search and replace are the same"
    missing = [f for f in mutant.first if not (root / f).exists()]
    if missing:
        return f"first: no such test file {missing}"
    return ""


def tree_files(root: Path = ROOT) -> list[str]:
    """The files git tracks or would track (not ignored), relative to ``root``, that exist."""
    out = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=root,
        check=True,
        capture_output=True,
    ).stdout.decode()
    return sorted({f for f in out.split("\0") if f and os.path.lexists(root / f)})


def copy_tree(dest: Path, root: Path = ROOT) -> None:
    """Copy the tree's files (symbolic links as links) into ``dest``."""
    for rel in tree_files(root):
        src, dst = root / rel, dest / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        if src.is_symlink():
            os.symlink(os.readlink(src), dst)
        else:
            shutil.copy2(src, dst)


def apply(mutant: Mutant, tree: Path) -> None:
    path = tree / mutant.file
    text = path.read_text(encoding="utf-8")
    assert text.count(mutant.search) == 1, mutant.name
    path.write_text(text.replace(mutant.search, mutant.replace), encoding="utf-8")


def pytest_commands(mutant: Mutant, *, full: bool = False) -> list[tuple[str, list[str]]]:
    """The stages of pytest in the copy: the mutant's ``first`` files, then the rest of the suite
    (the whole suite at once with ``full`` or without ``first``). Each stops at its first failure."""
    base = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider"]
    first = [f for f in mutant.first if f not in ("tests", "src/mcdpr")]
    if full or not first:
        return [("suite", [*base, *first, "tests", "src/mcdpr"])]
    rest = [*base, *(f"--ignore={f}" for f in first), "tests", "src/mcdpr"]
    return [("first", [*base, *first]), ("suite", rest)]


def environment(tree: Path, cache: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tree / "src"), str(tree / "tests")])
    env["NUMBA_CACHE_DIR"] = str(cache)  # nothing compiled from the real tree
    env["MPLBACKEND"] = "Agg"
    env.pop("MCDPR_HYPOTHESIS_PROFILE", None)  # the CI profile, as in the default suite
    return env


_FAILED = re.compile(r"^(FAILED|ERROR) (\S+)", re.MULTILINE)


def run_mutant(
    mutant: Mutant, work: Path, *, timeout: float, cache: Path, full: bool = False, lock: Path | None = None
) -> Result:
    """Run the stages of `pytest_commands` on a copy of the tree at ``work / "tree"`` with
    ``mutant`` applied; stop at the first stage that fails."""
    start = time.perf_counter()
    problem = snippet_problem(mutant)
    if problem:
        return Result(mutant.name, mutant.file, "error", 0.0, problem)
    tree = work / "tree"
    shutil.rmtree(tree, ignore_errors=True)
    tree.mkdir(parents=True)
    copy_tree(tree)
    apply(mutant, tree)
    env = environment(tree, cache)
    where = subprocess.run(
        [sys.executable, "-c", "import mcdpr; print(mcdpr.__file__)"],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
    )
    if not where.stdout.strip().startswith(str(tree)):
        return Result(
            mutant.name, mutant.file, "error", time.perf_counter() - start, f"mcdpr imported from {where.stdout!r}"
        )
    for stage, command in pytest_commands(mutant, full=full):
        try:
            with held(lock if stage == "suite" else None):  # the whole suite takes turns with others
                left = timeout - (time.perf_counter() - start)
                proc = subprocess.run(
                    command, cwd=tree, env=env, capture_output=True, text=True, timeout=max(left, 1.0)
                )
        except subprocess.TimeoutExpired:
            seconds = time.perf_counter() - start
            return Result(mutant.name, mutant.file, "error", seconds, f"timeout after {timeout:.0f} s", stage=stage)
        output = proc.stdout + proc.stderr
        failure = _FAILED.search(output)
        last = output.strip().splitlines()[-1] if output.strip() else ""
        seconds = time.perf_counter() - start
        if proc.returncode == 1:
            return Result(
                mutant.name, mutant.file, "killed", seconds, last, failure.group(2) if failure else "", command, stage
            )
        if proc.returncode < 0:
            # pytest died of a signal (a compiled kernel writing out of bounds): the suite fails.
            # Again with numba's bounds checks, which turn the crash into an IndexError, to name
            # the test that meets it.
            checked = {**env, "NUMBA_BOUNDSCHECK": "1", "NUMBA_CACHE_DIR": str(cache) + "-boundscheck"}
            left = timeout - (time.perf_counter() - start)
            try:
                again = subprocess.run(
                    command, cwd=tree, env=checked, capture_output=True, text=True, timeout=max(left, 1.0)
                )
                named = _FAILED.search(again.stdout + again.stderr)
            except subprocess.TimeoutExpired:
                named = None
            detail = f"pytest crashed (signal {-proc.returncode})"
            if named:
                detail += "; with NUMBA_BOUNDSCHECK=1 the first failing test is the one shown"
            return Result(
                mutant.name,
                mutant.file,
                "killed",
                time.perf_counter() - start,
                detail,
                named.group(2) if named else "",
                command,
                stage,
            )
        if proc.returncode != 0:
            return Result(
                mutant.name,
                mutant.file,
                "error",
                seconds,
                f"pytest exit code {proc.returncode}: {last}",
                "",
                command,
                stage,
            )
    return Result(mutant.name, mutant.file, "survived", seconds, last, "", command, "suite")


@contextlib.contextmanager
def held(lock: Path | None):
    """An exclusive ``flock`` on ``lock`` for the duration of the block (nothing without one)."""
    if lock is None:
        yield
        return
    with open(lock, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutants")
    parser.add_argument("--list", action="store_true", help="list the mutants and exit")
    parser.add_argument("--check", action="store_true", help="check that every snippet matches once, run nothing")
    parser.add_argument("--timeout", type=float, default=3600.0, help="seconds per mutant (default 3600)")
    parser.add_argument("--keep", action="store_true", help="keep the last mutated copy")
    parser.add_argument("--full", action="store_true", help="run the whole suite at once, not the first files first")
    parser.add_argument(
        "--lock", type=Path, help="hold an exclusive flock on this file while the rest of the suite runs (stage 2)"
    )
    parser.add_argument("--fresh-cache", action="store_true", help="a fresh numba cache for every mutant")
    parser.add_argument("--json", type=Path, help="write the results to this file")
    parser.add_argument(
        "--workdir", type=Path, help="work in this directory and keep it (its numba cache serves the next run)"
    )
    return parser.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    mutants = load_mutants()
    if args.only:
        unknown = sorted(set(args.only) - {m.name for m in mutants})
        if unknown:
            print(f"unknown mutants: {unknown}", file=sys.stderr)
            return 2
        mutants = [m for m in mutants if m.name in args.only]
    if args.list:
        for m in mutants:
            print(f"{m.name:<30} {m.file:<36} {m.why}")
        return 0
    if args.check:
        problems = [(m.name, snippet_problem(m)) for m in mutants]
        for name, problem in problems:
            print(f"{name:<30} {problem or 'ok'}")
        return 1 if any(p for _, p in problems) else 0
    results = []
    t0 = time.perf_counter()
    work = args.workdir or Path(tempfile.mkdtemp(prefix="mcdpr-mutants-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        for i, m in enumerate(mutants, 1):
            print(f"[{i}/{len(mutants)}] {m.name} ({m.file}) ...", flush=True)
            shared = work / "numba-cache"
            fresh = work / f"numba-cache-{m.name}"
            options = {"timeout": args.timeout, "full": args.full, "lock": args.lock}
            r = run_mutant(m, work, cache=fresh if args.fresh_cache else shared, **options)
            if r.outcome == "survived" and not args.fresh_cache:
                print(f"  survived in {r.seconds:.0f} s; again with a fresh numba cache ...", flush=True)
                r = run_mutant(m, work, cache=fresh, **options)
            shutil.rmtree(fresh, ignore_errors=True)
            results.append(r)
            where = f" ({r.stage})" if r.stage else ""
            print(f"  {r.outcome}{where} in {r.seconds:.0f} s  {r.first_failure} {r.detail}", flush=True)
    finally:
        if args.workdir:
            pass
        elif args.keep:
            print(f"kept {work / 'tree'}", file=sys.stderr)
            shutil.rmtree(work / "numba-cache", ignore_errors=True)
        else:
            shutil.rmtree(work, ignore_errors=True)
    total = time.perf_counter() - t0
    killed = sum(r.outcome == "killed" for r in results)
    print()
    print("| mutant | file | result | stage | first failing test | time (s) |")
    print("|---|---|---|---|---|---:|")
    for r in results:
        shown = f"`{r.first_failure}`" if r.outcome == "killed" and r.first_failure else r.detail
        result = r.outcome + (" (crash)" if r.detail.startswith("pytest crashed") else "")
        print(f"| `{r.name}` | `{r.file}` | {result} | {r.stage} | {shown} | {r.seconds:.0f} |")
    print()
    print(f"killed {killed} of {len(results)} mutants in {total:.0f} s")
    if args.json:
        args.json.write_text(json.dumps([asdict(r) for r in results], indent=2) + "\n")
    return 0 if killed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
