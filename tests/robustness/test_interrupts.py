"""SIGINT, SIGTERM and SIGHUP (the terminal closed) during a run, for every engine that loops in chunks or steps (compiled,
fmu (the C master), fmpy, libcosim in its child process): exit 130, the rows up to the interruption readable in results.csv,
error.txt and metrics.json beside them, the message says where, and the temp dir is left empty
(the FMUs' unpacked folders removed), also after a second signal during the cleanup."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from tests.support.robustness import PAIR


def _rows(path):
    try:
        return path.read_text().count("\n") - 1
    except FileNotFoundError:
        return 0


@pytest.mark.parametrize("engine, signals", [
    ("compiled", [signal.SIGINT]), ("compiled", [signal.SIGTERM]), ("fmu", [signal.SIGTERM]),
    ("fmu", [signal.SIGINT, signal.SIGINT]), ("fmpy", [signal.SIGINT, signal.SIGINT]), ("fmpy", [signal.SIGTERM]),
    ("libcosim", [signal.SIGINT]), ("compiled", [signal.SIGHUP]), ("fmu", [signal.SIGHUP])])
@pytest.mark.slow
def test_interrupt_keeps_the_rows(tmp_path, child_env, fmu_dir, engine, signals):
    (tmp_path / "pair.toml").write_text(PAIR.replace("stop = 0.01", "stop = 1000.0"))
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "systems", "--system", "pair.toml", "--engine", engine, "--out",
                             str(out), "--fmus", str(fmu_dir), "--no-progress", "--no-plots"], cwd=tmp_path,
                            env=child_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while _rows(out / "results.csv") < 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    for s in signals:
        proc.send_signal(s)
        time.sleep(0.02)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert f"the results up to the interruption" in err and str(out) in err and "Traceback" not in err, err
    data = np.loadtxt(out / "results.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(data) >= 2 and np.isfinite(data).all() and np.all(np.diff(data[:, 0]) > 0)
    assert (out / "error.txt").read_text().startswith("interrupted at t = ")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["stop_s"] == pytest.approx(data[-1, 0]) and metrics["stop_s"] < 1000.0
    assert list((tmp_path / "tmp").iterdir()) == []  # no unpacked FMU left behind


@pytest.mark.slow
def test_the_temp_folder_of_a_killed_run_goes_with_the_next_command(tmp_path, child_env, fmu_dir):
    """SIGKILL cannot be handled: the run's temp folder (the FMUs fmpy unpacked) stays, named with
    its pid; the next command removes it, and leaves a live command's folder alone."""
    (tmp_path / "pair.toml").write_text(PAIR.replace("stop = 0.01", "stop = 1000.0"))
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "systems", "--system", "pair.toml", "--engine", "fmpy", "--out",
                             str(out), "--fmus", str(fmu_dir), "--no-progress", "--no-plots"], cwd=tmp_path,
                            env=child_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while _rows(out / "results.csv") < 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    left = list((tmp_path / "tmp").iterdir())
    assert [d.name.startswith(f"backlash-run-{proc.pid}-") for d in left] == [True], left
    live = tmp_path / "tmp" / f"backlash-run-{1}-keep"  # pid 1 is alive: not ours to remove
    live.mkdir()
    r = subprocess.run([sys.executable, "-m", "systems", "driveline", "--list"], cwd=tmp_path, env=child_env(),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert list((tmp_path / "tmp").iterdir()) == [live]
