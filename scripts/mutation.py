"""Mutation testing of the physics modules of components/ with cosmic-ray, judged in two stages.

    python scripts/mutation.py run [MODULE ...] [--sample N] [--jobs 2]   # mutate, test, score
    python scripts/mutation.py rejudge [MODULE ...]                       # stage 2 again on stage-1 survivors
    python scripts/mutation.py report [MODULE ...]                        # scores of the last run

MODULE is a key of MODULES below (contact, stiffness, flanks, friction, clutch, ...; default: all,
in order of importance).  Each module is mutated in a copy of the repository of its own
(/tmp/backlash-mutation/<module>/repo: cosmic-ray writes every mutant into the file it tests, so the
work tree is never touched).

Stage 1 judges every mutant with the module's kernel tests, tests/components/kernels/test_<module>_kernel.py:
the kernel functions called directly against hand values and independent scipy solutions, no FMU
build, about a second a mutant.  Stage 2 re-judges only the stage-1 survivors with the module's
system subset (MODULES: FMUs built from the mutated copy and run by fmpy, seconds to a minute a
mutant), so a mutant the kernel tests miss but the suite catches still counts as killed.  A mutant
is killed when a test fails or the run times out (the whole process group is killed); the score is
killed / (killed + survived).  Survivors, with their diffs, go to
/tmp/backlash-mutation/<module>/survivors.txt; docs/mutation.md lists the equivalent ones.

The operators are cosmic-ray's core set less those that only test Python's type system on these
float-only modules (bitwise and shift operators, floor division, modulo, `is`, decorator removal:
`@kernel` only records a function).  --sample N draws N of the remaining mutants per module with a
fixed seed, so a score is reproducible and its binomial error is stated beside it; without it every
mutant runs.  Not part of CI: too slow.  At most two modules run at a time (--jobs), each one mutant
at a time, under nice.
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

# module -> (file, stage-2 tests: pytest arguments).  Stage 1 is tests/components/kernels/test_<module>_kernel.py.
# The stage-2 subsets are the system tests that check that module's equations against independent
# values, without the slow drop tests of test_gear_mesh.py (10 s each) where faster tests see the
# same code: a mutant that only those would kill is listed as a survivor.
MODULES = {
    "contact": ("components/mesh/contact.py", [
        "tests/components/test_back_flank_impact.py", "tests/components/test_mesh_laws.py", "tests/components/test_gear_mesh.py", "-k",
        "back_flank or lumped or linear_contact or elasto or dead_zone or dissipated or wedg"]),
    "stiffness": ("components/mesh/stiffness.py", [
        "tests/components/test_gear_mesh.py", "tests/components/test_back_side.py", "tests/components/test_block_values.py", "-k",
        "rectangular or cai_ or fourier or table or back_flank_stiffness or wedged or pairs or breakpoints"]),
    "flanks": ("components/mesh/flanks.py", [
        "tests/components/test_block_values.py", "tests/components/test_gear_mesh.py", "tests/components/test_back_side.py", "tests/components/test_mesh_laws.py",
        "-k", "dte_rate or s0 or wedged or dead_zone or transmission_error or dynamic_backlash or counted "
        "or back_flank_stiffness or harmonic"]),
    "friction": ("components/mesh/friction.py", [
        "tests/components/test_gear_mesh.py", "tests/components/test_block_values.py", "-k", "friction"]),
    "geometry": ("components/mesh/geometry.py", [
        "tests/components/test_back_side.py", "tests/components/test_gear_mesh.py", "-k", "not restitution and not pulls and not dissipated"]),
    "mesh": ("components/mesh/mesh.py", [
        "tests/components/test_block_values.py", "tests/components/test_back_flank_impact.py", "tests/components/test_back_side.py",
        "tests/components/test_mesh_laws.py", "tests/components/test_gear_mesh.py", "-k", "not johnson_restitution and not hunt_crossley_"
        "restitution and not never_pulls and not dissipated and not elasto"]),
    "clutch": ("components/clutch.py", ["tests/components/test_block_values.py", "tests/components/test_clutch.py", "-k", "clutch"]),
    "inertia": ("components/inertia.py", ["tests/components/test_inertia.py", "tests/components/test_two_inertia_spring.py"]),
    "sources": ("components/sources.py", [
        "tests/components/test_block_values.py", "tests/components/test_antibacklash_and_sources.py", "tests/components/test_measured_excitation.py",
        "-k", "source or harmonic or measured or excitation"]),
    "antibacklash": ("components/antibacklash.py", ["tests/components/test_block_values.py", "tests/components/test_antibacklash_and_sources.py",
                                                    "-k", "antibacklash"]),
    "spring_damper": ("components/spring_damper.py", ["tests/components/test_two_inertia_spring.py"]),
    "lateral": ("components/lateral.py", ["tests/components/test_lateral.py"]),
}

# operators left out (regular expressions on cosmic-ray's names), see the docstring
EXCLUDE = ("core/RemoveDecorator", r"core/ReplaceBinaryOperator_.*_(BitAnd|BitOr|BitXor|LShift|RShift|FloorDiv|Mod)$",
           r"core/ReplaceBinaryOperator_(BitAnd|BitOr|BitXor|LShift|RShift|FloorDiv|Mod)_",
           r"core/ReplaceComparisonOperator_.*_(Is|IsNot)$", r"core/ReplaceUnaryOperator_.*_(Invert|Not)$",
           r"core/ReplaceBinaryOperator_Add_(Div|Pow)$", r"core/ReplaceBinaryOperator_Sub_(Div|Pow|Mul)$",
           r"core/ReplaceBinaryOperator_Mul_(Pow|Sub)$", r"core/ReplaceBinaryOperator_Div_(Pow|Sub)$")


def fast_tests(name: str) -> list[str]:
    return [f"tests/components/kernels/test_{name}_kernel.py"]


def _pytest(tests: list[str], quote: bool = False) -> list[str]:
    args = list(tests)
    if quote:
        args = [f"'{t}'" if " " in t else t for t in args]
    return ["nice", "-n", "10", sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "--no-header",
            "-o", "addopts=", *args]


def _copy(dest: Path):
    if dest.exists():
        shutil.rmtree(dest)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "fmus", "runs", ".pytest_cache")
    for part in ("components", "systems", "tests"):
        shutil.copytree(REPO / part, dest / part, ignore=ignore)
    shutil.copy(REPO / "pyproject.toml", dest / "pyproject.toml")


def _config(path: Path, module: str, tests: list[str], timeout: float):
    command = " ".join(_pytest(tests, quote=True))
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


def _run(cmd: list[str], cwd: Path, env: dict, timeout: float) -> tuple[str, str]:
    """'survived' (exit 0), 'killed' (a test failed) or 'timeout' (the whole process group killed)."""
    import signal
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return "timeout", ""
    return ("survived" if proc.returncode == 0 else "killed"), out.decode(errors="replace")[-3000:]


def _env(repo: Path) -> dict:
    return dict(os.environ, PYTHONPATH=str(repo), PYTHONDONTWRITEBYTECODE="1")


def run_module(name: str, sample: int | None, timeout: float, slow_timeout: float) -> str:
    module, slow = MODULES[name]
    fast = fast_tests(name)
    if not (REPO / fast[0]).exists():
        return f"{name}: no kernel tests ({fast[0]}), not run"
    base = WORK / name
    repo = base / "repo"
    _copy(repo)
    env = _env(repo)
    cfg, db = base / "config.toml", base / "session.sqlite"
    _config(cfg, module, fast, timeout)
    if db.exists():
        db.unlink()
    subprocess.run(["cosmic-ray", "init", str(cfg), str(db)], cwd=repo, env=env, check=True, capture_output=True)
    n, total = _select(db, sample)
    t0 = time.time()
    for stage, tests in (("kernel tests", fast), ("system subset", slow)):
        outcome, out = _run(_pytest(tests), repo, env, 20 * slow_timeout)
        if outcome != "survived":
            return f"{name}: the unmutated {stage} fail(s), no score\n{out}"
    t_base = time.time() - t0
    subprocess.run(["nice", "-n", "10", "cosmic-ray", "exec", str(cfg), str(db)], cwd=repo, env=env, check=True,
                   capture_output=True)
    t1 = time.time()
    rejudge(name, slow_timeout)
    return (f"{name}: {n} of {total} mutants (baselines {t_base:.0f} s), stage 1 {t1 - t0 - t_base:.0f} s, "
            f"stage 2 {time.time() - t1:.0f} s\n" + report(name))


def _stage1(con):
    rows = con.execute("select r.job_id, r.test_outcome, r.worker_outcome, r.diff, s.start_pos_row, s.operator_name, "
                       "s.occurrence from work_results r join mutation_specs s on r.job_id = s.job_id").fetchall()
    return [(j, (t or "").lower(), (w or "").lower(), diff, line, op, occ) for j, t, w, diff, line, op, occ in rows]


def rejudge(name: str, timeout: float) -> None:
    """Stage 2: each stage-1 survivor applied to the copy, judged by the system subset, the file restored."""
    module, slow = MODULES[name]
    base = WORK / name
    repo, db = base / "repo", base / "session.sqlite"
    con = sqlite3.connect(db)
    con.execute("create table if not exists slow_results (job_id varchar primary key, outcome varchar)")
    done = {j for (j,) in con.execute("select job_id from slow_results")}
    original = (REPO / module).read_bytes()
    env = _env(repo)
    try:
        for j, t, w, _diff, _line, op, occ in _stage1(con):
            if t != "survived" or w == "timeout" or j in done:
                continue
            (repo / module).write_bytes(original)
            subprocess.run(["cosmic-ray", "apply", module, op, str(occ)], cwd=repo, env=env, check=True,
                           capture_output=True)
            outcome, _ = _run(_pytest(slow), repo, env, timeout)
            con.execute("insert into slow_results values (?, ?)", (j, outcome))
            con.commit()
    finally:
        (repo / module).write_bytes(original)
        con.close()


def report(name: str) -> str:
    db = WORK / name / "session.sqlite"
    if not db.exists():
        return f"{name}: not run"
    con = sqlite3.connect(db)
    rows = _stage1(con)
    try:
        slow = dict(con.execute("select job_id, outcome from slow_results"))
    except sqlite3.OperationalError:
        slow = {}
    pending = con.execute("select count(*) from work_items where job_id not in (select job_id from work_results)"
                          ).fetchone()[0]
    fast_killed = sum(1 for _, t, w, *_ in rows if t == "killed" or w == "timeout")
    first = [r for r in rows if r[1] == "survived" and r[2] != "timeout"]
    slow_killed = sum(1 for r in first if slow.get(r[0]) in ("killed", "timeout"))
    unjudged = sum(1 for r in first if r[0] not in slow)
    survived = [(line, op, diff) for j, _t, _w, diff, line, op, _o in first if slow.get(j) == "survived"]
    incompetent = sum(1 for _, t, *_ in rows if t == "incompetent")
    killed = fast_killed + slow_killed
    judged = killed + len(survived)
    score = killed / judged if judged else float("nan")
    err = math.sqrt(score * (1 - score) / judged) if judged else float("nan")
    with open(WORK / name / "survivors.txt", "w") as f:
        for line, op, diff in sorted(survived):
            f.write(f"--- {MODULES[name][0]}:{line} {op}\n{diff}\n")
    return (f"{name:14s} {MODULES[name][0]:30s} killed {killed:4d} / {judged:4d} = {100 * score:5.1f} % "
            f"(+- {100 * err:.1f}; kernel tests {fast_killed}, system subset {slow_killed}), survived {len(survived)}, "
            f"incompetent {incompetent}, pending {pending + unjudged}; survivors in {WORK / name / 'survivors.txt'}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("run", "rejudge", "report"))
    ap.add_argument("modules", nargs="*", metavar="MODULE")
    ap.add_argument("--sample", type=int, default=None, help="mutants per module (seeded); default all")
    ap.add_argument("--jobs", type=int, default=2, choices=(1, 2), help="modules at a time (2 cores: at most 2)")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per mutant's kernel tests (then killed)")
    ap.add_argument("--slow-timeout", type=float, default=300.0, help="seconds per mutant's system subset")
    args = ap.parse_args(argv)
    unknown = [m for m in args.modules if m not in MODULES]
    if unknown:
        raise SystemExit(f"mutation: unknown module(s) {unknown}; allowed: {', '.join(MODULES)}")
    args.modules = args.modules or list(MODULES)
    if shutil.which("cosmic-ray") is None:
        raise SystemExit("mutation: cosmic-ray is not installed (pip install -e .[mutation])")
    if args.action == "report":
        for name in args.modules:
            print(report(name))
        return
    if args.action == "rejudge":
        for name in args.modules:
            rejudge(name, args.slow_timeout)
            print(report(name), flush=True)
        return
    with ThreadPoolExecutor(args.jobs) as pool:
        for text in pool.map(lambda m: run_module(m, args.sample, args.timeout, args.slow_timeout), args.modules):
            print(text, flush=True)


if __name__ == "__main__":
    main()
