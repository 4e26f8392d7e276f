"""Studies (systems/studies): the same table from local workers and from a Dask cluster, kill and
resume of the real `study` command, failed and timed-out points recorded while the rest finish,
and a continuation sweep that reproduces the jump of a preloaded gear pair with backlash.

Every study here runs studies/systems/sdof_backlash.toml: the single-degree-of-freedom gear pair
of Kahraman & Singh (J. Sound Vib. 142(1), 1990, 49-75) that seed 001 builds on, with
m_e x'' + c x' + k f(x) = F_m + F_a sin(2 pi f t) for its transmission error x (the file's
comment derives m_e, F_m, F_a from the blocks).  While the teeth stay in contact it is linear, so
its amplitude is known in closed form; that is the physics the tables are checked against.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import pytest

from systems.studies import StudyError, load, parse, run_study
from systems.studies.points import expand
from tests.support.paths import REPO

ROOT = REPO
SDOF = ROOT / "studies" / "systems" / "sdof_backlash.toml"
# the oscillator's numbers, from the blocks of SDOF (its header derives them)
K, M_E, ZETA, F_M, F_A, B = 2e8, 0.2, 0.05, 1000.0, 200.0, 5e-5
DELTA = F_M / K                                  # static deflection, 5 um
F_N = math.sqrt(K / M_E) / (2 * math.pi)         # 5032.9 Hz


def linear_amplitude(f):
    """Steady amplitude of x while the teeth never separate: (F_a/k) / |1 - r^2 + 2 i zeta r|."""
    r = f / F_N
    return F_A / K / math.sqrt((1 - r * r) ** 2 + (2 * ZETA * r) ** 2)


def write_study(tmp_path, text, name="s"):
    path = tmp_path / f"{name}.toml"
    path.write_text(f'name = "{name}"\nsystem = "{SDOF}"\n' + text)
    return path


@pytest.fixture(scope="module")
def warm():
    """The system's compiled loop in the disk cache before any worker starts, so that the
    workers load it (well under a second) instead of compiling it side by side, and a point's
    time limit never includes a compile."""
    from systems.studies.runner import run_point

    study = parse({"system": str(SDOF), "run": {"stop": 1e-4}})
    p = expand(study)[0]
    outcome, _ = run_point({"system": p.system, "base_dir": p.base_dir, "engine": p.engine}, None, None)
    assert outcome["status"] == "ok", outcome["error"]


SMALL = """
[sweep]
"src.f1" = [2000.0, 3000.0, 6000.0, 7000.0]
[run]
stop = 0.01
settle = 0.005
[metrics]
keep = ["mesh.x.amp", "mesh.x.min"]
"""

VOLATILE = ("wall_s", "timing", "finished_at", "host", "git")


@pytest.mark.slow
def test_local_workers_and_dask_give_the_same_table(tmp_path, warm, monkeypatch):
    path = write_study(tmp_path, SMALL)
    local = run_study(load(path), out=tmp_path / "local", workers=2, progress=False)
    assert local.counts == {"ok": 4, "failed": 0, "timeout": 0}
    # each point file says what its loop cost inside its wall time (scripts/benchmark.py's study figure)
    for f in (tmp_path / "local" / "points").glob("*.json"):
        rec = json.loads(f.read_text())
        assert 0.0 < rec["timing"]["loop_cpu_s"] < rec["wall_s"] and rec["timing"]["compile_s"] >= 0.0
    # physics: outside the band where an impacting motion coexists, the only motion is the linear one
    for row in local.rows:
        assert row["mesh.x.amp"] == pytest.approx(linear_amplitude(row["src.f1"]), rel=1e-2)
        assert row["mesh.x.min"] > B / 2  # never left the drive flank

    from distributed import Client, LocalCluster

    monkeypatch.setenv("PYTHONPATH", str(ROOT))  # the cluster's processes import this checkout's systems/
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as client:
        dask = run_study(load(path), out=tmp_path / "dask", scheduler=client, progress=False)
    assert len(dask.rows) == 4
    strip = [{k: v for k, v in r.items() if k not in VOLATILE} for r in local.rows]
    assert strip == [{k: v for k, v in r.items() if k not in VOLATILE} for r in dask.rows]

    import pyarrow.parquet as pq

    table = pq.read_table(local.table)
    assert table.column("mesh.x.amp").to_pylist() == [r["mesh.x.amp"] for r in local.rows]
    assert json.loads(table.schema.metadata[b"study"]) == "s"
    assert (tmp_path / "local" / "results.csv").read_text().splitlines()[0].startswith('"point","src.f1"')


@pytest.mark.slow
def test_failed_and_timed_out_points_are_recorded_and_the_rest_finish(tmp_path, warm):
    path = write_study(tmp_path, """
[run]
stop = 0.004
timeout = 5
[metrics]
keep = ["mesh.x.amp"]
[[points]]
"pinion.J" = 1e-3
[[points]]
"pinion.J" = -1.0           # not a valid inertia: the point fails validation
[[points]]
"pinion.J" = 1e-3
stop = 1e4                  # 5e9 steps: killed at the time limit
output_interval = 1.0
[[points]]
"pinion.J" = 2e-3
""")
    res = run_study(load(path), out=tmp_path / "out", workers=1, progress=False)
    status = [r["status"] for r in res.rows]
    assert status == ["ok", "failed", "timeout", "ok"]
    assert "pinion" in res.rows[1]["error"] and "J" in res.rows[1]["error"]
    assert "timeout" in res.rows[2]["error"]
    assert res.rows[3]["mesh.x.amp"] > 0  # ran in the worker that replaced the killed one
    # a second run keeps all four (failed points are results) and runs nothing
    again = run_study(load(path), out=tmp_path / "out", workers=1, progress=False)
    assert (again.ran, again.reused) == (0, 4)


KILL = """
[sweep]
"src.f1" = [2000.0, 2200.0, 2400.0, 2600.0, 2800.0, 3000.0]
[run]
stop = 2.0
output_interval = 1e-5         # 33 samples a period or more: max - min within 0.5 %
[metrics]
keep = ["mesh.x.amp"]
"""


def _start(path, out):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "systems.commands.study", str(path), "--workers", "1", "--out",
                             str(out), "--no-progress"], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_for_points(folder, n, proc, limit=120.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        if len(list((folder / "points").glob("*.json"))) >= n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.01)
    raise AssertionError("no point finished")


def _files(folder):
    return {p.name: p.read_bytes() for p in (folder / "points").glob("*.json")}


@pytest.mark.slow
def test_killed_study_resumes_without_recomputing(tmp_path, warm):
    path, out = write_study(tmp_path, KILL, "kill"), tmp_path / "out"
    proc = _start(path, out)
    _wait_for_points(out, 1, proc)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    before = _files(out)
    assert 1 <= len(before) < 6
    assert not list((out / "points").glob(".*tmp"))  # every point file whole, or absent

    # SIGINT: stops handing out points, keeps what finished, says how to resume, exits 130
    proc = _start(path, out)
    _wait_for_points(out, len(before) + 1, proc)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "resume with: study" in stderr
    middle = _files(out)
    assert len(middle) < 6 and all(middle[k] == v for k, v in before.items())

    proc = _start(path, out)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert f"{len(middle)} finished before, {6 - len(middle)} to run" in stderr
    after = _files(out)
    assert len(after) == 6 and all(after[k] == v for k, v in middle.items())  # not recomputed

    import pyarrow.parquet as pq

    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["src.f1"] for r in rows] == [2000.0, 2200.0, 2400.0, 2600.0, 2800.0, 3000.0]
    assert {r["status"] for r in rows} == {"ok"}
    for r in rows:
        assert r["mesh.x.amp"] == pytest.approx(linear_amplitude(r["src.f1"]), rel=1e-2)


def test_continuation_sweep_reproduces_the_jump_on_both_branches(tmp_path, warm):
    """studies/jump_sdof.toml: 2-6 kHz in 200 Hz steps, up then down.  The jump is known: the
    no-impact (linear) motion exists while its amplitude stays below the static deflection,
    i.e. up to r_1 with (1 - r_1^2)^2 + (2 zeta r_1)^2 = (F_a/F_m)^2, r_1 = 0.9065, 4562 Hz; swept
    up, the response follows it to there and jumps onto the impacting branch.  That branch bends
    to lower frequencies (the softening of contact loss, Kahraman & Singh 1990 Fig. 5-7), so swept
    down, the response stays on it far below r_1 (here to 2600 Hz, where it reaches the back
    flank) before it jumps down.  Between the two jumps the branches differ; outside they agree."""
    res = run_study(load(ROOT / "studies" / "jump_sdof.toml"), out=tmp_path / "jump", workers=1, progress=False)
    assert res.counts["ok"] == 42
    up = {r["src.f1"]: r for r in res.rows if r["branch"] == "up"}
    down = {r["src.f1"]: r for r in res.rows if r["branch"] == "down"}
    assert [r["branch"] for r in res.rows] == ["up"] * 21 + ["down"] * 21
    # the table says where each point's run started: the line's first from rest, the rest carried on
    assert res.rows[0]["started_from"] == "rest" and {r["started_from"] for r in res.rows[1:]} == {"carried"}

    u = (2 - 4 * ZETA**2 - math.sqrt((2 - 4 * ZETA**2) ** 2 - 4 * (1 - (F_A / F_M) ** 2))) / 2
    f1 = math.sqrt(u) * F_N
    assert 4400.0 < f1 < 4600.0
    separated = lambda r: r["mesh.x.min"] < B / 2  # noqa: E731 - the teeth left the drive flank
    jump_up = min(f for f, r in up.items() if separated(r))
    assert jump_up == 4600.0  # the first point past r_1
    band = [f for f in up if 2600.0 <= f <= 4400.0]
    for f in band:
        assert not separated(up[f])
        assert up[f]["mesh.x.amp"] == pytest.approx(linear_amplitude(f), rel=1e-2)
        assert separated(down[f]) and down[f]["mesh.x.amp"] > 2.0 * up[f]["mesh.x.amp"]
    for f in [f for f in up if f not in band]:
        assert down[f]["mesh.x.amp"] == pytest.approx(up[f]["mesh.x.amp"], rel=1e-3)

    # resume a line in the middle: the end state stored with each point carries it on exactly
    points = sorted((out_ := tmp_path / "jump" / "points").glob("*.json"))
    later = [p for p in points if json.loads(p.read_text())["pos"] >= 30]
    for p in later:
        p.unlink()
    again = run_study(load(ROOT / "studies" / "jump_sdof.toml"), out=tmp_path / "jump", workers=1, progress=False)
    assert (again.ran, again.reused) == (len(later), 42 - len(later))
    strip = lambda rows: [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]  # noqa: E731
    assert strip(again.rows) == strip(res.rows)
    assert out_.exists()


def test_point_keys_follow_what_defines_a_point(tmp_path):
    base = write_study(tmp_path, SMALL)
    keys = [p.key for p in expand(load(base))]
    assert len(set(keys)) == 4
    assert keys == [p.key for p in expand(load(base))]
    changed = write_study(tmp_path, SMALL.replace("stop = 0.01", "stop = 0.02"), "s2")
    fixed = write_study(tmp_path, SMALL + '[fixed]\n"mesh.b" = 6e-5\n', "s3")
    assert not set(keys) & {p.key for p in expand(load(changed))}
    assert not set(keys) & {p.key for p in expand(load(fixed))}


def test_study_files_that_would_lose_points_are_refused_as_a_whole():
    """Each of these used to run and drop rows without a word (issue #28): a value twice on an
    axis gave two points one key, a NaN never equals itself, and a [fixed] value also swept was
    overridden.  Every problem is named in one refusal, before anything runs."""
    with pytest.raises(StudyError) as e:
        parse({"topology": "driveline", "sweep": {"k1": [0.5, 0.5, 1.0], "H1": [0.1, float("nan")],
                                                  "backlash": {"values": [80.0, 80.0], "unit": "um"}},
               "fixed": {"k1": 2.0}})
    text = "\n".join(e.value.lines())
    assert "sweep k1: the value(s) 0.5 appear more than once" in text
    assert "sweep H1: nan is not a finite number" in text
    assert "sweep backlash: the value(s) 80.0 appear more than once" in text  # compared in SI, named as given
    assert "fixed: k1 also swept" in text
    with pytest.raises(StudyError, match="fixed: gear also swept"):
        parse({"topology": "driveline", "points": [{"gear": 2}], "fixed": {"gear": 3}})
    # two names for one parameter: the topology's k1 is clutch.k1, and the block name would win
    with pytest.raises(StudyError) as e:
        expand(parse({"topology": "driveline", "sweep": {"k1": [0.5, 1.0], "clutch.k1": [2.0, 3.0]}}))
    assert "k1 [sweep] and clutch.k1 [sweep] name one parameter" in str(e.value)
    with pytest.raises(StudyError, match=r"k1 \[fixed\] and clutch.k1 \[sweep\] name one parameter"):
        expand(parse({"topology": "driveline", "fixed": {"k1": 2.0}, "sweep": {"clutch.k1": [2.0, 3.0]}}))
    # a topology parameter that moves more than the block parameter also named still runs its values
    assert len(expand(parse({"topology": "driveline", "sweep": {"gear": [3, 4]}, "fixed": {"mesh.b": 6e-5}}))) == 2
    # distinct values that only look alike stay distinct
    assert len(parse({"topology": "driveline", "sweep": {"k1": [0.5, 0.5000000001]}}).combinations()) == 2


def test_study_file_errors_name_the_problem(tmp_path):
    bad = write_study(tmp_path, '[sweep]\n"mesh.bb" = [1.0]\n"nosuch.J" = [1.0]\n')
    with pytest.raises(StudyError) as e:
        expand(load(bad))
    assert "'mesh.bb'" in str(e.value) and "no block 'nosuch'" in str(e.value)
    with pytest.raises(StudyError, match="log range needs positive ends"):
        parse({"topology": "driveline", "sweep": {"k1": {"log": [0.0, 1.0], "n": 3}}})
    with pytest.raises(StudyError, match="k9.*not a parameter of topology 'driveline'"):
        expand(parse({"topology": "driveline", "sweep": {"k9": [1.0]}}))
    grid = parse({"topology": "driveline", "sweep": {"gear": [1, 2], "k1": {"lin": [1.0, 2.0], "n": 3},
                                                     "H1": [0.0, 0.1, 0.2], "zip": [["k1", "H1"]]}})
    assert [(c["gear"], c["k1"], c["H1"]) for c in grid.combinations()] == [
        (1, 1.0, 0.0), (1, 1.5, 0.1), (1, 2.0, 0.2), (2, 1.0, 0.0), (2, 1.5, 0.1), (2, 2.0, 0.2)]
