"""Native block FMUs (components.fmi.c): the Python kernels translated to C, no Python on the target.

Each is held to the Python FMU of the same block, which stays the reference: the same outputs bit
for bit over a seeded random walk of its inputs (visiting the clutch's three stages and its
hysteresis), the same modelDescription but for what makes it native, the same messages for a
refused call.  Then what a user's tool needs: fmpy's validation has nothing to say, the linux64
binary asks for nothing newer than glibc 2.17, sources/ alone builds with a plain compiler call
and gives the same numbers, a C host started with an empty environment runs every one without a
libpython in the process, and the win64 DLLs run under Wine in a host built with mingw-w64."""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
import json
import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from components.catalog import SPECS
from components.fmi.c.export import MINGW, native_names
from tests.support.c_host import fmpy_values, host_args, host_plan
from tests.support.paths import TESTS

NATIVE = sorted(n for n, why in native_names().items() if why is None)
# parameter sets per block beyond the defaults: every term of the kernel in play
CASES = {
    "Clutch": [{}, {"k_h": 1e3, "d": 0.5, "H_start": 0.05}],
    "SpringDamper": [{"d": 3.0, "phi_rel0": 0.01}],
    "AntibacklashSpring": [{"c23": 0.2, "Tpre": 3.0}],
    "Load": [{"d_load": 0.1, "T_load": 2.0}],
    "GroundSpringDamper": [{"c": 50.0, "d": 1.0, "phi0": 0.02}],
    "LateralBearing": [{"c_x": 30.0, "c_y": 10.0, "g": 9.81, "x_start": 1e-5, "vy_start": -1e-3}],
    "LineOfAction": [{"psi": 0.35}],
    "Inertia": [{"J": 0.02, "phi_start": 0.1, "w_start": -3.0}],
    "TorqueSource": [{}, {"mode": 1, "orders": "2 0.5 0.1; 4 0.2", "speed": 78.5},
                     {"mode": 1, "orders": "2, 0.5; 3 1 1", "against": 1},
                     {"mode": 2, "table": "0 1; 0.01 2; 0.03 -1; 0.1 0.5", "periodic": 1},
                     {"mode": 2, "table": "0 1\n0.5 2", "against": 1}],
    "SpeedSource": [{"w0": 10.0, "dwdt": 3.0}, {"mode": 1, "table": "0 10; 0.05 12; 0.2 11"},
                    {"mode": 1, "table": "0 0; 1 0.5; 2 -0.2", "against": 1, "periodic": 1, "w0": 50.0}],
    # every stiffness model, contact law, damping place, clip, back-flank and friction model, the STE
    # harmonics, tip radii, an internal pair and a closing centre distance (wedging)
    "GearMesh": [{}, {"k_model": 1}, {"k_model": 2, "cai_pair": 3}, {"k_model": 2, "k_p": 1e8, "C_a": -10.0},
                 {"k_model": 3, "kc1": 2e7, "ks2": -1e7}, {"k_model": 4, "k_table": "1e8, 2.5e8; 3e8 2e8"},
                 {"contact": 1, "gamma": 0.3}, {"contact": 2, "ce": 0.7, "ce_form": 0},
                 {"contact": 2, "ce": 0.6, "ce_form": 1}, {"contact": 3, "c": 500.0},
                 {"zeta": 0.05, "J_a": 1e-3, "J_b": 4e-3}, {"damping": 1, "clip": 0, "c": 300.0},
                 {"clip": 0, "c": 200.0}, {"k_back": 1, "k_model": 1}, {"mu_model": 1, "mu0": 0.05},
                 {"mu_model": 2, "mu0": 0.05, "k_back": 1}, {"e1": 5e-6, "e_phase": 0.3, "e3": 1e-6, "e0": 2e-6},
                 {"ra_a": 0.035, "ra_b": 0.063}, {"s0": 0.3, "rb_a": 0.028, "rb_b": 0.056}],
}
# (parameters, walk options) of mesh runs that need their own inputs
MESH_WALKS = [({"b": 1e-4}, {"da_scale": 2e-6}), ({"internal": 1, "z_a": 20, "z_b": 60}, {"ratio": 20 / 60})]


def drive(path, params, inputs, h=1e-4):
    """Outputs (Real, then Integer as floats) at every communication point of a run of `inputs`."""
    f, run, read = _stepper(path, params)
    rows = np.vstack([run(inputs, 0.0, h), [read()]])
    f.terminate()
    f.freeInstance()
    return rows


def walk(name, seed=7, n=1500, h=1e-4, **mesh):
    rng = np.random.default_rng(seed)
    if name == "GearMesh":
        return mesh_walk(rng, n, h, **mesh)
    return np.cumsum(rng.normal(0.0, 0.01, size=(n, len(SPECS[name].inputs))), axis=0)


def mesh_walk(rng, n, h, da_scale=0.0, ratio=0.5):
    """A pinion near 60 rad/s and a gear that follows it at the ratio with a wandering
    transmission error of a few backlashes: drive, gap and back contacts all through the run."""
    w_a = 60.0 + np.cumsum(rng.normal(0, 2.0, n))
    phi_a = np.cumsum(w_a * h)
    noise = np.cumsum(rng.normal(0, 2e-4, n))
    phi_b = phi_a * ratio + noise
    w_b = w_a * ratio + np.gradient(noise, h)
    da = da_scale * np.cumsum(rng.normal(0, 1.0, n))
    return np.column_stack([phi_a, w_a, phi_b, w_b, da])


def test_every_block_is_native():
    assert NATIVE == sorted(SPECS), native_names()


@pytest.mark.slow
@pytest.mark.parametrize("name", NATIVE)
def test_native_equals_python_fmu_bit_for_bit(name, fmu_dir, native_dir):
    for params in CASES[name]:
        u = walk(name, n=800 if name == "GearMesh" else 1500)  # the mesh has 19 sets to walk
        a = drive(fmu_dir / f"{name}.fmu", params, u)
        b = drive(native_dir / f"{name}.fmu", params, u)
        assert a.shape == b.shape and np.isfinite(a).all()
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), (name, params, np.abs(a - b).max(axis=0))
        if name == "GearMesh":  # the walk visited the gap and both flanks
            order = [v.name for v in SPECS[name].outputs if v.type == "Real"] + \
                [v.name for v in SPECS[name].outputs if v.type == "Integer"]
            assert {-1.0, 0.0, 1.0} <= set(a[:, order.index("side")]), params
        if name == "Clutch":  # the walk crossed both stage boundaries: drive, idle and coast were all in play
            order = [v.name for v in SPECS[name].outputs if v.type == "Real"] + \
                [v.name for v in SPECS[name].outputs if v.type == "Integer"]
            stage = order.index("stage")
            assert set(a[:, stage]) == {-1.0, 0.0, 1.0}


@pytest.mark.parametrize("params, options", MESH_WALKS)
def test_native_mesh_wedging_and_internal(params, options, fmu_dir, native_dir):
    u = walk("GearMesh", **options)
    a = drive(fmu_dir / "GearMesh.fmu", params, u)
    b = drive(native_dir / "GearMesh.fmu", params, u)
    assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), params


def test_same_model_description_but_native(fmu_dir, native_dir):
    for name in NATIVE:
        a = read_model_description(str(fmu_dir / f"{name}.fmu"))
        b = read_model_description(str(native_dir / f"{name}.fmu"))
        assert b.coSimulation.needsExecutionTool is False and a.coSimulation.needsExecutionTool is True
        key = lambda v: (v.name, v.valueReference, v.type, v.causality, v.variability, v.unit, v.displayUnit,
                         v.min, v.max, v.start, v.description)
        assert [key(v) for v in a.modelVariables] == [key(v) for v in b.modelVariables], name
        deps = lambda md: [(u.variable.name, [d.name for d in u.dependencies]) for u in md.outputs]
        assert deps(a) == deps(b), name
        initial = lambda md: [(u.variable.name, [d.name for d in u.dependencies]) for u in md.initialUnknowns]
        assert initial(a) == initial(b), name
        units = []
        for folder in (fmu_dir, native_dir):
            with zipfile.ZipFile(folder / f"{name}.fmu") as z:
                root = ElementTree.fromstring(z.read("modelDescription.xml"))
            units.append([(u.get("name"), [(x.tag, sorted(x.attrib.items())) for x in u])
                          for u in root.find("UnitDefinitions")])
        assert units[0] == units[1], name


def test_fmpy_validation_is_clean(native_dir):
    for name in NATIVE:
        assert validate_fmu(str(native_dir / f"{name}.fmu")) == [], name


def test_linux64_binaries_load_on_glibc_2_17(native_dir, tmp_path):
    for name in NATIVE:
        with zipfile.ZipFile(native_dir / f"{name}.fmu") as z:
            so = tmp_path / f"{name}.so"
            so.write_bytes(z.read(f"binaries/linux64/{name}.so"))
        dyn = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
        versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", dyn)}
        assert versions and max(versions) <= (2, 17), (name, sorted(versions))
        needed = subprocess.run(["objdump", "-p", str(so)], capture_output=True, text=True, check=True).stdout
        assert not re.search(r"NEEDED\s+libpython", needed)


# the sources-only build for the blocks whose C has the most in it: the mesh (geometry, tables,
# records, raise), the clutch (hysteresis memory) and a source (text parsed at prepare)
SOURCE_BUILDS = ("GearMesh", "Clutch", "TorqueSource")


@pytest.mark.slow
def test_sources_alone_build_with_a_plain_cc_and_give_the_same_numbers(native_dir, tmp_path):
    for name in SOURCE_BUILDS:
        unzipped = tmp_path / name
        with zipfile.ZipFile(native_dir / f"{name}.fmu") as z:
            z.extractall(unzipped)
        binary = unzipped / "binaries" / "linux64" / f"{name}.so"
        built = tmp_path / f"{name}.so"
        subprocess.run(["cc", "-std=c99", "-O2", "-shared", "-fPIC", "-I", str(unzipped / "sources"),
                        str(unzipped / "sources" / f"{name}.c"), "-o", str(built), "-lm"], check=True)
        shutil.copy(built, binary)  # the FMU now runs the library compiled from its sources
        repacked = tmp_path / f"{name}.fmu"
        with zipfile.ZipFile(repacked, "w") as z:
            for f in sorted(unzipped.rglob("*")):
                if f.is_file():
                    z.write(f, f.relative_to(unzipped).as_posix())
        params = CASES[name][-1]
        a = drive(native_dir / f"{name}.fmu", params, walk(name, n=300))
        b = drive(repacked, params, walk(name, n=300))
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name


def _host_plans(native_dir, tmp_path):
    args, expected = [], {}
    for name in NATIVE:
        fmu = native_dir / f"{name}.fmu"
        unzipped = tmp_path / name
        with zipfile.ZipFile(fmu) as z:
            z.extractall(unzipped)
        md, sets, gets, h, n = host_plan(fmu, nsteps=1000)
        args.append((unzipped, md, sets, gets, h, n))
        expected[name] = (md, sets, gets, h, n)
    return args, expected


def _parse(stdout):
    got = {}
    for line in stdout.split("\n"):
        parts = line.split()
        if len(parts) == 3:
            got.setdefault(parts[0], {})[int(parts[1])] = float(parts[2])
    return got


def test_c_host_with_an_empty_environment_runs_them_without_python(host, native_dir, tmp_path):
    plans, _ = _host_plans(native_dir, tmp_path)
    argv = [a for (d, md, sets, gets, h, n) in plans for a in host_args(d, md, sets, gets, h, n)]
    proc = subprocess.run([str(host), *argv], capture_output=True, text=True, env={}, timeout=120, cwd="/")
    assert proc.returncode == 0, proc.stderr
    assert f"done {len(NATIVE)}" in proc.stdout.split("\n")
    assert "host: python" not in proc.stderr and "host: mapped" not in proc.stderr, proc.stderr
    got = _parse(proc.stdout)
    for d, md, sets, gets, h, n in plans:
        name = md.modelName
        assert got[name] == fmpy_values(native_dir / f"{name}.fmu", md, sets, gets, h, n), name


@pytest.mark.slow
@pytest.mark.skipif(shutil.which(MINGW) is None or shutil.which("wine") is None,
                    reason="needs Debian's gcc-mingw-w64-x86-64 and wine64 (.ci/run installs them)")
def test_win64_dlls_under_wine_agree_with_linux64(native_dir, tmp_path):
    """A Windows host (tests/c_host/host.c built with mingw-w64) runs every native FMU's win64 DLL
    under Wine for 1000 steps.  Windows' libm is not glibc's (mingw-w64 links msvcrt's and its own
    math functions), so the bound is 1e-12 relative, not the bits (docs/native.md)."""
    import fmpy

    for name in NATIVE:  # nothing to install beside the DLL on a Windows machine
        with zipfile.ZipFile(native_dir / f"{name}.fmu") as z:
            (tmp_path / f"{name}.dll").write_bytes(z.read(f"binaries/win64/{name}.dll"))
        dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(tmp_path / f"{name}.dll")], capture_output=True,
                              text=True, check=True).stdout
        assert set(re.findall(r"DLL Name: (\S+)", dump)) <= {"KERNEL32.dll", "msvcrt.dll"}, name
    exe = tmp_path / "host.exe"
    subprocess.run([MINGW, "-O1", "-D__USE_MINGW_ANSI_STDIO=1", f"-I{fmpy.__file__.rsplit('/', 1)[0]}/c-code",
                    str(TESTS / "c_host" / "host.c"), "-o", str(exe), "-static-libgcc"], check=True)
    plans, _ = _host_plans(native_dir, tmp_path)
    argv = []
    for d, md, sets, gets, h, n in plans:
        a = host_args(d, md, sets, gets, h, n)
        a[0] = "Z:" + str(d).replace("/", "\\")
        argv += a
    env = {"WINEPREFIX": str(tmp_path / "wine"), "WINEDEBUG": "-all", "PATH": "/usr/bin:/bin",
           "HOME": str(tmp_path)}
    proc = subprocess.run(["wine", str(exe), *argv], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = _parse(proc.stdout.replace("\r", ""))
    for d, md, sets, gets, h, n in plans:
        name = md.modelName
        want = fmpy_values(native_dir / f"{name}.fmu", md, sets, gets, h, n)
        assert set(got[name]) == set(want), name
        for vr, v in want.items():
            assert got[name][vr] == pytest.approx(v, rel=1e-12, abs=1e-300), (name, vr)


@pytest.mark.parametrize("name, params", [
    ("Inertia", {"J": -1.0}), ("Inertia", {"J": 0.0}), ("Clutch", {"H2": 0.01}), ("Clutch", {"theta12": float("nan")}),
    ("LateralBearing", {"m": float("inf")}), ("SpringDamper", {"c": -3.5e-7}),
    ("TorqueSource", {"mode": 2, "table": "0 1; 0 2"}), ("TorqueSource", {"mode": 2, "table": "0 1; 1_"}),
    ("TorqueSource", {"mode": 1, "orders": "2 nan"}), ("TorqueSource", {"mode": 1, "orders": "1 2 3 4"}),
    ("SpeedSource", {"mode": 1, "table": "0 1; x 2"}), ("SpeedSource", {"mode": 1, "table": "0 1"}),
    ("GearMesh", {"ra_a": 0.02}), ("GearMesh", {"k_model": 4, "k_table": "1e8, -2e8"}),
    ("GearMesh", {"k_model": 2, "eps": 3.5}), ("GearMesh", {"internal": 1, "z_b": 10}),
    ("GearMesh", {"contact": 2, "ce_form": 1, "ce": 1e-5}), ("GearMesh", {"alpha": 1.2, "k_back": 1}),
    ("GearMesh", {"k_model": 3, "kc1": 3e8}),
])
def test_a_bad_parameter_is_refused_with_the_python_fmus_words(name, params, fmu_dir, native_dir, tmp_path):
    texts = []
    for folder in (fmu_dir, native_dir):
        proc = subprocess.run(
            [sys.executable, "-c", _REFUSE, str(folder / f"{name}.fmu"), json.dumps(params)], capture_output=True, text=True,
            timeout=60)
        assert proc.returncode == 0, proc.stderr
        texts.append(proc.stdout)
    assert texts[0] == texts[1], texts
    # a range or a rule names the parameter; the involute geometry's own ValueError (alpha beyond
    # its Newton's reach) names the quantity, in both builds
    assert f"{name}: parameter" in texts[0] or "GearPair: alpha" in texts[0], texts


# a child process: initialise with bad parameters, then try a step and a NaN input; print each
# call's status and every message logged (fmpy's logger prints them; here we catch them)
_REFUSE = r'''
import ctypes, json, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CoSimulation
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy.logging import addLoggerProxy
path, params = sys.argv[1], json.loads(sys.argv[2])
out = []
@fmi2CallbackLoggerTYPE
def logger(env, instance, status, category, message):
    out.append("log %d %s" % (status, message.decode()))
libc = ctypes.CDLL(None)
libc.calloc.restype = ctypes.c_void_p
cb = fmi2CallbackFunctions()
cb.logger, cb.allocateMemory, cb.freeMemory = logger, fmi2CallbackAllocateMemoryTYPE(libc.calloc), fmi2CallbackFreeMemoryTYPE(libc.free)
addLoggerProxy(ctypes.byref(cb))
md = read_model_description(path)
d = str(extract(path))
s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
s.component = s.fmi2Instantiate(b"x", fmi2CoSimulation, md.guid.encode(), ("file://" + d + "/resources").encode(), ctypes.byref(cb), 0, 1)
vr = {v.name: v.valueReference for v in md.modelVariables}
inp = next(v.valueReference for v in md.modelVariables if v.causality == "input")
calls = [("setup", lambda: s.fmi2SetupExperiment(s.component, 0, 0.0, 0.0, 0, 0.0)),
         ("enter", lambda: s.fmi2EnterInitializationMode(s.component))]
types = {v.name: v.type for v in md.modelVariables}
def setter(k, v):
    ref = (ctypes.c_uint * 1)(vr[k])
    if types[k] == "String":
        return lambda: s.fmi2SetString(s.component, ref, 1, (ctypes.c_char_p * 1)(v.encode()))
    if types[k] == "Integer":
        return lambda: s.fmi2SetInteger(s.component, ref, 1, (ctypes.c_int * 1)(v))
    return lambda: s.fmi2SetReal(s.component, ref, 1, (ctypes.c_double * 1)(v))
for k, v in params.items():
    calls.append(("set " + k, setter(k, v)))
calls += [("exit", lambda: s.fmi2ExitInitializationMode(s.component)),
          ("step", lambda: s.fmi2DoStep(s.component, 0.0, 1e-5, 1)),
          ("reset", lambda: s.fmi2Reset(s.component)),
          ("nan input", lambda: s.fmi2SetReal(s.component, (ctypes.c_uint * 1)(inp), 1, (ctypes.c_double * 1)(float("nan")))),
          ("after", lambda: s.fmi2SetupExperiment(s.component, 0, 0.0, 0.0, 0, 0.0))]
for name, call in calls:
    try:
        status = call()
    except Exception as e:
        status = getattr(e, "status", type(e).__name__)
    out.append("%s -> %s" % (name, status))
s.fmi2FreeInstance(s.component)
print("\n".join(out))
'''


def _stepper(path, params, name="x"):
    """An initialized instance of the FMU with these parameters, run(inputs, t0, h) -> the outputs
    before each step, and read() -> the outputs now (Real, then Integer as floats)."""
    md = read_model_description(str(path))
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    f.instantiate(loggingOn=True)
    vr = {v.name: v for v in md.modelVariables}
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    for k, v in params.items():
        if vr[k].type == "Integer":
            f.setInteger([vr[k].valueReference], [int(v)])
        elif vr[k].type == "String":
            f.setString([vr[k].valueReference], [v])
        else:
            f.setReal([vr[k].valueReference], [float(v)])
    f.exitInitializationMode()
    ins = [v.valueReference for v in md.modelVariables if v.causality == "input"]
    real = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    integer = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Integer"]

    def read():
        return list(f.getReal(real)) + [float(x) for x in f.getInteger(integer)]

    def run(inputs, t0, h=1e-4):
        rows, t = [], t0
        for u in inputs:
            f.setReal(ins, list(u))
            rows.append(read())
            f.doStep(t, h)
            t += h
        return np.array(rows)
    return f, run, read


@pytest.mark.parametrize("build", ["native", "python"])
@pytest.mark.parametrize("name", NATIVE)
def test_fmu_state_restores_the_run_bit_for_bit(name, build, native_dir, fmu_dir):
    """Save at t1, run to t2, restore, run to t2 again: the same bits; a serialized state restored in
    a fresh instance of the FMU goes on the same way; a corrupt or foreign buffer is refused by name.
    Both builds (the Python one through slave._pyfmu_get_state / _pyfmu_set_state)."""
    params = CASES[name][-1]
    u = walk(name, n=300)
    folder = native_dir if build == "native" else fmu_dir
    f, run, _ = _stepper(folder / f"{name}.fmu", params)
    run(u[:100], 0.0)
    state = f.getFMUState()
    blob = f.serializeFMUState(state)
    first = run(u[100:], 100 * 1e-4)
    f.setFMUState(state)
    again = run(u[100:], 100 * 1e-4)
    assert np.array_equal(first.view(np.uint64), again.view(np.uint64)), name
    f.freeFMUState(state)
    g, run_g, _ = _stepper(folder / f"{name}.fmu", {}, "fresh")
    restored = g.deserializeFMUState(blob)
    g.setFMUState(restored)
    moved = run_g(u[100:], 100 * 1e-4)
    assert np.array_equal(first.view(np.uint64), moved.view(np.uint64)), name
    bad = bytearray(blob)
    bad[20] ^= 0xFF  # inside the guid
    with pytest.raises(FMICallException):  # at deserialization (native) or when set (Python: its digest)
        g.setFMUState(g.deserializeFMUState(bytes(bad)))  # g is in the error state now, as after any refusal
    f.terminate()
    f.freeInstance()
    g.freeInstance()


@pytest.mark.parametrize("build", ["native", "python"])
def test_a_state_handed_to_free_instead_of_its_pointer_is_freed_with_a_warning(build, native_dir, fmu_dir):
    """fmusim 0.0.39 calls fmi2FreeFMUstate(c, state) where the standard has fmi2FMUstate* (a pointer
    to the state): the FMU freed the state's magic bytes as a pointer and crashed its host.  Now it
    tells the two apart (the magic is never a pointer), frees the state, logs a warning, and runs on."""
    import ctypes

    from systems.engines.fmu import Fmu

    f = Fmu((native_dir if build == "native" else fmu_dir) / "Inertia.fmu", "x")
    try:
        f.initialize(0.0, None, J=2e-3)
        f.set(tau_a=1.0)
        f.do_step(0.0, 1e-4)
        state = f.slave.getFMUState()
        raw = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)(
            ctypes.cast(f.slave.dll.fmi2FreeFMUstate, ctypes.c_void_p).value)
        assert raw(f.slave.component, state) == 0  # fmi2OK: freed; the warning goes to the logger
        assert any(st == "warning" and "given the FMU state itself, not a pointer to it" in m for st, m in f.messages), \
            f.messages
        f.do_step(1e-4, 1e-4)  # the instance goes on
        assert f.get("w") == pytest.approx(2 * 1e-4 / 2e-3, rel=1e-12)  # w = tau t / J
        kept = f.slave.getFMUState()
        f.slave.freeFMUState(kept)  # the standard's call still frees and clears
    finally:
        f.free()
