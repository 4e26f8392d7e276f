"""One build of the FMUs runs with any CPython from 3.8 on (issue 13, docs/portability.md).

The FMUs here are built once by a copy of the running CPython that is then removed, so the
interpreter recorded in them is gone, as on a user's machine.  They must give the running
CPython's numbers bit for bit: in fmpy under CPython 3.10, 3.12 and 3.13 (virtual environments
made here with fmpy and what it imports), and in the plain C host on the libpython of every
other version, found the ways a user would point at one.  With only an unsupported Python to
be found, fmi2Instantiate fails with the list of what was tried, and the host lives on.
Missing Pythons are skipped with the reason; the rest is what the machine has.
"""
from __future__ import annotations

import glob
import json
import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import fmpy
import pytest
from fmpy import read_model_description

from components.catalog import SPECS
from components.fmi.build import running_libpython
from components.mesh.contact import equivalent_mass, mesh_damping
from components.mesh.mesh import radii
from tests.support.c_host import INPUTS, fmpy_values, host_args, host_plan
from tests.support.paths import REPO, TESTS

HERE = TESTS

RUN_FMUS = HERE / "portable" / "run_fmus.py"

# A stiffness table whose mean, and the mesh damping c = 2 zeta sqrt(k_mean m_e) made from it,
# differ in the last bit between a plain left-to-right sum and the compensated sum() of CPython
# 3.12+: the FMUs' arithmetic must not depend on the version.
K_TABLE = [192409320.964, 131626557.114, 116728128.309, 90236111.247, 55388649.409, 54116728.564,
           119734079.315, 97769769.178]
TABLE_MESH = {"k_model": 4, "k_table": ", ".join(map(repr, K_TABLE)), "zeta": 0.05, "J_a": 1e-3, "J_b": 2e-3,
              "phi_a": 0.0018, "w_a": 10.0}  # just in contact and fast: the damping force shows in F


def find_python(minor: int) -> Path | None:
    """python3.<minor> of a pyenv installation or on PATH, if it has its shared library."""
    roots = [os.environ.get("PYENV_ROOT", ""), os.path.expanduser("~/.pyenv")]
    hits = [p for r in roots if r for p in sorted(glob.glob(f"{r}/versions/3.{minor}.*/bin/python3.{minor}"))]
    which = shutil.which(f"python3.{minor}")
    for exe in hits + ([which] if which else []):
        prefix = Path(exe).resolve().parents[1]
        if any(prefix.glob(f"{d}/libpython3.{minor}*.so.1.0") for d in ("lib", "lib64", "lib/*-linux-gnu")):
            return Path(exe)
    return None


def need_python(minor: int) -> Path:
    exe = find_python(minor)
    if exe is None:
        pytest.skip(f"no CPython 3.{minor} with a shared libpython on this machine")
    return exe


@pytest.fixture(scope="session")
def hidden_build(tmp_path_factory):
    """(folder of FMUs, folder of them unzipped): built by a copy of the running CPython, removed after."""
    lib = running_libpython()
    prefix = Path(sys.base_prefix)
    if not lib or not Path(lib).is_relative_to(prefix):
        pytest.skip("the running CPython has no shared libpython under its prefix to copy")
    root = tmp_path_factory.mktemp("hidden")
    copy = root / "python"
    ver = f"python{sys.version_info.major}.{sys.version_info.minor}"
    # the interpreter, its library, headers and standard library (not its site-packages: the build
    # gets fmpy and PythonFMU through PYTHONPATH)
    stdlib = [p.relative_to(prefix) for p in (prefix / "lib" / ver).iterdir() if p.name != "site-packages"]
    parts = [Path("bin", ver), Path("lib", Path(lib).name), Path("include", ver), *stdlib]
    for part in parts:  # hard links where the file system allows (instant), else a copy
        (copy / part).parent.mkdir(parents=True, exist_ok=True)
        if subprocess.run(["cp", "-al", str(prefix / part), str(copy / part)], capture_output=True).returncode:
            subprocess.run(["cp", "-a", str(prefix / part), str(copy / part)], check=True)
    fmus = root / "fmus"
    site = {str(Path(m.__file__).resolve().parents[1]) for m in (fmpy, __import__("pythonfmu"))}
    env = {"PATH": "/usr/bin:/bin", "LD_LIBRARY_PATH": str(copy / "lib"),
           "PYTHONPATH": os.pathsep.join([str(REPO), *sorted(site)])}
    proc = subprocess.run([str(copy / "bin" / ver), "-m", "components.fmi.build", "--dest", str(fmus)],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    shutil.rmtree(copy)
    unzipped = root / "unzipped"
    for name in SPECS:
        with zipfile.ZipFile(fmus / f"{name}.fmu") as z:
            z.extractall(unzipped / name)
    recorded = (unzipped / "Inertia" / "resources" / "pyfmu_python.txt").read_text().split("\n")
    assert recorded[0].startswith(str(copy)) and not Path(recorded[0]).exists()  # the build's Python is gone
    return fmus, unzipped


def _run_fmus(python, plan_file):
    proc = subprocess.run([str(python), str(RUN_FMUS), str(plan_file)], capture_output=True, text=True, timeout=300,
                          cwd="/", env={"PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr[-4000:]
    return json.loads(proc.stdout.splitlines()[-1])


@pytest.fixture(scope="session")
def fmpy_plan(hidden_build, tmp_path_factory):
    """Every FMU with the inputs of test_c_host, and a GearMesh on a stiffness table; and the
    running CPython's outputs for them, through the same script."""
    _, unzipped = hidden_build
    h, n = 1e-5, 10
    plan = [{"dir": str(unzipped / name), "instance": name, "set": dict(INPUTS[name]), "h": h, "n": n}
            for name in sorted(SPECS)]
    plan.append({"dir": str(unzipped / "GearMesh"), "instance": "GearMeshTable", "set": {**TABLE_MESH}, "h": h, "n": n})
    path = tmp_path_factory.mktemp("plan") / "plan.json"
    path.write_text(json.dumps(plan))
    ref = _run_fmus(sys.executable, path)
    # the numbers mean something: Inertia, J = 2, net torque 3 N.m, 10 steps of 1e-5 s
    assert float.fromhex(ref["values"]["Inertia"]["w"]) == pytest.approx(3.0 / 2.0 * n * h, rel=1e-12)
    plain = 0.0
    for k in K_TABLE:
        plain += k
    rb_a, rb_b = radii(SPECS["GearMesh"].defaults())
    m_e = equivalent_mass(rb_a, TABLE_MESH["J_a"], rb_b, TABLE_MESH["J_b"])
    c_plain, c_comp = (mesh_damping(TABLE_MESH["zeta"], s / len(K_TABLE), m_e) for s in (plain, math.fsum(K_TABLE)))
    assert c_plain != c_comp  # the table tells a compensated sum from a plain one
    return path, ref


@pytest.fixture(scope="session")
def venv_python(tmp_path_factory):
    """venv_python(minor) -> the python of a virtual environment of CPython 3.<minor> with fmpy
    (the running one's version) and what it imports: attrs, lxml, numpy (not fmpy's other
    dependencies, cmake, jinja2, nbformat: running an FMU needs none).  One per session; pip
    fetches from the package index the first time and from its cache after."""
    made = {}

    def make(minor):
        if minor not in made:
            base = need_python(minor)
            env_dir = tmp_path_factory.mktemp(f"venv3{minor}")
            # no pip of its own (ensurepip costs seconds): this interpreter's pip installs into it
            subprocess.run([str(base), "-m", "venv", "--without-pip", str(env_dir)], check=True, timeout=300)
            py = env_dir / "bin" / "python"
            proc = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--quiet", "--no-deps",
                                   "--no-compile", f"fmpy=={fmpy.__version__}", "attrs", "lxml", "numpy"],
                                  capture_output=True, text=True, timeout=600)
            assert proc.returncode == 0, proc.stderr[-3000:]
            made[minor] = py
        return made[minor]

    return make


@pytest.mark.slow
# 3.13, the newest; 3.10's and 3.12's libpython are held by the C host test below (the suite's time)
@pytest.mark.parametrize("minor", [13])
def test_fmus_in_fmpy_under_other_pythons(minor, venv_python, fmpy_plan):
    if minor == sys.version_info.minor:
        pytest.skip(f"3.{minor} is the reference itself")
    plan, ref = fmpy_plan
    got = _run_fmus(venv_python(minor), plan)
    assert got["python"].startswith(f"3.{minor}.")
    for name, values in ref["values"].items():
        assert got["values"][name] == values, name  # bit for bit


# -- the plain C host, on the libpython of another version ------------------------------------------
@pytest.fixture(scope="session")
def c_reference(hidden_build):
    """(host arguments for every FMU, expected values per FMU and value reference): the inputs of
    test_c_host (the Real ones: the host sets Reals only), outputs from fmpy in this process."""
    fmus, unzipped = hidden_build
    args, expected = [], {}
    for name in sorted(SPECS):
        md, sets, gets, h, n = host_plan(fmus / f"{name}.fmu")
        args += host_args(unzipped / name, md, sets, gets, h, n)
        expected[name] = fmpy_values(fmus / f"{name}.fmu", md, sets, gets, h, n)
    return args, expected


def _host_run(host, args, env, prefix=()):
    proc = subprocess.run([*prefix, str(host), *args], capture_output=True, text=True, timeout=120, cwd="/",
                          env={"PATH": "/usr/bin:/bin", **env})
    python = [line.split()[2:] for line in proc.stderr.splitlines() if line.startswith("host: python ")]
    got = {}
    for line in proc.stdout.splitlines():
        parts = line.split()
        if len(parts) == 3:
            got.setdefault(parts[0], {})[int(parts[1])] = float(parts[2])
    return proc, (python[0] if python else None), got


def _point_at(how, minor, unzipped, tmp_path):
    """Environment (and FMU folders) that make the host find CPython 3.<minor> the way `how` says."""
    exe = need_python(minor)
    prefix = exe.resolve().parents[1]
    home = tmp_path / "home"  # an empty HOME: the FMU finds no pyenv by itself
    home.mkdir()
    env = {"HOME": str(home)}
    if how == "library path":
        env["LD_LIBRARY_PATH"] = str(prefix / "lib")
    elif how == "executable":
        env["BACKLASH_FMU_PYTHON"] = str(exe)
    elif how == "library file":
        env["BACKLASH_FMU_PYTHON"] = str(prefix / "lib" / f"libpython3.{minor}.so.1.0")
    elif how == "resources/python.txt":
        copy = tmp_path / "fmus"
        shutil.copytree(unzipped, copy)
        for name in SPECS:
            f = copy / name / "resources" / "python.txt"
            f.write_text(f.read_text() + f"{prefix}\n")
        return env, copy
    return env, unzipped


@pytest.mark.parametrize("minor, how", [(12, "library path"), (13, "executable"), (10, "resources/python.txt"),
                                        (8, "library file"), (9, "executable")])
def test_every_fmu_in_the_c_host_on_another_libpython(minor, how, host, hidden_build, c_reference, tmp_path):
    if minor == sys.version_info.minor:
        pytest.skip(f"3.{minor} is the reference itself")
    args, expected = c_reference
    env, folder = _point_at(how, minor, hidden_build[1], tmp_path)
    args = [a.replace(str(hidden_build[1]), str(folder)) for a in args]
    proc, python, got = _host_run(host, args, env)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert python is not None and python[0].startswith(f"3.{minor}."), proc.stderr[-2000:]
    assert f"done {len(SPECS)}" in proc.stdout
    for name, values in expected.items():
        assert got[name] == values, name  # bit for bit


def test_the_c_host_finds_a_python_by_itself(host, hidden_build, c_reference):
    """Nothing named, the build's Python gone: whatever the search finds (on this machine a
    system libpython on the library path, or pyenv's) runs the FMUs with the same numbers."""
    args, expected = c_reference
    proc, python, got = _host_run(host, args, {})
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert tuple(map(int, python[0].split(".")[:2])) >= (3, 8)
    for name, values in expected.items():
        assert got[name] == values, name


# -- only an unsupported Python ------------------------------------------------------------------
SYSTEM_LIB_DIRS = ["/usr/lib", "/usr/lib64", "/usr/local/lib", "/usr/local/lib64", "/lib", "/lib64",
                   "/usr/lib/*-linux-gnu", "/lib/*-linux-gnu", "/opt/conda/lib"]


def _fake_old_python(tmp_path):
    """A libpython that says it is 3.7, for a machine without a real one."""
    src = tmp_path / "fake.c"
    src.write_text('const char *Py_GetVersion(void) { return "3.7.0 (fake)"; }\n')
    lib = tmp_path / "libpython3.7m.so.1.0"
    subprocess.run(["cc", "-shared", "-fPIC", str(src), "-o", str(lib)], check=True)
    return lib


def test_only_an_unsupported_python(host, hidden_build, tmp_path):
    """In a mount namespace where the system's libpython files read as empty, HOME is empty and
    the build's Python is gone, the user names CPython 3.7: fmi2Instantiate fails, naming every
    candidate and why, and the host returns normally."""
    if shutil.which("unshare") is None or subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode:
        pytest.skip("no mount namespace here (unshare -m) to hide the system's libpython")
    old = find_python(7)
    old_lib = (next(old.resolve().parents[1].glob("lib/libpython3.7*.so.1.0")) if old else _fake_old_python(tmp_path))
    system_libs = sorted({str(Path(p).resolve()) for d in SYSTEM_LIB_DIRS for p in glob.glob(f"{d}/libpython3*.so*")
                          if Path(p).resolve().is_file()})
    hide = "".join(f"mount --bind /dev/null {lib} && " for lib in system_libs)
    home = tmp_path / "home"
    home.mkdir()
    fmus, unzipped = hidden_build
    md, sets, gets, h, n = host_plan(fmus / "Inertia.fmu")
    args = host_args(unzipped / "Inertia", md, sets, gets, h, n)
    env = {"HOME": str(home), "BACKLASH_FMU_PYTHON": str(old_lib)}
    proc, python, _ = _host_run(host, args, env, prefix=["unshare", "-m", "sh", "-c", hide + 'exec "$@"', "sh"])
    assert proc.returncode == 1, proc.stderr[-4000:]  # an orderly exit: no crash, no abort
    err = proc.stderr
    assert python is None  # no interpreter was started
    assert "no usable Python for this FMU" in err and "fmi2Instantiate returned NULL" in err
    assert f"$BACKLASH_FMU_PYTHON = {old_lib}" in err and "is Python 3.7" in err and "older than 3.8" in err
    assert "the build's" in err and "No such file" in err  # the removed copy
    assert "on the library path" in err and "usual places" in err and "libpython3.so on the library path" in err
    if system_libs:  # tried and refused (they read as empty here), not skipped in silence
        assert "file too short" in err
