"""Running a seed report script on tiny study files, the way a user runs it (`--run`, a process of
its own), for the tests of tests/reports."""
from __future__ import annotations

import os
import subprocess
import sys

from tests.support.paths import REPO


def run_report(seed: str, tiny: dict, tmp_path):
    """scripts/report_<seed>.py --run over the study files `tiny` ({stem: TOML text}) written to
    tmp_path/studies; (the report's text, the data folder it wrote its tables to)."""
    studies = tmp_path / "studies"
    studies.mkdir()
    for stem, text in tiny.items():  # a stem "fits/x": a fit file, which the report runs with run_fits
        (studies / f"{stem}.toml").parent.mkdir(parents=True, exist_ok=True)
        (studies / f"{stem}.toml").write_text(text)
    data, out = tmp_path / "data", tmp_path / "doc" / f"{seed}.md"
    subprocess.run([sys.executable, str(REPO / "scripts" / f"report_{seed}.py"), "--run", "--studies", str(studies),
                    "--data", str(data), "--out", str(out), "--runs", str(tmp_path / "runs"),
                    # one worker: two would double the worker start-ups (about 1.5 s of CPU each) for
                    # points of 10 ms; the study layer's pools are tested in tests/studies
                    "--workers", "1"], cwd=tmp_path,
                   env=dict(os.environ, PYTHONPATH=str(REPO)), check=True, capture_output=True, text=True, timeout=300)
    return out.read_text(), data
