"""The early-return master (systems.engines.early) over the FMI 3.0 native FMUs: without early
return it is the fixed-step master, bit for bit (the same calls as run_cosim over the Python
FMUs); with it, its steps land on the gear mesh's contact onsets and separations, the first
onset of the driveline case of docs/convergence.md falls within 1e-7 s of the event-located
monolithic reference at four times the default step, and every landed onset is where the mesh
changed side."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from systems.engines.cosim import run_cosim
from systems.engines.early import run_early
from systems.engines.monolithic import run_monolithic
from systems.topologies import driveline
from tests.support.paths import REPO


def test_without_early_return_it_is_the_fixed_step_master_bit_for_bit(native3_dir, fmu_dir):
    s = driveline.build(stop=0.03, step=2e-5)
    s.output_interval = 2e-5
    s.record = ["mesh.x", "gear.w", "shaft.w", "clutch.tau"]
    a, b = run_early(s, native3_dir, early=False), run_cosim(s, fmu_dir)
    assert a.meta["steps"] == 1500 and a.meta["early_returns"] == 0
    for n in s.record:
        assert np.array_equal(a[n], b[n]), n
    assert a.meta["bonds"] == b.meta["bonds"]  # the energies summed over the same steps, to the bit


@pytest.mark.slow
def test_steps_land_on_the_contact_onsets(native3_dir):
    s = driveline.build(stop=0.03, step=2e-5, T_amp=1.5)
    s.record = ["mesh.x", "mesh.side"]
    res = run_early(s, native3_dir, contact_step=1e-6, trace=["mesh.x", "mesh.side"])
    ref = run_monolithic(driveline.build(stop=0.03, T_amp=1.5), rtol=1e-12)
    onsets = [t for t, k in ref.meta["event_log"] if k.startswith("mesh.") and k.endswith("_contact:up")]
    landed = res.meta["onsets"]["mesh"]
    assert onsets and landed, (onsets, landed)
    assert abs(landed[0] - onsets[0]) < 1e-7  # after 23 ms of flight at 2e-5 s steps
    assert res.meta["early_returns"] >= 2 * len(landed) - 1  # an onset and a separation each
    assert len(landed) == len(onsets)  # no onset missed or invented, against the event-located reference
    b = s.param("mesh", "b")
    trace = res.meta["trace"]
    for t in landed:
        # landed where the mesh changed side, x at the flank but for the inertias' leapfrog against
        # the FMU's linear carry of its flanges over the step (a s^2: 1e-11 m here, b/2 = 5e-5 m)
        i = int(np.searchsorted(trace["time"], t))
        assert trace["time"][i] == t and trace["mesh.side"][i] == 1 and trace["mesh.side"][i - 1] == 0
        assert abs(trace["mesh.x"][i] - b / 2) < 1e-9
    grid = trace["time"][np.isclose(trace["time"] / 2e-5, np.round(trace["time"] / 2e-5), rtol=0, atol=1e-9)]
    assert len(grid) == 1501  # every point of the base grid is a communication point
    # and the rows are the output grid's, as every engine's
    assert np.array_equal(res.time, np.arange(0, 1501, 5) * 2e-5)
    assert np.array_equal(res["mesh.x"], trace["mesh.x"][np.isin(trace["time"], res.time)])


def test_over_the_python_fmi3_fmus_it_is_the_native_run_bit_for_bit(native3_dir, py3_dir):
    """The early engine steps either FMI 3.0 build: the Python one probes its events through the
    block's own kernel in Python as the native one does in C, so the steps land at the same times
    and the runs are equal to the bit, contacts included."""
    s = driveline.build(stop=0.03, step=2e-5, T_amp=1.5)
    s.record = ["mesh.x", "gear.w", "shaft.w", "clutch.tau"]
    a, b = (run_early(s, d, contact_step=1e-6) for d in (native3_dir, py3_dir))
    assert a.meta["onsets"] == b.meta["onsets"] and a.meta["onsets"]["mesh"]
    assert a.meta["steps"] == b.meta["steps"] and a.meta["events"] == b.meta["events"]
    for n in s.record:
        assert np.array_equal(a[n], b[n]), n


def test_the_cli_runs_the_early_engine_and_says_where_its_steps_landed(native3_dir, tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "systems", "driveline", "--engine", "early", "--stop", "0.03",
                           "--set", "T_amp=1.5", "--no-plots", "--no-progress", "--fmus", str(native3_dir),
                           "--out", str(out)], capture_output=True, text=True, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["engine"] == "fmpy-early-return" and m["provenance"]["engine"] == "fmpy-early-return"
    er = m["early_return"]
    assert er["base_step_s"] == 5e-6 and er["contact_step_s"] == 5e-6 / 20  # the default: the step / 20
    ref = run_monolithic(driveline.build(stop=0.03, T_amp=1.5), rtol=1e-12)
    onsets = [t for t, k in ref.meta["event_log"] if k.startswith("mesh.") and k.endswith("_contact:up")]
    assert len(er["onsets_s"]["mesh"]) == len(onsets) and abs(er["onsets_s"]["mesh"][0] - onsets[0]) < 1e-7
    bad = subprocess.run([sys.executable, "-m", "systems", "driveline", "--engine", "compiled",
                          "--contact-step", "1e-7", "--stop", "0.01", "--out", str(tmp_path / "no")],
                         capture_output=True, text=True, cwd=REPO)
    assert bad.returncode == 2 and "--contact-step is the early engine's" in bad.stderr
    assert not (tmp_path / "no").exists()


def test_a_system_files_relative_fmu_is_found_beside_the_file(native3_dir, tmp_path, monkeypatch):
    """A block's fmu = "mine.fmu" of a system file is the file's neighbour in every engine
    (System.fmu_path), this one too; run from another folder, the same numbers as the build's."""
    import shutil

    shutil.copy(native3_dir / "Inertia.fmu", tmp_path / "mine.fmu")
    monkeypatch.chdir(REPO)  # not the system's folder
    a = driveline.build(stop=0.002, step=2e-5)
    b = driveline.build(stop=0.002, step=2e-5)
    b.base_dir, b.blocks["flywheel"].fmu = tmp_path, "mine.fmu"
    ra, rb = run_early(a, native3_dir, early=False), run_early(b, native3_dir, early=False)
    assert np.array_equal(ra["flywheel.w"], rb["flywheel.w"]) and np.array_equal(ra["gear.w"], rb["gear.w"])
