"""The native blocks as FMI 3.0 co-simulation FMUs (components.fmi.c.export, --fmi3): the same
generated C as the FMI 2.0 build with its FMI 2.0 layer inside runtime/bk_fmi3.c, so they are
held to that build: fmpy validates them with nothing to say, fmpy's own simulate_fmu gives the
same numbers for both versions, a seeded walk of the inputs gives the same outputs bit for bit
through fmpy's FMU3Slave, a saved state restores the run bit for bit, and a refused call says
the FMI 2.0 build's words with FMI 3.0's call names."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from tests.conftest import FMI3_BLOCKS
from tests.fmi.test_native import CASES, drive, walk

NATIVE = FMI3_BLOCKS  # what the fixture builds (all 11 build and validate alike: docs/native.md)


def test_fmpy_validates_every_fmi3_fmu_with_nothing_to_say(native3_dir):
    for name in NATIVE:
        md = read_model_description(str(native3_dir / f"{name}.fmu"))
        assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == name
        assert validate_fmu(str(native3_dir / f"{name}.fmu")) == [], name


def test_the_same_variables_and_dependencies_as_the_fmi2_build(native_dir, native3_dir):
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    for name in NATIVE:
        two = read_model_description(str(native_dir / f"{name}.fmu"))
        three = read_model_description(str(native3_dir / f"{name}.fmu"))
        time = [v for v in three.modelVariables if v.causality == "independent"]
        assert [v.name for v in time] == ["time"] and time[0].valueReference == len(two.modelVariables)
        key = lambda v, t: (v.name, v.valueReference, t, v.causality, v.variability, v.unit, v.start,  # noqa: E731
                            v.min, v.max)
        assert [key(v, types[v.type]) for v in two.modelVariables] == \
            [key(v, v.type) for v in three.modelVariables if v.causality != "independent"], name
        deps = lambda us: [(u.variable.name, sorted(d.name for d in u.dependencies)) for u in us]  # noqa: E731
        assert deps(two.outputs) == deps(three.outputs) and deps(two.initialUnknowns) == deps(three.initialUnknowns)


def test_fmpy_simulates_both_versions_to_the_same_numbers(native_dir, native3_dir):
    for name in NATIVE:
        params = CASES[name][-1]
        runs = [simulate_fmu(str(d / f"{name}.fmu"), start_values=params, stop_time=0.05, output_interval=1e-3,
                             step_size=1e-4) for d in (native_dir, native3_dir)]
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
@pytest.mark.parametrize("name", NATIVE)
def test_fmi3_equals_fmi2_bit_for_bit(name, native_dir, native3_dir):
    for params in CASES[name][:2]:
        u = walk(name, n=400)
        a = drive(native_dir / f"{name}.fmu", params, u)
        b = _drive3(native3_dir / f"{name}.fmu", params, u)
        assert a.shape == b.shape and np.isfinite(a).all()
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), (name, params)


def test_fmu_state_and_the_words_of_a_refusal(native3_dir):
    path = native3_dir / "GearMesh.fmu"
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


def test_the_mesh_returns_early_at_the_contact_onset_and_at_the_separation(native3_dir):
    """A pinion turning at 0.3 rad/s against a gear held still: x = rb_a w t reaches the drive flank
    (x = b/2) at t* = (b/2)/(rb_a w), exactly; reversed at t2, it leaves it at 2 t2 - t*.  The FMU
    lands a step on each, to 1e-9 of the step, on the far side (the next step starts in the new
    state), and never returns early otherwise."""
    rb, b, w, t2, h = 0.05, 1e-4, 0.3, 5e-3, 1e-4
    t_on = (b / 2) / (rb * w)
    t_off = 2 * t2 - t_on

    def kin(t):
        phi = w * t if t <= t2 else w * t2 - w * (t - t2)
        return {"phi_a": phi, "w_a": w if t < t2 else -w}

    md, log = _early(native3_dir / "GearMesh.fmu", {"rb_a": rb, "rb_b": rb, "b": b, "k_model": 0, "k": 2e8},
                     kin, h, 1e-2)
    assert md.coSimulation.mightReturnEarlyFromDoStep is True
    early = [(t, side) for t, e, side in log if e]
    assert len(early) == 2, early
    (t1, s1), (t3, s3) = early
    assert t_on <= t1 <= t_on + 1e-9 * h + 1e-15 and s1 == 1
    assert t_off <= t3 <= t_off + 1e-9 * h + 1e-15 and s3 == 0
    before = [side for t, _, side in log if t < t1]
    assert set(before) == {0} and all(side == 1 for t, _, side in log if t1 <= t < t3)


def test_the_clutch_returns_early_at_its_stage_change(native3_dir):
    """phi_a = w t against phi_b = 0: the drive stage begins where -phi_rel reaches theta12."""
    theta12, w, h = 0.0698, 1.0, 1e-3
    md, log = _early(native3_dir / "Clutch.fmu", {"theta12": theta12}, lambda t: {"phi_a": w * t, "w_a": w}, h, 0.1)
    early = [(t, stage) for t, e, stage in log if e]
    assert len(early) == 1 and early[0][1] != 0, early
    assert theta12 / w <= early[0][0] <= theta12 / w + 1e-9 * h + 1e-15


def test_early_return_allowed_changes_nothing_between_events(native_dir, native3_dir):
    """Allowed to return early, the mesh probes the end of every step with its kernel; where no
    event lies (a backlash of 1 cm: the walk never reaches a flank) it steps as the FMI 2.0 build
    does, to the bit: the probes leave no trace in the evaluation the step uses."""
    params = {"rb_a": 0.05, "rb_b": 0.05, "b": 1e-2, "k_model": 0, "k": 2e8}
    u = walk("GearMesh", n=400, ratio=1.0)  # equal radii: x is the walk's wander, well inside 1 cm
    a = drive(native_dir / "GearMesh.fmu", params, u)
    md = read_model_description(str(native3_dir / "GearMesh.fmu"))
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(native3_dir / "GearMesh.fmu")),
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
    assert read_model_description(str(native3_dir / "Inertia.fmu")).coSimulation.mightReturnEarlyFromDoStep is False
