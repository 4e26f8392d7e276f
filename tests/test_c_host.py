"""Every FMU runs in a plain C host: a process with no Python loaded beforehand, started with a
bare environment (no PYTHONHOME, no PYTHONPATH, PATH without Python), as a tool started from a
desktop launcher is.  The values it reads equal those fmpy reads from the same FMU."""
from __future__ import annotations

import subprocess
import zipfile

import pytest
from fmpy import read_model_description

from components.catalog import SPECS
from systems.engines.fmu import Fmu

# a few inputs per block so the outputs are not all zero: (name, value)
INPUTS = {
    "Inertia": [("J", 2.0), ("tau_a", 4.0), ("tau_d", -1.0)],
    "SpringDamper": [("c", 100.0), ("d", 0.5), ("phi_b", 0.3), ("w_a", 2.0)],
    "Clutch": [("phi_a", 0.1), ("w_a", 1.0)],
    "GearMesh": [("phi_a", 0.01), ("w_a", 1.0), ("k_model", 0)],
    "AntibacklashSpring": [("phi_b", 1e-3)],
    "TorqueSource": [],
    "SpeedSource": [("w0", 10.0), ("dwdt", 3.0), ("tau_a", 2.0)],
    "Load": [("T_load", 1.5), ("d_load", 0.1), ("w", 20.0)],
    "LateralBearing": [("Fx_a", 100.0), ("Fy_b", -50.0)],
    "LineOfAction": [("phi_a", 0.01), ("w_a", 1.0), ("x_a", 1e-6), ("vy_b", 1e-3), ("F", 200.0)],
}


def _plan(fmu_path, nsteps=10):
    md = read_model_description(str(fmu_path))
    byname = {v.name: v for v in md.modelVariables}
    sets = [(byname[n].valueReference, v) for n, v in INPUTS[md.modelName]]
    # Integer parameters cannot be set through fmi2SetReal: leave those at their start in the host
    sets = [(vr, v) for (vr, v), (n, _) in zip(sets, INPUTS[md.modelName]) if byname[n].type == "Real"]
    gets = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    return md, sets, gets, float(md.defaultExperiment.stepSize), nsteps


def _args(unzipped, md, sets, gets, h, nsteps):
    out = [str(unzipped), md.coSimulation.modelIdentifier, str(nsteps), repr(h), str(len(sets))]
    for vr, v in sets:
        out += [str(vr), repr(float(v))]
    return out + [str(len(gets))] + [str(v.valueReference) for v in gets]


def _fmpy_values(fmu_path, md, sets, gets, h, nsteps):
    byvr = {v.valueReference: v.name for v in md.modelVariables}
    with Fmu(fmu_path, md.modelName) as f:
        f.initialize(0.0, None, **{byvr[vr]: v for vr, v in sets})
        for n in range(nsteps):
            f.do_step(n * h, h)
        return {v.valueReference: f.get(v.name) for v in gets}


@pytest.mark.parametrize("path_env", ["/usr/bin:/bin", "/nonexistent"])
def test_all_fmus_in_one_c_host_process(host, fmu_dir, tmp_path, path_env):
    args, expected = [], {}
    for name in sorted(SPECS):
        fmu = fmu_dir / f"{name}.fmu"
        unzipped = tmp_path / name
        with zipfile.ZipFile(fmu) as z:
            z.extractall(unzipped)
        md, sets, gets, h, n = _plan(fmu)
        args += _args(unzipped, md, sets, gets, h, n)
        expected[name] = _fmpy_values(fmu, md, sets, gets, h, n)
    env = {"PATH": path_env}  # nothing else: no HOME, no PYTHONHOME, no LD_LIBRARY_PATH
    proc = subprocess.run([str(host), *args], capture_output=True, text=True, env=env, timeout=120, cwd="/")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.split("\n")
    assert f"done {len(SPECS)}" in lines
    got = {}
    for line in lines:
        parts = line.split()
        if len(parts) == 3:
            got.setdefault(parts[0], {})[int(parts[1])] = float(parts[2])
    for name, values in expected.items():
        assert got[name] == values, name  # bit for bit: same code, same inputs
    # a sanity value from physics: Inertia, J = 2, net torque 3 N.m for 10 steps of 1e-5 s
    md = read_model_description(str(fmu_dir / "Inertia.fmu"))
    w_vr = next(v.valueReference for v in md.modelVariables if v.name == "w")
    assert got["Inertia"][w_vr] == pytest.approx(3.0 / 2.0 * 10 * 1e-5, rel=1e-12)


def test_fmu_finds_a_python_when_the_recorded_one_is_gone(host, fmu_dir, tmp_path):
    """An FMU moved to a machine without the Python that built it looks for another (issue 13:
    before, it found a libpython3.11 by its soname and failed on the recorded, absent home)."""
    unzipped = tmp_path / "Inertia"
    with zipfile.ZipFile(fmu_dir / "Inertia.fmu") as z:
        z.extractall(unzipped)
    (unzipped / "resources" / "pyfmu_python.txt").write_text("/nowhere/libpython3.11.so.1.0\n/nowhere\n3.11.7\n")
    md, sets, gets, h, n = _plan(fmu_dir / "Inertia.fmu")
    proc = subprocess.run([str(host), *_args(unzipped, md, sets, gets, h, n)], capture_output=True, text=True,
                          env={"PATH": "/usr/bin:/bin"}, timeout=60)
    assert proc.returncode == 0, proc.stderr
    python = next(line.split()[1:] for line in proc.stderr.splitlines() if line.startswith("host: python "))
    assert tuple(int(x) for x in python[1].split(".")[:2]) >= (3, 8)
    assert not python[2].startswith("/nowhere")
