"""A study of 10^6 points through the real `study` command (issue #28): its points are made as
they are handed out and its table is written in chunks from the point files, so the listing
streams, the first point runs while the rest are still unmade, and the coordinator's memory
does not grow with the count.  How fast it starts is measured by scripts/bench_study_start.py,
not here; here: that it does start, within a bound on memory, and that a stopped and resumed
study's table has every finished point once, in order, and nothing that is not the study's."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest

from tests.studies.test_studies import write_study
from tests.support.paths import REPO

# 100 x 100 x 100 points of the SDOF gear pair, each a short run
MILLION = """
[sweep]
"src.f1" = {lin = [2000.0, 6000.0], n = 100}
"mesh.zeta" = {lin = [0.02, 0.1], n = 100}
"src.A1" = {lin = [10.0, 30.0], n = 100}
[run]
stop = 2e-5
[metrics]
keep = ["mesh.x.amp"]
"""
RSS_LIMIT_KB = 300 * 1024


def _study(*args, **kw):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.Popen([sys.executable, "-m", "systems.commands.study", *map(str, args)], cwd=REPO, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _peak_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmHWM"))


def test_a_million_points_list_as_they_are_made(tmp_path):
    path = write_study(tmp_path, MILLION, "million")
    proc = _study(path, "--list")
    lines = [proc.stdout.readline() for _ in range(3)]
    peak = _peak_kb(proc.pid)
    proc.kill()
    proc.communicate()
    assert [int(line.split()[0]) for line in lines] == [0, 1, 2]
    assert "'src.A1': 10.0" in lines[0] and "'src.A1': 10.20202" in lines[1]
    assert peak < RSS_LIMIT_KB, peak


@pytest.mark.slow
def test_a_million_point_study_starts_stops_and_resumes_within_bounded_memory(tmp_path):
    path, out = write_study(tmp_path, MILLION, "million"), tmp_path / "out"
    # a point file of another study in the same folder: never in this study's table
    (out / "points").mkdir(parents=True)
    stale = {"key": "0" * 20, "index": 0, "status": "ok", "metrics": {"mesh.x.amp": -1.0}, "values": {}}
    (out / "points" / f"{stale['key']}.json").write_text(json.dumps(stale))
    for run in range(2):
        proc = _study(path, "--out", out, "--workers", "2", "--no-progress")
        t0, before = time.monotonic(), len(list((out / "points").glob("*.json")))
        while len(list((out / "points").glob("*.json"))) < before + 6:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() - t0 < 300, "no point finished"  # a hang guard, not a speed test
            time.sleep(0.05)
        peak = _peak_kb(proc.pid)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 130, err
        assert peak < RSS_LIMIT_KB, peak
        assert f"1000000 points, {before - 1} finished before" in err
        files = [json.loads(p.read_text()) for p in (out / "points").glob("*.json")]
        rows = pq.read_table(out / "results.parquet").to_pylist()
        mine = sorted(f["index"] for f in files if f["key"] != stale["key"])
        assert [r["point"] for r in rows] == mine == list(range(len(mine)))  # in order, once each, no stale row
        assert all(r["status"] == "ok" and r["mesh.x.amp"] > 0 for r in rows)
        assert pq.read_table(out / "results.parquet").schema.metadata[b"points"] == b"1000000"
