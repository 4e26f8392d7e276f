"""The compiled FMU master (C communication loop over the FMUs' own function pointers) makes the
Python master's FMI calls in the same order, so its results are the Python master's bit for
bit: for our FMUs on every topology, with another tool's C FMU swapped in, and on failure."""
from __future__ import annotations

import numpy as np
import pytest

from systems.results import Results
from systems.engines.cosim import run_cosim
from systems.engines.protocol import RunFailed
from systems.engines.fmu_master import run_fmu_compiled
from systems.model import System
from systems.topologies import antibacklash, driveline, powersplit
from tests.support.paths import REPO


def _same(a, b, bonds=True):
    assert np.array_equal(a.time, b.time)
    for name in b.names:
        assert np.array_equal(a[name], b[name]), name
    if bonds:
        assert a.meta["bonds"] == b.meta["bonds"]


@pytest.mark.parametrize("system", [driveline.build(stop=0.03), antibacklash.build(stop=0.003),
                                    powersplit.build(stop=0.005)], ids=["driveline", "antibacklash", "powersplit"])
def test_equals_the_python_master_bit_for_bit(system, fmu_dir, tmp_path):
    c = run_fmu_compiled(system, fmu_dir, csv_path=tmp_path / "results.csv")
    _same(c, run_cosim(system, fmu_dir))
    on_disk = Results.read(tmp_path / "results.csv")
    assert np.array_equal(on_disk["mesh.x" if "mesh.x" in on_disk else system.record[0]],
                          c["mesh.x" if "mesh.x" in on_disk else system.record[0]])
    assert c.meta["engine"] == "fmu-compiled"


def test_with_a_foreign_c_fmu_swapped_in(fmu_dir, foreign_fmu, pair_system):
    swapped = pair_system(spring={
        "type": "SpringDamper", "fmu": str(foreign_fmu), "params": {"c": 4e4, "d": 0.3},
        "map": {"c": "stiffness", "d": "damping", "phi_rel0": "angleOffset", "phi_a": "angleA", "w_a": "speedA",
                "phi_b": "angleB", "w_b": "speedB", "tau_a": "torqueA", "tau_b": "torqueB", "tau": "springTorque"}})
    _same(run_fmu_compiled(swapped, fmu_dir), run_cosim(swapped, fmu_dir))


def test_a_failure_names_the_block_and_keeps_the_rows(fmu_dir, tmp_path, overflow_system):
    s = overflow_system
    errors = []
    for run in (run_fmu_compiled, run_cosim):
        with pytest.raises(RunFailed) as info:
            run(s, fmu_dir, csv_path=tmp_path / f"{run.__name__}.csv")
        errors.append(info.value)
    assert str(errors[0].cause) == str(errors[1].cause)  # same block, variable, time and message
    assert "block 'src'" in str(errors[0]) and "t = 1.798" in str(errors[0])
    _same(errors[0].results, errors[1].results, bonds=False)  # the rows kept up to the failure


def test_the_cli_runs_a_system_with_a_foreign_fmu_in_the_fmu_master(fmu_dir, foreign_fmu, pair_system, tmp_path):
    import json
    import subprocess
    import sys

    s = pair_system(spring={"type": "SpringDamper", "fmu": str(foreign_fmu), "params": {"c": 4e4},
                            "map": {"c": "stiffness", "d": "damping", "phi_rel0": "angleOffset", "phi_a": "angleA",
                                    "w_a": "speedA", "phi_b": "angleB", "w_b": "speedB", "tau_a": "torqueA",
                                    "tau_b": "torqueB", "tau": "springTorque"}})
    path = s.to_toml(tmp_path / "pair.toml")
    proc = subprocess.run([sys.executable, "-m", "systems", "--system", str(path), "--fmus", str(fmu_dir),
                           "--out", str(tmp_path / "run"), "--no-progress", "--stop", "0.01"], capture_output=True,
                          text=True, cwd=REPO, timeout=300)
    assert proc.returncode == 0, proc.stderr
    notes = [line for line in proc.stderr.splitlines() if line.startswith("engine:")]
    assert len(notes) == 1 and "spring" in notes[0] and "another tool's FMU" in notes[0]
    assert json.loads((tmp_path / "run" / "metrics.json").read_text())["engine"] == "fmu-compiled"


def test_one_output_feeding_several_inputs_of_one_block(fmu_dir):
    """A source's torque on all six inputs of one inertia: one setReal of six values from one read."""
    s = System("fanout", {"src": {"type": "TorqueSource", "params": {"tau0": 0.5, "A1": 0.1, "f1": 20.0}},
                          "J": {"type": "Inertia", "params": {"J": 2e-3}}},
               [f"src.tau -> J.tau_{x}" for x in "abcdef"], record=["J.w", "J.a"], step=1e-4, stop=0.05)
    c = run_fmu_compiled(s, fmu_dir)
    _same(c, run_cosim(s, fmu_dir))
    assert c["J.a"][1] == pytest.approx(6 * (0.5 + 0.1 * np.sin(2 * np.pi * 20.0 * 1e-4)) / 2e-3, rel=1e-12)
