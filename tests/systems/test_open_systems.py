"""Open systems: any FMI 2.0 co-simulation FMU as a block (type = "fmu"), with its ports read from
its own modelDescription.  The FMUs are the third-party C models of tests/foreign/open (their own
names, value references and units), put into the driveline's system file as a user would edit it:

* EngineMap replaces the TorqueSource; its torque depends on the flywheel speed it is given.  With
  friction f it must equal the catalog's TorqueSource plus a Load (d_load = f) on the flywheel,
  two blocks that share no code with it.
* SpeedGovernor (PI, Integer and Boolean ports) drives EngineMap's throttle, cylinders and
  ignition; on a lone flywheel its closed loop is checked against the linear ODE solved by scipy.
* TorqueProbe passes the mesh torque to the gear: the results are unchanged.
"""
from __future__ import annotations

import importlib.util
import math
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from systems.engines.cosim import run_cosim
from systems.engines.fmu_master import run_fmu_compiled
from systems.engines.libcosim import run_libcosim
from systems.exchange.ssp import export_ssp, import_ssp, validate_ssp
from systems.model import System, SystemError_
from systems.topologies import driveline
from tests.support.paths import TESTS

HERE = TESTS
STOP = 4e-3  # 800 steps of the driveline's 5 us: enough to cross the governor's switches
COMPARE = ["flywheel.w", "hub.w", "shaft.phi", "gear.phi", "gear.w", "mesh.F", "clutch.tau"]
# libcosim samples after it has stepped and transferred: its states are our Jacobi master's
# (tests/engines/test_libcosim.py), a force element's output is read there before it sees its new inputs
STATES = ["flywheel.w", "hub.w", "shaft.phi", "gear.phi", "gear.w"]


@pytest.fixture(scope="module")
def open_fmus(tmp_path_factory):
    spec = importlib.util.spec_from_file_location("open_fmus", HERE / "foreign" / "open_fmus.py")
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    return builder.build_all(tmp_path_factory.mktemp("open_fmus"))


def system_file(folder, open_fmus, edit, stop=STOP) -> System:
    """The driveline's system file, edited by `edit(dict)` as a user edits the TOML, written
    beside copies of the third-party FMUs (relative paths) and loaded back."""
    folder.mkdir(parents=True, exist_ok=True)
    base = driveline.build(stop=stop)
    base.to_toml(folder / "driveline.toml")
    with open(folder / "driveline.toml", "rb") as f:
        d = tomllib.load(f)
    for path in open_fmus.values():
        shutil.copy2(path, folder / path.name)
    edit(d)
    (folder / "edited.toml").write_bytes(tomli_w.dumps(d).encode())
    return System.from_toml(folder / "edited.toml")


def engine_file(d, friction=2.0):
    d["blocks"]["engine"] = {"type": "fmu", "fmu": "EngineMap.fmu", "params": {
        "torqueMax": 2.0, "pulseAmplitude": 0.5, "pulseFrequency": 25.0, "friction": friction,
        "throttle": 1.0, "activeCylinders": 4, "ignition": True},  # inputs held at constants
        "bonds": {"crankTorque": "crankSpeed"}}
    d["connections"] = [c.replace("engine.tau ->", "engine.crankTorque ->") for c in d["connections"]]
    d["connections"].append("flywheel.w -> engine.crankSpeed")
    d["record"] = [r for r in d["record"] if r != "engine.tau"] + ["engine.crankTorque"]


def reference_file(d, friction=2.0):
    """The same engine from catalog blocks: TorqueSource (2 + 0.5 sin(2 pi 25 t)) and a Load."""
    d["blocks"]["friction"] = {"type": "Load", "params": {"d_load": friction}}
    d["connections"] += ["flywheel.w -> friction.w", "friction.tau -> flywheel.tau_c"]


def governor_file(d):
    engine_file(d, friction=0.5)
    d["blocks"]["engine"]["params"] = {"torqueMax": 150.0, "pulseAmplitude": 20.0, "friction": 0.5}
    d["blocks"]["governor"] = {"type": "fmu", "fmu": "SpeedGovernor.fmu", "params": {
        "Kp": 0.5, "Ti": 0.05, "speedTarget": 3.0, "lowLoad": 0.5, "cylinders": 4, "label": "idle governor",
        "enable": True}}
    d["connections"] += ["flywheel.w -> governor.measuredSpeed", "governor.throttle -> engine.throttle",
                         "governor.cylinderRequest -> engine.activeCylinders", "governor.ignition -> engine.ignition"]
    d["record"] += ["governor.throttle", "governor.saturated", "governor.cylinderRequest", "engine.activeCylinders",
                    "engine.ignition", "engine.throttle"]


def probe_file(d):
    d["blocks"]["probe"] = {"type": "fmu", "fmu": "TorqueProbe.fmu"}
    d["connections"].remove("input_shaft.tau_b -> shaft.tau_a")
    d["connections"] += ["input_shaft.tau_b -> probe.torqueIn", "probe.torqueOut -> shaft.tau_a"]
    d["record"] += ["probe.steps"]


def assert_close(a, b, names, rtol):
    for n in names:
        scale = max(np.max(np.abs(b[n])), 1e-300)
        np.testing.assert_allclose(a[n], b[n], rtol=rtol, atol=rtol * scale, err_msg=n)


# -- the engine: a loop through the flywheel --------------------------------------------------------
@pytest.fixture(scope="module")
def engine(tmp_path_factory, open_fmus):
    tmp = tmp_path_factory.mktemp("engine")
    return (system_file(tmp / "open", open_fmus, engine_file),
            system_file(tmp / "catalog", open_fmus, reference_file))


def test_engine_equals_torque_source_plus_load(engine, fmu_dir):
    system, reference = engine
    for order in ("gauss-seidel", "jacobi"):
        ours, ref = run_cosim(system, fmu_dir, order=order), run_cosim(reference, fmu_dir, order=order)
        # the inertia sums the same torques in another order: rounding only
        assert_close(ours, ref, COMPARE, 1e-10)
        tau = 2.0 + 0.5 * np.sin(2 * math.pi * 25.0 * ours.time) - 2.0 * ours["flywheel.w"]
        np.testing.assert_allclose(ours["engine.crankTorque"], tau, rtol=0, atol=1e-12)
    # the loop matters: without friction the flywheel turns faster
    free = system.copy()
    free.blocks["engine"].params["friction"] = 0.0
    free = run_cosim(free, fmu_dir)
    assert free["flywheel.w"][-1] > ours["flywheel.w"][-1] * 1.001


def test_engine_in_the_compiled_fmu_master_and_libcosim(engine, fmu_dir):
    system, reference = engine
    gs, jac = run_cosim(system, fmu_dir), run_cosim(system, fmu_dir, order="jacobi")
    compiled = run_fmu_compiled(system, fmu_dir)
    for n in gs.names:
        np.testing.assert_array_equal(compiled[n], gs[n], err_msg=n)  # the same calls in the same order
    lc = run_libcosim(system, fmu_dir)
    assert_close({n: lc[n] for n in STATES}, {n: jac[n][1:] for n in STATES}, STATES, 1e-10)
    # the bond the system file names is summed; the reference's Load bond is the library's own
    bonds = {b["bond"]: b for b in gs.meta["bonds"]}
    assert "engine.crankTorque -> flywheel" in bonds and "unknown_bonds" not in gs.meta
    ref_bonds = {b["bond"]: b for b in run_cosim(reference, fmu_dir).meta["bonds"]}
    assert bonds["clutch.tau_a -> flywheel"]["delivered_J"] == pytest.approx(
        ref_bonds["clutch.tau_a -> flywheel"]["delivered_J"], rel=1e-9)


def test_engine_survives_an_ssp_round_trip(engine, fmu_dir, tmp_path):
    system, _ = engine
    path = export_ssp(system, fmu_dir, tmp_path / "engine.ssp")
    validate_ssp(path)
    back = import_ssp(path, tmp_path / "unpacked")
    assert back.blocks["engine"].type == "fmu" and back.blocks["engine"].params == system.blocks["engine"].params
    assert back.blocks["engine"].bonds == {"crankTorque": "crankSpeed"}
    a, b = run_cosim(system, fmu_dir), run_cosim(back, fmu_dir)
    for n in a.names:
        np.testing.assert_array_equal(a[n], b[n], err_msg=n)
    lc, lc_ssp = run_libcosim(system, fmu_dir), run_libcosim(system, fmu_dir, ssp=path)
    for n in COMPARE:
        np.testing.assert_array_equal(lc_ssp[n], lc[n], err_msg=n)


# -- the governor: Integer and Boolean connections ----------------------------------------------------
@pytest.fixture(scope="module")
def governor(tmp_path_factory, open_fmus):
    return system_file(tmp_path_factory.mktemp("governor"), open_fmus, governor_file)


def _check_governor_run(r):
    """What the FMUs must have exchanged: every Integer and Boolean value arrived, and the
    engine's torque is its law of the values it was given."""
    np.testing.assert_array_equal(r["engine.activeCylinders"], r["governor.cylinderRequest"])
    np.testing.assert_array_equal(r["engine.throttle"], r["governor.throttle"])
    assert set(np.unique(r["governor.cylinderRequest"])) == {2.0, 4.0}  # deactivation happened
    assert set(np.unique(r["governor.saturated"])) == {0.0, 1.0}        # so did saturation
    assert np.all(r["engine.ignition"] == 1.0)
    tau = (r["engine.throttle"] * 150.0 * r["engine.activeCylinders"] / 4.0
           + 20.0 * np.sin(2 * math.pi * 25.0 * r.time) - 0.5 * r["flywheel.w"])
    np.testing.assert_allclose(r["engine.crankTorque"], tau, rtol=1e-12, atol=1e-12)


def test_governor_in_every_engine(governor, fmu_dir, tmp_path):
    gs = run_cosim(governor, fmu_dir)
    _check_governor_run(gs)
    compiled = run_fmu_compiled(governor, fmu_dir)
    for n in gs.names:
        np.testing.assert_array_equal(compiled[n], gs[n], err_msg=n)
    jac = run_cosim(governor, fmu_dir, order="jacobi")
    lc = run_libcosim(governor, fmu_dir)
    assert_close({n: lc[n] for n in STATES}, {n: jac[n][1:] for n in STATES}, STATES, 1e-10)
    for n in ("engine.activeCylinders", "engine.ignition"):  # the Integer and Boolean libcosim transferred
        np.testing.assert_array_equal(lc[n], jac[n][1:], err_msg=n)
    path = export_ssp(governor, fmu_dir, tmp_path / "governor.ssp")
    back = import_ssp(path, tmp_path / "unpacked")
    assert back.blocks["governor"].params["label"] == "idle governor" and back.blocks["governor"].params["enable"] is True
    again = run_cosim(back, fmu_dir)
    for n in gs.names:
        np.testing.assert_array_equal(again[n], gs[n], err_msg=n)
    lc_ssp = run_libcosim(governor, fmu_dir, ssp=path)
    for n in lc.names:
        np.testing.assert_array_equal(lc_ssp[n], lc[n], err_msg=n)


def test_governor_closed_loop_against_the_linear_ode(open_fmus, fmu_dir):
    """A flywheel J driven by EngineMap under SpeedGovernor, inside the linear range (all
    cylinders, no saturation): J w' = Tmax Kp (e + z/Ti) - f w, z' = e = w* - w, solved by scipy."""
    from scipy.integrate import solve_ivp

    # steady state: throttle f w*/Tmax = 0.5, integral 0.5 Ti/Kp = 5 rad
    J, Tmax, f, Kp, Ti, target = 0.5, 100.0, 1.0, 0.02, 0.2, 50.0
    folder = Path(open_fmus["EngineMap"]).parent
    system = System("governed_flywheel", {
        "flywheel": {"type": "Inertia", "params": {"J": J, "w_start": 40.0}},
        "engine": {"type": "fmu", "fmu": str(folder / "EngineMap.fmu"), "params": {
            "torqueMax": Tmax, "friction": f, "cylinders": 4}},
        "governor": {"type": "fmu", "fmu": str(folder / "SpeedGovernor.fmu"), "params": {
            "Kp": Kp, "Ti": Ti, "speedTarget": target, "lowLoad": 0.0, "integralStart": 4.0, "enable": True}}},
        ["flywheel.w -> engine.crankSpeed", "engine.crankTorque -> flywheel.tau_a",
         "flywheel.w -> governor.measuredSpeed", "governor.throttle -> engine.throttle",
         "governor.cylinderRequest -> engine.activeCylinders", "governor.ignition -> engine.ignition"],
        record=["flywheel.w", "governor.throttle", "governor.saturated"], step=1e-4, stop=1.0, output_interval=1e-2)
    r = run_fmu_compiled(system, fmu_dir)
    assert not r["governor.saturated"].any() and 0.0 < r["governor.throttle"].min()

    def rhs(t, y):
        w, z = y
        e = target - w
        return [(Tmax * Kp * (e + z / Ti) - f * w) / J, e]

    ode = solve_ivp(rhs, (0.0, 1.0), [40.0, 4.0], t_eval=r.time, rtol=1e-10, atol=1e-10)
    # first order in the step (the integral's forward Euler): 1e-4 s against a 0.1 s time constant
    assert np.max(np.abs(r["flywheel.w"] - ode.y[0])) < 2e-3 * target
    assert abs(r["flywheel.w"][-1] - ode.y[0][-1]) < 1e-3 * target


# -- the pass-through -------------------------------------------------------------------------------
def test_probe_inserted_into_a_connection_changes_nothing(tmp_path, open_fmus, fmu_dir):
    plain = driveline.build(stop=STOP)
    probed = system_file(tmp_path, open_fmus, probe_file)
    a, b = run_cosim(plain, fmu_dir), run_cosim(probed, fmu_dir)
    assert_close(b, a, [n for n in plain.record], 1e-12)
    assert b["probe.steps"][-1] == round(STOP / plain.step)
    c = run_fmu_compiled(probed, fmu_dir)
    assert_close(c, a, [n for n in plain.record], 1e-12)
    assert np.max(np.abs(b["clutch.tau"])) > 0.04  # the probe carries the driving torque
    # the input shaft's bond to the shaft now passes through a block that declares none: named, not guessed
    assert any("input_shaft.tau_b -> probe.torqueIn" in u for u in b.meta["unknown_bonds"])
    assert any("probe.torqueOut -> shaft.tau_a" in u for u in b.meta["unknown_bonds"])
    assert len(b.meta["bonds"]) == len(a.meta["bonds"]) - 1
    assert "input_shaft.tau_b -> shaft" not in {x["bond"] for x in b.meta["bonds"]}
    # a Jacobi master reads the probe's output before the probe has its new input: one step late
    # (libcosim alike), so there the probe is not transparent; it runs and stays close
    jac, plain_jac = run_cosim(probed, fmu_dir, order="jacobi"), run_cosim(plain, fmu_dir, order="jacobi")
    lc = run_libcosim(probed, fmu_dir)
    assert_close({n: lc[n] for n in STATES}, {n: jac[n][1:] for n in STATES}, STATES, 1e-10)
    assert np.max(np.abs(jac["shaft.w"] - plain_jac["shaft.w"])) > 0
    path = export_ssp(probed, fmu_dir, tmp_path / "probed.ssp")
    back = run_cosim(import_ssp(path, tmp_path / "unpacked"), fmu_dir)
    for n in b.names:
        np.testing.assert_array_equal(back[n], b[n], err_msg=n)


# -- errors before any FMU starts ---------------------------------------------------------------------
def _problems(system, fmu_dir):
    with pytest.raises(SystemError_) as info:
        system.validate(fmu_dir)
    return info.value.problems


def test_unit_mismatch_missing_input_and_loop_are_named(tmp_path, open_fmus, fmu_dir):
    def unit_mismatch(d):
        engine_file(d)
        d["connections"] = [c.replace("flywheel.w -> engine.crankSpeed", "flywheel.phi -> engine.crankSpeed")
                            for c in d["connections"]]

    problems = _problems(system_file(tmp_path / "units", open_fmus, unit_mismatch), fmu_dir)
    assert problems == ["connection 'flywheel.phi -> engine.crankSpeed': unit mismatch, rad -> rad/s"]

    def missing_input(d):
        engine_file(d)
        del d["blocks"]["engine"]["params"]["throttle"]

    problems = _problems(system_file(tmp_path / "missing", open_fmus, missing_input), fmu_dir)
    assert len(problems) == 1 and "input engine.throttle of EngineMap.fmu is not connected" in problems[0]

    def loop(d):
        # the engine's throttle wired from its own torque through the probe: crankTorque depends on
        # throttle and torqueOut on torqueIn, a cycle of direct feedthrough
        engine_file(d)
        d["blocks"]["probe"] = {"type": "fmu", "fmu": "TorqueProbe.fmu"}
        d["blocks"]["engine"]["params"]["torqueMax"] = 2.0
        d["connections"] += ["engine.crankTorque -> probe.torqueIn"]
        d["blocks"]["engine"]["params"].pop("throttle")
        d["connections"] += ["probe.torqueOut -> engine.throttle"]

    system = system_file(tmp_path / "loop", open_fmus, loop)
    problems = _problems(system, fmu_dir)
    assert problems[0] == "connection 'probe.torqueOut -> engine.throttle': unit mismatch, N.m -> 1"
    assert len(problems) == 2 and "algebraic loop" in problems[1]
    assert problems[1].endswith("algebraic loop (a cycle of direct feedthrough): engine.crankTorque -> "
                                "probe.torqueIn, probe.torqueOut -> engine.throttle (through another tool's FMU: "
                                "engine, probe)")


def test_wrong_types_and_values_are_named(tmp_path, open_fmus, fmu_dir):
    def wrong(d):
        governor_file(d)
        d["connections"].remove("governor.ignition -> engine.ignition")
        d["connections"] += ["governor.cylinderRequest -> engine.ignition"]   # Integer into a Boolean
        g = d["blocks"]["governor"]["params"]
        g.update(Ti=-1.0, cylinders=2.5, label=3, enable="yes", throttle=0.2)

    problems = _problems(system_file(tmp_path, open_fmus, wrong), fmu_dir)
    text = "\n".join(problems)
    for expected in ["type mismatch, Integer -> Boolean",
                     "parameter 'Ti' = -1.0: outside the FMU's declared range [0.0, +inf] s",
                     "parameter 'cylinders' = 2.5: expected an integer",
                     "parameter 'label' = 3: expected a string", "input 'enable' = 'yes': expected true or false",
                     "params names 'throttle': an output"]:
        assert expected in text, expected
    assert len(problems) == 6  # every problem at once


def test_compiled_engine_says_why_in_one_line(engine):
    from systems.engines.compiled import compilable

    why = compilable(engine[0])
    assert why and "\n" not in why and "engine" in why


def test_governor_as_a_container_fmu(governor, fmu_dir, tmp_path):
    """The whole governed driveline as one FMU (fmpy's Container FMU): Integer and Boolean
    connections and a String parameter inside; in fmpy it gives our master's results."""
    from systems.engines.fmu import Fmu
    from systems.exchange.container import export_container

    path = export_container(governor, fmu_dir, tmp_path / "governed.fmu")
    ours = run_cosim(governor, fmu_dir)
    h, n, every = governor.step, round(governor.stop / governor.step), round(governor.output_interval / governor.step)
    rows = []
    with Fmu(path, "governed") as f:
        assert f.variables["governor.label"].type == "String" and f.variables["governor.saturated"].type == "Boolean"
        f.initialize(0.0, governor.stop)
        rows.append([f.get(r) for r in governor.record])
        for i in range(n):
            f.do_step(i * h, h)
            if (i + 1) % every == 0:
                rows.append([f.get(r) for r in governor.record])
    theirs = np.array(rows, dtype=float)
    for k, r in enumerate(governor.record):
        np.testing.assert_array_equal(theirs[:, k], ours[r], err_msg=r)
