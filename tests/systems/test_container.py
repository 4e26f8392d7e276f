"""The driveline as one FMU (FMPy's Container FMU holding our block FMUs): in fmpy it gives our
master's results, and it runs in the plain C host."""
from __future__ import annotations

import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, supported_platforms
from fmpy.validation import validate_fmu

from systems.engines.cosim import run_cosim
from systems.engines.fmu import Fmu
from systems.exchange.container import export_container
from systems.topologies import driveline

RECORD = ["flywheel.w", "shaft.phi", "gear.phi", "gear.w", "mesh.x", "mesh.F", "clutch.tau"]


@pytest.fixture(scope="module")
def container(tmp_path_factory, fmu_dir):
    system = driveline.build(stop=0.02)
    system.record = list(RECORD)
    # start angles off the equilibrium, so that the forces at t = 0 depend on them (and the start
    # angles are container parameters a tool can change)
    for block, phi in (("flywheel", 2e-3), ("hub", 1e-3), ("shaft", 5e-4), ("gear", -4e-4)):
        system.blocks[block].params["phi_start"] = phi
    return system, export_container(system, fmu_dir, tmp_path_factory.mktemp("container") / "driveline.fmu")


def _run_in_fmpy(path, system, **params):
    h = system.step
    n, every = round(system.stop / h), round(system.output_interval / h)
    rows = []
    with Fmu(path, "driveline") as f:
        f.initialize(0.0, system.stop, **params)
        rows.append([f.get(r) for r in RECORD])
        for i in range(n):
            f.do_step(i * h, h)
            if (i + 1) % every == 0:
                rows.append([f.get(r) for r in RECORD])
    return np.array(rows)


def test_container_is_a_valid_fmu_with_the_systems_ports(container):
    system, path = container
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    names = {v.name: v for v in md.modelVariables}
    assert all(r in names and names[r].causality == "output" for r in RECORD)
    assert names["clutch.H1"].causality == "parameter" and float(names["clutch.H1"].start) == 0.1
    assert names["mesh.x"].unit == "m"


def test_container_gives_the_masters_results(container, fmu_dir):
    system, path = container
    ours = run_cosim(system, fmu_dir)
    theirs = _run_in_fmpy(path, system)
    for k, r in enumerate(RECORD):
        np.testing.assert_array_equal(theirs[:, k], ours[r], err_msg=r)  # same calls in the same order


def test_container_parameters_reach_the_blocks(container, fmu_dir):
    system, path = container
    changed = system.copy()
    changed.blocks["engine"].params["tau0"] = 3.0
    changed.record = list(RECORD)
    ours = run_cosim(changed, fmu_dir)
    theirs = _run_in_fmpy(path, system, **{"engine.tau0": 3.0})
    np.testing.assert_array_equal(theirs[:, 0], ours["flywheel.w"])


def test_container_claims_only_the_platforms_its_fmus_run_on(container, fmu_dir):
    """fmpy ships its container binary for darwin64, linux64 and win64; our FMUs inside are linux64."""
    system, path = container
    assert {p for name in system.blocks for p in supported_platforms(str(system.fmu_path(name, fmu_dir)))} == {"linux64"}
    assert supported_platforms(str(path)) == ["linux64"]
    with zipfile.ZipFile(path) as z:
        names = [n for n in z.namelist() if n.startswith("binaries/")]
    assert [n for n in names if not n.endswith("/")] == ["binaries/linux64/container_fmu.so"]
    assert {n.split("/")[1] for n in names} - {""} == {"linux64"}  # no empty darwin64/, win64/ folders either


def test_container_runs_in_the_c_host(container, host, tmp_path):
    system, path = container
    unzipped = tmp_path / "driveline"
    with zipfile.ZipFile(path) as z:
        z.extractall(unzipped)
    md = read_model_description(str(path))
    vrs = [next(v.valueReference for v in md.modelVariables if v.name == r) for r in RECORD]
    n = round(system.stop / system.step)
    args = [str(unzipped), "container_fmu", str(n), repr(system.step), "0", str(len(vrs)), *map(str, vrs)]
    proc = subprocess.run([str(host), *args], capture_output=True, text=True, env={"PATH": "/usr/bin:/bin"},
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = {int(p[1]): float(p[2]) for p in (line.split() for line in proc.stdout.splitlines()) if len(p) == 3}
    final = _run_in_fmpy(path, system)[-1]
    for k, vr in enumerate(vrs):
        assert got[vr] == final[k], RECORD[k]


def test_container_initial_dependencies_cover_what_moves_its_outputs(container):
    """The container's InitialUnknowns, as fmpy reads them, against the container itself: change one
    parameter of each block, initialize, and every output that moved must name that parameter; an
    inertia's angle names its own block's parameters and no other block's (no loop through the
    torques at initialization)."""
    system, path = container
    md = read_model_description(str(path))
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in md.initialUnknowns}
    assert set(deps) == set(RECORD)
    assert all(u.dependencies == [] for u in md.outputs)  # no inputs to depend on
    assert deps["shaft.phi"] and all(d.startswith("shaft.") for d in deps["shaft.phi"])

    def outputs(**params):
        with Fmu(path, "driveline") as f:
            f.initialize(0.0, system.stop, **params)
            return {r: f.get(r) for r in RECORD}

    base = outputs()
    names = {v.name: v for v in md.modelVariables}
    tried, seen = 0, 0
    for block, b in system.blocks.items():
        real = [k for k, v in b.params.items() if isinstance(v, float) and names[f"{block}.{k}"].type == "Real"
                and k.endswith("_start")] or [k for k, v in b.params.items() if isinstance(v, float)]
        if not real:
            continue
        name = f"{block}.{real[0]}"
        value = b.params[real[0]]
        moved = outputs(**{name: value * 1.1 if value else 1e-3})
        for r in RECORD:
            if moved[r] != base[r]:
                assert name in deps[r], (name, r)
                seen += 1
        tried += 1
    assert tried >= 6 and seen >= 5  # the check saw outputs move
