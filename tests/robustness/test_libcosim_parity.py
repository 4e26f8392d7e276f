"""The libcosim engine at parity with ours, through the `run` command (each case its own process):
an FMU error stops the run with a named error and exit 1 (not exit 0 with frozen rows); an
initialization error (libcosim's uncaught cosim::error, SIGABRT) ends its child process, never
the command: exit 1, named, error.txt; an integer literal for a Real parameter is accepted."""
from __future__ import annotations

import json

import numpy as np

from tests.support.robustness import PAIR


def test_libcosim_failures_are_named(tmp_path, run_cases, fmu_dir):
    (tmp_path / "init.toml").write_text(
        PAIR.replace("params = { J = 2e-3 }", f'params = {{ J = -1.0 }}\nfmu = "{fmu_dir}/Inertia.fmu"'))
    (tmp_path / "blow.toml").write_text(PAIR.replace("c = 4e4", "c = 1e300").replace("output_interval = 1e-4", ""))
    common = ["--engine", "libcosim", "--fmus", fmu_dir, "--no-plots", "--no-progress"]
    init, blow, typed = run_cases([
        (["--system", "init.toml", "--out", "init"] + common, tmp_path),
        (["--system", "blow.toml", "--out", "blow"] + common, tmp_path),
        (["driveline", "--set", "H2=2", "--set", "step=1e-5", "--stop", "0.002", "--out", "typed"] + common,
         tmp_path)])
    assert init["rc"] == 1, init
    assert "libcosim was killed by SIGABRT" in init["err"] and "parameter J = -1.0 is out of range" in init["err"]
    assert "parameter J = -1.0" in (tmp_path / "init" / "error.txt").read_text()
    assert blow["rc"] == 1, blow
    assert "libcosim: the step from t = 1e-05 s failed" in blow["err"] and "SpringDamper 'spring'" in blow["err"]
    assert "Traceback" not in blow["err"] and len(blow["err"].strip().splitlines()) == 1
    kept = np.loadtxt(tmp_path / "blow" / "results.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(kept) == 1 and np.isfinite(kept).all()  # the row before the failure, none after it
    assert typed["rc"] == 0, typed
    metrics = json.loads((tmp_path / "typed" / "metrics.json").read_text())
    assert metrics["engine"] == "libcosim" and metrics["stop_s"] == 0.002
    assert np.isfinite(metrics["metrics"]["RI"])
