"""Run folders: two `run` commands started at the same instant get a folder each with readable
results; a system's name cannot put its folder outside runs/."""
from __future__ import annotations

import subprocess
import sys

import numpy as np

from tests.support.robustness import PAIR, REPO
from systems.commands.runfolder import new_folder, safe_name


def test_same_second_gives_distinct_folders(tmp_path):
    made = [new_folder(tmp_path, "pair") for _ in range(3)]  # well within one second
    assert len({p.name for p in made}) == 3 and all(p.parent == tmp_path for p in made)
    assert made[1].name == made[0].name + "-2"


def test_names_cannot_leave_runs(tmp_path):
    for hostile in ("../../x", "/etc/passwd", "..", "a/../../b", "x\x00y", "", " ", "é" * 200):
        name = safe_name(hostile)
        assert "/" not in name and not name.startswith(".") and 0 < len(name) <= 80
        out = new_folder(tmp_path / "runs", hostile)
        assert out.parent == tmp_path / "runs"


def test_two_runs_at_the_same_instant(tmp_path, child_env):
    """Two real processes released together, no --out, a hostile system name: two folders under
    runs/, each with its own whole results.csv."""
    (tmp_path / "pair.toml").write_text(PAIR.replace('name = "pair"', 'name = "../../escaped"'))
    cmd = [sys.executable, "-m", "systems", "--system", "pair.toml", "--engine", "compiled", "--no-plots",
           "--no-progress"]
    procs = [subprocess.Popen(cmd, cwd=tmp_path, env=child_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    folders = sorted((tmp_path / "runs").iterdir())
    assert len(folders) == 2 and all(f.name.startswith("escaped-") for f in folders), folders
    for f in folders:
        data = np.loadtxt(f / "results.csv", delimiter=",", skiprows=1)
        assert data.shape == (101, 5) and np.all(np.diff(data[:, 0]) > 0)
    assert not (tmp_path.parent / "escaped").exists() and not (REPO.parent / "escaped").exists()
