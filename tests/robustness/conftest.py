"""The robustness suite: each case runs in a process of its own and is judged by its outcome
class: the exit code, the named error text, the files kept (and nothing left in the temp dir)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support.robustness import PAIR, REPO


def env(tmp, **extra):
    """The child's environment: this checkout first on the path, its own temp dir and runs/."""
    e = dict(os.environ, PYTHONPATH=str(REPO), TMPDIR=str(tmp / "tmp"), BACKLASH_RUNS=str(tmp / "runs"))
    (tmp / "tmp").mkdir(exist_ok=True)
    e.update(extra)
    return e


@pytest.fixture
def pair_toml(tmp_path):
    def make(text=PAIR, name="pair.toml"):
        p = tmp_path / name
        p.write_text(text)
        return p
    return make


@pytest.fixture
def child_env(tmp_path):
    return lambda **extra: env(tmp_path, **extra)


@pytest.fixture
def run_cases(tmp_path):
    """run_cases([(argv, cwd), ...], command="run") -> [{rc, out, err}], every case in its own forked
    process (command: run, modes or study)."""
    def run(cases, command="run"):
        spec = tmp_path / "cases.json"
        spec.write_text(json.dumps([{"argv": [str(a) for a in argv], "cwd": str(cwd), "command": command}
                                    for argv, cwd in cases]))
        proc = subprocess.run([sys.executable, str(Path(__file__).parent / "forkrun.py"), str(spec)],
                              capture_output=True, text=True, timeout=600, cwd=REPO, env=env(tmp_path))
        assert proc.returncode == 0, proc.stderr
        return json.loads(proc.stdout.strip().splitlines()[-1])
    return run
