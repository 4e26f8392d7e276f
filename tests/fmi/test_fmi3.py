"""The blocks as FMI 3.0 co-simulation FMUs, both builds: the native one (components.fmi.c.export,
--native --fmi3: the same generated C as the FMI 2.0 build with its FMI 2.0 layer inside
runtime/bk_fmi3.c) and the Python one (components.fmi.build --fmi3: the same slave and FMI 2.0
functions, native/pyfmu.c, inside native/pyfmu3.c).  Each is held to its FMI 2.0 twin: fmpy
validates them with nothing to say, the binary exports the fmi3 functions alone, fmpy's own
simulate_fmu gives the same numbers for both versions, a seeded walk of the inputs gives the same
outputs bit for bit through fmpy's FMU3Slave, a saved state restores the run bit for bit and a
corrupt one is refused, a refused call says the FMI 2.0 build's words with FMI 3.0's call names,
and the event blocks return early at their events, both builds at the same times to the bit."""
from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from components.catalog import SPECS
from tests.conftest import FMI3_BLOCKS, PY3_BLOCKS
from tests.fmi.test_native import CASES, drive, walk

NATIVE = FMI3_BLOCKS  # what the fixture builds (all 11 build and validate alike: docs/native.md)
# each FMI 3.0 build: (its FMI 2.0 twin's fixture, its own, the blocks the suite builds of it)
BUILDS = {"native": ("native_dir", "native3_dir", NATIVE), "python": ("fmu_dir", "py3_dir", PY3_BLOCKS)}


@pytest.fixture(params=list(BUILDS))
def builds(request):
    """(the build, its FMI 2.0 twin's folder, its folder, the blocks) of each FMI 3.0 build."""
    two, three, blocks = BUILDS[request.param]
    return request.param, request.getfixturevalue(two), request.getfixturevalue(three), blocks


@pytest.fixture(params=list(BUILDS))
def fmi3_dir(request):
    """The folder of each FMI 3.0 build."""
    return request.getfixturevalue(BUILDS[request.param][1])


def test_fmpy_validates_every_fmi3_fmu_with_nothing_to_say(builds):
    _, _, fmi3_dir, blocks = builds
    for name in blocks:
        md = read_model_description(str(fmi3_dir / f"{name}.fmu"))
        assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == name
        assert validate_fmu(str(fmi3_dir / f"{name}.fmu")) == [], name


def test_the_same_variables_and_dependencies_as_the_fmi2_build(builds):
    _, fmi2_dir, fmi3_dir, blocks = builds
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    for name in blocks:
        two = read_model_description(str(fmi2_dir / f"{name}.fmu"))
        three = read_model_description(str(fmi3_dir / f"{name}.fmu"))
        cs2, cs3 = two.coSimulation, three.coSimulation
        assert (cs3.needsExecutionTool, cs3.canGetAndSetFMUstate, cs3.canSerializeFMUstate) == \
            (cs2.needsExecutionTool, True, True), name
        assert cs3.mightReturnEarlyFromDoStep is any(v.event for v in SPECS[name].outputs), name
        time = [v for v in three.modelVariables if v.causality == "independent"]
        assert [v.name for v in time] == ["time"] and time[0].valueReference == len(two.modelVariables)
        key = lambda v, t: (v.name, v.valueReference, t, v.causality, v.variability, v.unit, v.start,  # noqa: E731
                            v.min, v.max)
        assert [key(v, types[v.type]) for v in two.modelVariables] == \
            [key(v, v.type) for v in three.modelVariables if v.causality != "independent"], name
        deps = lambda us: [(u.variable.name, sorted(d.name for d in u.dependencies)) for u in us]  # noqa: E731
        assert deps(two.outputs) == deps(three.outputs) and deps(two.initialUnknowns) == deps(three.initialUnknowns)


def _exports(library):
    """The names a shared library exports (its defined dynamic symbols)."""
    out = subprocess.run(["nm", "-D", "--defined-only", str(library)], capture_output=True, text=True, check=True)
    return {line.split()[-1] for line in out.stdout.splitlines() if line.strip()}


def test_the_binary_exports_the_fmi3_functions_alone(builds, tmp_path):
    """The FMU's binary: the 75 fmi3 functions and nothing else (the FMI 2.0 layer inside is hidden);
    the Python build's implementation (no host loads it, the binary does) no fmi2 function either,
    only the fmi3 calls the binary forwards and its two hooks for starting and releasing Python."""
    build, _, fmi3_dir, blocks = builds
    for name in blocks:
        folder = f"{extract(str(fmi3_dir / f'{name}.fmu'), unzipdir=tmp_path / name)}/binaries/x86_64-linux"
        names = _exports(f"{folder}/{name}.so")
        assert len(names) == 75 and all(re.fullmatch(r"fmi3[A-Z]\w+", n) for n in names), (name, sorted(names))
        if build == "python":
            inner = _exports(f"{folder}/pyfmu3_impl.so")
            assert not [n for n in inner if n.startswith("fmi2")]
            assert inner - names == {"pyfmu_start_python", "pyfmu_release"}


def test_fmpy_simulates_both_versions_to_the_same_numbers(builds):
    _, fmi2_dir, fmi3_dir, blocks = builds
    for name in blocks:
        params = CASES[name][-1]
        runs = [simulate_fmu(str(d / f"{name}.fmu"), start_values=params, stop_time=0.05, output_interval=1e-3,
                             step_size=1e-4) for d in (fmi2_dir, fmi3_dir)]
        for col in runs[0].dtype.names:
            assert np.array_equal(runs[0][col], runs[1][col]), (name, col)


def _drive3(path, params, inputs, h=1e-4):
    """drive() of tests/fmi/test_native.py through fmpy's FMU3Slave."""
    md = read_model_description(str(path))
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=name_of(md), instanceName="x")
    f.instantiate()
    vr = {v.name: v for v in md.modelVariables}
    f.enterInitializationMode(startTime=0.0)
    for k, v in params.items():
        if vr[k].type == "Int32":
            f.setInt32([vr[k].valueReference], [int(v)])
        elif vr[k].type == "String":
            f.setString([vr[k].valueReference], [v])
        else:
            f.setFloat64([vr[k].valueReference], [float(v)])
    f.exitInitializationMode()
    ins = [v.valueReference for v in md.modelVariables if v.causality == "input"]
    real = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
    integer = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Int32"]
    read = lambda: list(f.getFloat64(real)) + [float(x) for x in f.getInt32(integer)]  # noqa: E731
    rows, t = [], 0.0
    for u in inputs:
        f.setFloat64(ins, list(u))
        rows.append(read())
        event, stop, early, last = f.doStep(t, h)
        assert (event, stop, early) == (False, False, False) and last == t + h
        t += h
    rows.append(read())
    assert f.getFloat64([vr["time"].valueReference]) == [t]  # the independent variable is the FMU's clock
    f.terminate()
    f.freeInstance()
    return np.array(rows)


def name_of(md):
    return md.coSimulation.modelIdentifier


@pytest.mark.slow
@pytest.mark.parametrize("build, name", [(b, n) for b, (_, _, blocks) in BUILDS.items() for n in blocks])
def test_fmi3_equals_fmi2_bit_for_bit(build, name, request):
    fmi2_dir, fmi3_dir = (request.getfixturevalue(f) for f in BUILDS[build][:2])
    for params in CASES[name][:2]:
        u = walk(name, n=400)
        a = drive(fmi2_dir / f"{name}.fmu", params, u)
        b = _drive3(fmi3_dir / f"{name}.fmu", params, u)
        assert a.shape == b.shape and np.isfinite(a).all()
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), (name, params)


@pytest.mark.parametrize("build", BUILDS)
def test_fmu_state_and_the_words_of_a_refusal(build, request):
    path = request.getfixturevalue(BUILDS[build][1]) / "GearMesh.fmu"
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    said = []

    def log(env, status, category, message):
        said.append(message.decode())

    def instance():
        f = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier="GearMesh", instanceName="x")
        f.instantiate(logMessage=log)
        f.enterInitializationMode(startTime=0.0)
        f.exitInitializationMode()
        return f

    ins = [vr[n] for n in ("phi_a", "w_a", "phi_b", "w_b")]
    u = walk("GearMesh", n=300)
    f = instance()

    def run(rows, t0):
        out, t = [], t0
        for row in rows:
            f.setFloat64(ins, list(row[:4]))
            out.append(f.getFloat64([vr["tau_a"], vr["x"]]))
            f.doStep(t, 1e-4)
            t += 1e-4
        return np.array(out)

    run(u[:100], 0.0)
    state = f.getFMUState()
    blob = f.serializeFMUState(state)
    first = run(u[100:], 100e-4)
    f.setFMUState(state)
    again = run(u[100:], 100e-4)
    assert np.array_equal(first.view(np.uint64), again.view(np.uint64))
    f.freeFMUState(state)
    f.terminate()
    f.freeInstance()
    f = instance()  # a serialized state in a fresh instance of the same FMU
    restored = f.deserializeFMUState(blob)
    f.setFMUState(restored)
    fresh = run(u[100:], 100e-4)
    assert np.array_equal(first.view(np.uint64), fresh.view(np.uint64))
    with pytest.raises(FMICallException):
        f.setFloat64([vr["tau_a"]], [1.0])  # an output
    assert "GearMesh 'x': fmi3SetFloat64: tau_a is an output; outputs cannot be set (value 1.0 refused)" in said[-1]
    with pytest.raises(FMICallException):
        f.doStep(0.04, 1e-4)  # after an error: the FMI 2.0 build's sticky error, in FMI 3.0's words
    assert "fmi3DoStep: not allowed after an error (the first: fmi3SetFloat64: tau_a is an output" in said[-1]
    f.freeInstance()
    f = instance()  # a buffer that is no state of this FMU is refused with fmi3Error, and said why
    for bad in (b"not a state" * 10, blob[:-1]):
        with pytest.raises(FMICallException, match="status 3"):
            f.setFMUState(f.deserializeFMUState(bad))
        words = "not an FMU state|an FMU state whose size|a truncated FMU state"  # each build's
        assert re.search(rf"fmi3(Deserialize|Set)FMUState: ({words})", said[-1]), said
    if build == "python":  # one byte changed inside: the slave's digest refuses it before reading it
        flipped = bytearray(blob)
        flipped[-3] ^= 0x20
        with pytest.raises(FMICallException, match="status 3"):
            f.setFMUState(f.deserializeFMUState(bytes(flipped)))
        assert "fmi3SetFMUState: not an FMU state of this FMU (a corrupt or truncated buffer)" in said[-1]
    f.freeInstance()
    f = instance()
    with pytest.raises(FMICallException, match="status 3"):
        f.getFloat32([vr["tau_a"]])  # what the FMU does not do: fmi3Error, naming the function
    assert said[-1] == ("GearMesh 'x': fmi3GetFloat32: not supported by this FMU "
                        "(FMI 3.0 co-simulation without event mode)")
    f.freeInstance()


def _early(path, params, kinematics, h, stop):
    """A host that allows early return and follows it: inputs from `kinematics(t)` at every
    communication point, steps of h from wherever the last one ended.  Returns [(t, early, side)]."""
    md = read_model_description(str(path))
    vr = {v.name: v for v in md.modelVariables}
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=name_of(md), instanceName="x")
    f.instantiate(earlyReturnAllowed=True)
    f.enterInitializationMode(startTime=0.0)
    for k, v in params.items():
        (f.setInt32 if vr[k].type == "Int32" else f.setFloat64)([vr[k].valueReference], [v])
    f.exitInitializationMode()
    event = next(v for v in md.modelVariables if v.causality == "output" and v.type == "Int32" and v.name in
                 ("side", "stage"))
    ins = [v for v in md.modelVariables if v.causality == "input"]
    t, log = 0.0, []
    while t < stop:
        u = kinematics(t)
        f.setFloat64([v.valueReference for v in ins], [float(u.get(v.name, v.start or 0.0)) for v in ins])
        _, _, early, last = f.doStep(t, h)
        t = last
        log.append((t, early, f.getInt32([event.valueReference])[0]))
    f.terminate()
    f.freeInstance()
    return md, log


def _mesh_onset(fmi3_dir):
    """A pinion turning at 0.3 rad/s against a gear held still, reversed at t2: the run, and the
    analytic contact onset and separation."""
    rb, b, w, t2, h = 0.05, 1e-4, 0.3, 5e-3, 1e-4
    t_on = (b / 2) / (rb * w)

    def kin(t):
        phi = w * t if t <= t2 else w * t2 - w * (t - t2)
        return {"phi_a": phi, "w_a": w if t < t2 else -w}

    md, log = _early(fmi3_dir / "GearMesh.fmu", {"rb_a": rb, "rb_b": rb, "b": b, "k_model": 0, "k": 2e8},
                     kin, h, 1e-2)
    return md, log, h, t_on, 2 * t2 - t_on


def _clutch_stage(fmi3_dir):
    theta12, w, h = 0.0698, 1.0, 1e-3
    md, log = _early(fmi3_dir / "Clutch.fmu", {"theta12": theta12}, lambda t: {"phi_a": w * t, "w_a": w}, h, 0.1)
    return log, h, theta12 / w


def test_the_mesh_returns_early_at_the_contact_onset_and_at_the_separation(fmi3_dir):
    """A pinion turning at 0.3 rad/s against a gear held still: x = rb_a w t reaches the drive flank
    (x = b/2) at t* = (b/2)/(rb_a w), exactly; reversed at t2, it leaves it at 2 t2 - t*.  The FMU
    lands a step on each, to 1e-9 of the step, on the far side (the next step starts in the new
    state), and never returns early otherwise."""
    md, log, h, t_on, t_off = _mesh_onset(fmi3_dir)
    assert md.coSimulation.mightReturnEarlyFromDoStep is True
    early = [(t, side) for t, e, side in log if e]
    assert len(early) == 2, early
    (t1, s1), (t3, s3) = early
    assert t_on <= t1 <= t_on + 1e-9 * h + 1e-15 and s1 == 1
    assert t_off <= t3 <= t_off + 1e-9 * h + 1e-15 and s3 == 0
    before = [side for t, _, side in log if t < t1]
    assert set(before) == {0} and all(side == 1 for t, _, side in log if t1 <= t < t3)


def test_the_clutch_returns_early_at_its_stage_change(fmi3_dir):
    """phi_a = w t against phi_b = 0: the drive stage begins where -phi_rel reaches theta12."""
    log, h, t_stage = _clutch_stage(fmi3_dir)
    early = [(t, stage) for t, e, stage in log if e]
    assert len(early) == 1 and early[0][1] != 0, early
    assert t_stage <= early[0][0] <= t_stage + 1e-9 * h + 1e-15


def test_both_builds_return_early_at_the_same_times(native3_dir, py3_dir):
    """The Python build's search (BlockSlave._pyfmu_step_to_event) is the native one's
    (bk3_step_to_event) on the same kernel: the same steps, events and states, to the bit."""
    assert _mesh_onset(native3_dir)[1] == _mesh_onset(py3_dir)[1]
    assert _clutch_stage(native3_dir)[0] == _clutch_stage(py3_dir)[0]


def test_early_return_allowed_changes_nothing_between_events(builds):
    """Allowed to return early, the mesh probes the end of every step with its kernel; where no
    event lies (a backlash of 1 cm: the walk never reaches a flank) it steps as the FMI 2.0 build
    does, to the bit: the probes leave no trace in the evaluation the step uses."""
    _, fmi2_dir, fmi3_dir, _ = builds
    params = {"rb_a": 0.05, "rb_b": 0.05, "b": 1e-2, "k_model": 0, "k": 2e8}
    u = walk("GearMesh", n=400, ratio=1.0)  # equal radii: x is the walk's wander, well inside 1 cm
    a = drive(fmi2_dir / "GearMesh.fmu", params, u)
    md = read_model_description(str(fmi3_dir / "GearMesh.fmu"))
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(fmi3_dir / "GearMesh.fmu")),
                  modelIdentifier="GearMesh", instanceName="x")
    f.instantiate(earlyReturnAllowed=True)
    vr = {v.name: v for v in md.modelVariables}
    f.enterInitializationMode(startTime=0.0)
    for k, v in params.items():
        (f.setInt32 if vr[k].type == "Int32" else f.setFloat64)([vr[k].valueReference], [v])
    f.exitInitializationMode()
    ins = [v.valueReference for v in md.modelVariables if v.causality == "input"]
    real = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
    integer = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Int32"]
    rows, t = [], 0.0
    for row in u:
        f.setFloat64(ins, list(row))
        rows.append(list(f.getFloat64(real)) + [float(x) for x in f.getInt32(integer)])
        assert f.doStep(t, 1e-4)[2] is False  # no early return: no event
        t += 1e-4
    rows.append(list(f.getFloat64(real)) + [float(x) for x in f.getInt32(integer)])
    f.terminate()
    f.freeInstance()
    b = np.array(rows)
    assert np.array_equal(a.view(np.uint64), b.view(np.uint64))
    assert read_model_description(str(fmi3_dir / "Inertia.fmu")).coSimulation.mightReturnEarlyFromDoStep is False
