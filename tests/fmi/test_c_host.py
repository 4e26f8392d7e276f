"""Every FMU runs in a plain C host: a process with no Python loaded beforehand, started with a
bare environment (no PYTHONHOME, no PYTHONPATH, PATH without Python), as a tool started from a
desktop launcher is.  The values it reads equal those fmpy reads from the same FMU."""
from __future__ import annotations

import subprocess
import zipfile

import pytest
from fmpy import read_model_description

from components.catalog import SPECS
from tests.support.c_host import INPUTS, fmpy_values, host_args, host_plan

@pytest.mark.parametrize("path_env", ["/usr/bin:/bin", "/nonexistent"])
def test_all_fmus_in_one_c_host_process(host, fmu_dir, tmp_path, path_env):
    args, expected = [], {}
    for name in sorted(SPECS):
        fmu = fmu_dir / f"{name}.fmu"
        unzipped = tmp_path / name
        with zipfile.ZipFile(fmu) as z:
            z.extractall(unzipped)
        md, sets, gets, h, n = host_plan(fmu)
        args += host_args(unzipped, md, sets, gets, h, n)
        expected[name] = fmpy_values(fmu, md, sets, gets, h, n)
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
    md, sets, gets, h, n = host_plan(fmu_dir / "Inertia.fmu")
    proc = subprocess.run([str(host), *host_args(unzipped, md, sets, gets, h, n)], capture_output=True, text=True,
                          env={"PATH": "/usr/bin:/bin"}, timeout=60)
    assert proc.returncode == 0, proc.stderr
    python = next(line.split()[1:] for line in proc.stderr.splitlines() if line.startswith("host: python "))
    assert tuple(int(x) for x in python[1].split(".")[:2]) >= (3, 8)
    assert not python[2].startswith("/nowhere")
