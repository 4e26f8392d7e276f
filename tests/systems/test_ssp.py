"""Systems as SSP 1.0 archives: schema-valid, run by libcosim and by fmpy.ssp, and loaded back."""
from __future__ import annotations

import zipfile

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp

from systems.analysis.metrics import rms
from systems.engines.cosim import run_cosim
from systems.engines.libcosim import run_libcosim
from systems.exchange.ssp import SspError, export_ssp, import_ssp, validate_ssp
from systems.topologies import driveline

STATES = ["flywheel.w", "shaft.phi", "shaft.w", "gear.phi", "gear.w"]


@pytest.fixture(scope="module")
def archive(tmp_path_factory, fmu_dir):
    system = driveline.build(stop=0.03, step=1e-5, output_interval=1e-5)  # the figures below are at 1e-5 s
    system.record += [s for s in STATES if s not in system.record]
    return system, export_ssp(system, fmu_dir, tmp_path_factory.mktemp("ssp") / "driveline.ssp")


def test_archive_is_schema_valid(archive, tmp_path):
    system, path = archive
    validate_ssp(path)
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        ssd = z.read("SystemStructure.ssd").decode()
    # a block with parameters has its own copy of its FMU (its start values are the system's); the
    # others share their type's
    assert {f"resources/{n}.fmu" if b.params else f"resources/{b.type}.fmu" for n, b in system.blocks.items()} \
        == {n for n in names if n.endswith(".fmu")}
    assert 'unit="N.m"' in ssd and "<ssc:BaseUnit" in ssd and "ssv:ParameterSet" in ssd
    broken = tmp_path / "broken.ssp"  # the check can fail: an element the schema does not know
    with zipfile.ZipFile(path) as z, zipfile.ZipFile(broken, "w") as out:
        for n in z.namelist():
            data = z.read(n)
            if n == "SystemStructure.ssd":
                data = data.replace(b"<ssd:Connections>", b"<ssd:Wires>").replace(b"</ssd:Connections>", b"</ssd:Wires>")
            out.writestr(n, data)
    with pytest.raises(SspError, match="does not follow the SSP 1.0 schema.*Wires"):
        validate_ssp(broken)


def test_round_trip_into_our_layer(archive, fmu_dir, tmp_path):
    system, path = archive
    back = import_ssp(path, tmp_path / "unpacked")
    assert back.to_dict()["connections"] == system.to_dict()["connections"]
    assert {n: b.params for n, b in back.blocks.items()} == {n: b.params for n, b in system.blocks.items()}
    a, b = run_cosim(system, fmu_dir), run_cosim(back, fmu_dir)
    for n in a.names:
        np.testing.assert_array_equal(a[n], b[n], err_msg=n)
    from systems.engines.monolithic import run_monolithic

    short = back.copy()
    short.stop, short.record = 0.002, ["flywheel.w"]
    assert len(run_monolithic(short).time) == 201  # the library's own blocks stay monolithic-capable


@pytest.mark.slow
def test_libcosim_runs_the_archive(archive, fmu_dir):
    system, path = archive
    system = system.copy()
    system.stop = 0.01  # the bindings act from the first step; the 0.03 s of the archive are for fmpy's runner
    from_system = run_libcosim(system, fmu_dir)
    from_archive = run_libcosim(system, fmu_dir, ssp=path)  # libcosim's own SSP loader and parameter bindings
    for n in STATES:
        np.testing.assert_array_equal(from_archive[n], from_system[n], err_msg=n)


@pytest.mark.slow
def test_fmpy_ssp_runner(archive, fmu_dir):
    """fmpy.ssp.simulate_ssp couples Jacobi-style with scalar get/set and gives every input 0.0 for
    the first step (no initial transfer): exactly our master in that order.  Against our default
    (Gauss-Seidel, with the initial transfer) the states differ by 2e-4 and the gear speed by 1 %
    RMS over 0.03 s of rattling."""
    system, path = archive
    h = system.step
    # no help: simulate_ssp applies no ParameterBinding; the archive's FMUs start at the system's values
    r = simulate_ssp(str(path), stop_time=system.stop, step_size=h)
    n = round(system.stop / h)
    gs = run_cosim(system, fmu_dir)
    jacobi = run_cosim(system, fmu_dir, order="jacobi", initial_transfer=False)
    for port in STATES:
        ours = jacobi[port][1:]
        theirs = r[port][:n]  # a row holds the values after the step that starts at its time
        np.testing.assert_allclose(theirs, ours, rtol=1e-9, atol=1e-12 * np.max(np.abs(ours)), err_msg=port)
        assert rms(theirs - gs[port][1:]) < 0.02 * rms(gs[port]), port


def test_swapped_block_survives_the_round_trip(tmp_path, fmu_dir, foreign_fmu, pair_system):
    mapping = {"c": "stiffness", "d": "damping", "phi_rel0": "angleOffset", "phi_a": "angleA", "w_a": "speedA",
               "phi_b": "angleB", "w_b": "speedB", "tau_a": "torqueA", "tau_b": "torqueB", "tau": "springTorque"}
    s = pair_system(spring={"type": "SpringDamper", "fmu": str(foreign_fmu), "params": {"c": 4e4, "d": 0.3},
                            "map": mapping})
    path = export_ssp(s, fmu_dir, tmp_path / "pair.ssp")
    validate_ssp(path)
    back = import_ssp(path, tmp_path / "unpacked")
    assert back.blocks["spring"].map == mapping and back.blocks["spring"].params == {"c": 4e4, "d": 0.3}
    a, b = run_cosim(s, fmu_dir), run_cosim(back, fmu_dir)
    for n in a.names:
        np.testing.assert_array_equal(a[n], b[n], err_msg=n)


def test_a_long_table_travels_beside_the_xml_and_fmpy_runs_it_with_no_help(tmp_path, fmu_dir):
    """A measured torque of 20 001 points on an inertia: its component's FMU copy carries the table
    in resources/start_values.json, not as a megabyte attribute of its modelDescription, and
    fmpy's simulate_ssp, handed nothing, runs it as our Jacobi order does."""
    from systems.model import System

    t = np.linspace(0.0, 0.05, 20_001)
    table = "; ".join(f"{a!r} {b!r}" for a, b in zip(t.tolist(), (2.0 + np.sin(2 * np.pi * 40 * t)).tolist()))
    s = System("trace", {"src": {"type": "TorqueSource", "params": {"mode": 2, "table": table}},
                         "j": {"type": "Inertia", "params": {"J": 0.5}}},
               ["src.tau -> j.tau_a"], record=["src.tau", "j.w"], step=1e-4, stop=0.02, output_interval=1e-4)
    path = export_ssp(s, fmu_dir, tmp_path / "trace.ssp")
    with zipfile.ZipFile(path) as z, zipfile.ZipFile(z.open("resources/src.fmu")) as fmu:
        assert len(fmu.read("modelDescription.xml")) < 100_000 and len(table) > 500_000
        assert table in fmu.read("resources/start_values.json").decode()
    r = simulate_ssp(str(path), stop_time=s.stop, step_size=s.step)
    ours = run_cosim(s, fmu_dir, order="jacobi", initial_transfer=False)
    n = round(s.stop / s.step)
    np.testing.assert_allclose(r["j.w"][:n], ours["j.w"][1:], rtol=1e-12, atol=1e-15)
    assert ours["src.tau"][100] == pytest.approx(2.0 + np.sin(2 * np.pi * 40 * 0.01), abs=1e-6)
