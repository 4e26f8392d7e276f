"""Mutation testing of the physics modules of components/ with cosmic-ray.

    python scripts/mutation.py run [MODULE ...] [--sample N] [--jobs 2]   # mutate, test, score
    python scripts/mutation.py report [MODULE ...]                        # scores of the last run

MODULE is a key of MODULES below (contact, stiffness, flanks, friction, clutch, ...; default:
all, in order of importance).  Each module is mutated in a copy of the repository of its own
(/tmp/backlash-mutation/<module>/repo: cosmic-ray writes every mutant into the file it tests, so
the work tree is never touched) and every mutant is judged by the module's own test subset
(MODULES), run as `nice -n 10 python -m pytest -x` with that copy first on PYTHONPATH: the FMUs
the tests build carry the mutated module.  A mutant is killed when a test fails or the run times
out; the score is killed / (killed + survived).  The survivors, with their diffs, are written to
/tmp/backlash-mutation/<module>/survivors.txt; docs/mutation.md lists the equivalent ones.

The operators are cosmic-ray's core set less those that only test Python's type system on these
float-only modules (bitwise and shift operators, floor division, modulo, `is`, decorator removal:
`@kernel` only records a function).  --sample N draws N of the remaining mutants per module with
a fixed seed, so a score is reproducible and its binomial error is stated beside it; without it
every mutant runs (contact.py alone has ~400, about 10 s each on a loaded 2-core machine).  Not
part of CI: too slow.  At most two modules run at a time (--jobs), each one mutant at a time.
"""
from __future__ import annotations

import argparse
import math
import os
import random
import shutil
import sqlite3
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
WORK = Path(os.environ.get("MUTATION_WORK", "/tmp/backlash-mutation"))

# module -> (file, tests: pytest arguments).  The subsets are the tests that check that module's
# equations against independent values, without the slow drop tests of test_gear_mesh.py (10 s each)
# where faster tests see the same code: a mutant that only these miss is listed as a survivor.
MODULES = {
    "contact": ("components/mesh/contact.py", [
        "tests/test_back_flank_impact.py", "tests/test_mesh_laws.py", "tests/test_gear_mesh.py", "-k",
        "back_flank or lumped or linear_contact or elasto or dead_zone or dissipated or wedg"]),
    "stiffness": ("components/mesh/stiffness.py", [
        "tests/test_mesh_kernels.py", "tests/test_gear_mesh.py", "tests/test_back_side.py", "tests/test_block_values.py", "-k",
        "rectangular or cai_ or fourier or table or back_flank_stiffness or wedged or pairs or breakpoints"]),
    "flanks": ("components/mesh/flanks.py", [
        "tests/test_block_values.py", "tests/test_gear_mesh.py", "tests/test_back_side.py", "tests/test_mesh_laws.py",
        "-k", "dte_rate or s0 or wedged or dead_zone or transmission_error or dynamic_backlash or counted "
        "or back_flank_stiffness or harmonic"]),
    "friction": ("components/mesh/friction.py", [
        "tests/test_gear_mesh.py", "tests/test_block_values.py", "-k", "friction"]),
    "geometry": ("components/mesh/geometry.py", [
        "tests/test_back_side.py", "tests/test_gear_mesh.py", "-k", "not restitution and not pulls and not dissipated"]),
    "mesh": ("components/mesh/mesh.py", [
        "tests/test_block_values.py", "tests/test_back_flank_impact.py", "tests/test_back_side.py",
        "tests/test_mesh_laws.py", "tests/test_gear_mesh.py", "-k", "not johnson_restitution and not hunt_crossley_"
        "restitution and not never_pulls and not dissipated and not elasto"]),
    "clutch": ("components/clutch.py", ["tests/test_block_values.py", "tests/test_clutch.py", "-k", "clutch"]),
    "inertia": ("components/inertia.py", ["tests/test_inertia.py", "tests/test_two_inertia_spring.py"]),
    "sources": ("components/sources.py", [
        "tests/test_block_values.py", "tests/test_antibacklash_and_sources.py", "tests/test_measured_excitation.py",
        "-k", "source or harmonic or measured or excitation"]),
    "antibacklash": ("components/antibacklash.py", ["tests/test_block_values.py", "tests/test_antibacklash_and_sources.py",
                                                    "-k", "antibacklash"]),
    "spring_damper": ("components/spring_damper.py", ["tests/test_two_inertia_spring.py"]),
}

# operators left out (regular expressions on cosmic-ray's names), see the docstring
EXCLUDE = ("core/RemoveDecorator", r"core/ReplaceBinaryOperator_.*_(BitAnd|BitOr|BitXor|LShift|RShift|FloorDiv|Mod)$",
           r"core/ReplaceBinaryOperator_(BitAnd|BitOr|BitXor|LShift|RShift|FloorDiv|Mod)_",
           r"core/ReplaceComparisonOperator_.*_(Is|IsNot)$", r"core/ReplaceUnaryOperator_.*_(Invert|Not)$",
           r"core/ReplaceBinaryOperator_Add_(Div|Pow)$", r"core/ReplaceBinaryOperator_Sub_(Div|Pow|Mul)$",
           r"core/ReplaceBinaryOperator_Mul_(Pow|Sub)$", r"core/ReplaceBinaryOperator_Div_(Pow|Sub)$")


def _copy(dest: Path):
    if dest.exists():
        shutil.rmtree(dest)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "fmus", "runs", ".pytest_cache")
    for part in ("components", "systems", "tests"):
        shutil.copytree(REPO / part, dest / part, ignore=ignore)
    shutil.copy(REPO / "pyproject.toml", dest / "pyproject.toml")


def _config(path: Path, module: str, tests: list[str], timeout: float):
    command = " ".join(["nice", "-n", "10", sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                        "--no-header", "-o", "addopts=", *[f"'{t}'" if " " in t else t for t in tests]])
    path.write_text(f'[cosmic-ray]\nmodule-path = "{module}"\ntimeout = {timeout}\nexcluded-modules = []\n'
                    f'test-command = "{command.replace(chr(34), chr(92) + chr(34))}"\n\n'
                    f'[cosmic-ray.distributor]\nname = "local"\n')


def _select(db: Path, sample: int | None, seed: int = 15):
    """Keep the mutants of the operators in use (and a seeded sample of them)."""
    import re
    drop = re.compile("|".join(f"(?:{e})" for e in EXCLUDE))
    con = sqlite3.connect(db)
    rows = con.execute("select job_id, operator_name from mutation_specs").fetchall()
    keep = sorted(j for j, op in rows if not drop.match(op))
    if sample is not None and sample < len(keep):
        keep = sorted(random.Random(seed).sample(keep, sample))
    con.execute("create temp table keep (job_id varchar primary key)")
    con.executemany("insert into keep values (?)", [(j,) for j in keep])
    for table in ("mutation_specs", "work_results", "work_items"):
        con.execute(f"delete from {table} where job_id not in (select job_id from keep)")
    con.commit()
    con.close()
    return len(keep), len(rows)


def run_module(name: str, sample: int | None, timeout: float) -> str:
    module, tests = MODULES[name]
    base = WORK / name
    repo = base / "repo"
    _copy(repo)
    env = dict(os.environ, PYTHONPATH=str(repo))
    cfg, db = base / "config.toml", base / "session.sqlite"
    _config(cfg, module, tests, timeout)
    if db.exists():
        db.unlink()
    subprocess.run(["cosmic-ray", "init", str(cfg), str(db)], cwd=repo, env=env, check=True, capture_output=True)
    n, total = _select(db, sample)
    t0 = time.time()
    base_run = subprocess.run(["nice", "-n", "10", sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                               "-o", "addopts=", *tests], cwd=repo, env=env, capture_output=True, text=True)
    if base_run.returncode != 0:
        return f"{name}: the unmutated test subset fails, no score\n{base_run.stdout[-2000:]}"
    t_base = time.time() - t0
    subprocess.run(["nice", "-n", "10", "cosmic-ray", "exec", str(cfg), str(db)], cwd=repo, env=env, check=True,
                   capture_output=True)
    return f"{name}: {n} of {total} mutants run (baseline {t_base:.0f} s), {time.time() - t0:.0f} s\n" + report(name)


def report(name: str) -> str:
    db = WORK / name / "session.sqlite"
    if not db.exists():
        return f"{name}: not run"
    con = sqlite3.connect(db)
    rows = con.execute("select r.test_outcome, r.worker_outcome, r.diff, s.start_pos_row, s.operator_name "
                       "from work_results r join mutation_specs s on r.job_id = s.job_id").fetchall()
    pending = con.execute("select count(*) from work_items where job_id not in (select job_id from work_results)"
                          ).fetchone()[0]
    rows = [((t or "").lower(), (w or "").lower(), diff, line, op) for t, w, diff, line, op in rows]
    killed = sum(1 for t, w, *_ in rows if t == "killed" or w == "timeout")
    survived = [(line, op, diff) for t, w, diff, line, op in rows if t == "survived" and w != "timeout"]
    incompetent = sum(1 for t, *_ in rows if t == "incompetent")
    judged = killed + len(survived)
    score = killed / judged if judged else float("nan")
    err = math.sqrt(score * (1 - score) / judged) if judged else float("nan")
    with open(WORK / name / "survivors.txt", "w") as f:
        for line, op, diff in sorted(survived):
            f.write(f"--- {MODULES[name][0]}:{line} {op}\n{diff}\n")
    return (f"{name:14s} {MODULES[name][0]:32s} killed {killed:4d} / {judged:4d} = {100 * score:5.1f} % "
            f"(+- {100 * err:.1f}), survived {len(survived)}, incompetent {incompetent}, pending {pending}; "
            f"survivors in {WORK / name / 'survivors.txt'}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("run", "report"))
    ap.add_argument("modules", nargs="*", metavar="MODULE")
    ap.add_argument("--sample", type=int, default=None, help="mutants per module (seeded); default all")
    ap.add_argument("--jobs", type=int, default=2, choices=(1, 2), help="modules at a time (2 cores: at most 2)")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per mutant's test run (then killed)")
    args = ap.parse_args(argv)
    unknown = [m for m in args.modules if m not in MODULES]
    if unknown:
        raise SystemExit(f"mutation: unknown module(s) {unknown}; allowed: {', '.join(MODULES)}")
    args.modules = args.modules or list(MODULES)
    if shutil.which("cosmic-ray") is None:
        raise SystemExit("mutation: cosmic-ray is not installed (pip install cosmic-ray)")
    if args.action == "report":
        for name in args.modules:
            print(report(name))
        return
    with ThreadPoolExecutor(args.jobs) as pool:
        for text in pool.map(lambda m: run_module(m, args.sample, args.timeout), args.modules):
            print(text, flush=True)


if __name__ == "__main__":
    main()
