"""Shared fixtures: the FMUs are built once per test session by the project's own build; the
foreign spring and inertia FMUs and the plain C host are built once per session from their sources here."""
from __future__ import annotations

import importlib.util
import os
import subprocess
from pathlib import Path

import fmpy
import pytest

from components.fmi.build import build
from systems.engines.fmu import Fmu
from systems.model import System

HERE = Path(__file__).parent


def pytest_xdist_auto_num_workers(config):
    """-n auto: one worker more than the cores this process may use.  Much of the suite waits on
    child processes (the CLI, FMUs under other Pythons, study workers), and the extra worker
    fills those waits: on 2 cores the suite took 278 s with three workers against 307 s with two.
    PYTEST_XDIST_AUTO_NUM_WORKERS, if set, still decides (xdist's own rule)."""
    if "PYTEST_XDIST_AUTO_NUM_WORKERS" in os.environ:
        return None
    return len(os.sched_getaffinity(0)) + 1


def pytest_collection_modifyitems(config, items):
    """The slow tests first (a stable sort keeps the rest in file order): with a worker per core
    (-n auto) the long ones start at once and the short ones fill in around them, instead of
    one worker finishing a long test alone while the other idles.  Each test stands alone, so
    the order is free."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


def shared_build(tmp_path_factory, worker_id, name, make):
    """A folder that make(folder) fills once per test session: under xdist the workers share one
    (the first to take the lock builds it, in the session's own temporary folder), alone a
    folder of this process's own."""
    if worker_id == "master":
        dest = tmp_path_factory.mktemp(name)
        make(dest)
        return dest
    import fcntl

    root = tmp_path_factory.getbasetemp().parent  # the session's, shared by its workers
    dest, done = root / name, root / f"{name}.done"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            dest.mkdir(exist_ok=True)
            make(dest)
            done.write_text("built\n")
    return dest


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory, worker_id):
    return shared_build(tmp_path_factory, worker_id, "fmus", lambda d: build(dest=d, quiet=True))


@pytest.fixture(scope="session")
def native_dir(tmp_path_factory, worker_id):
    """The native block FMUs (components.fmi.c), built once per session by the project's own build."""
    from components.fmi.c.export import build as build_native

    return shared_build(tmp_path_factory, worker_id, "native", lambda d: build_native(dest=d, quiet=True))


@pytest.fixture(scope="session")
def native3_dir(tmp_path_factory, worker_id):
    """The native block FMUs as FMI 3.0 co-simulation FMUs, linux only (the win64 build of the same
    sources is the FMI 2.0 one's, held to linux64 under Wine in tests/fmi/test_native.py), and of
    the blocks in FMI3_BLOCKS: the driveline's, and the lateral bearing's Real-only interface
    (the suite's time; every block builds and validates alike: docs/native.md)."""
    from components.fmi.c.export import build as build_native

    return shared_build(tmp_path_factory, worker_id, "native3",
                        lambda d: build_native(FMI3_BLOCKS, dest=d, quiet=True, win64=False, fmi=3))


FMI3_BLOCKS = ["Clutch", "GearMesh", "Inertia", "Load", "SpringDamper", "TorqueSource", "LateralBearing"]


@pytest.fixture(scope="session")
def py3_dir(tmp_path_factory, worker_id):
    """The Python block FMUs as FMI 3.0 co-simulation FMUs (build --fmi3), of the blocks in
    PY3_BLOCKS: the driveline's, both event blocks among them (early return; the suite's time;
    all 11 build and validate alike: docs/portability.md)."""
    return shared_build(tmp_path_factory, worker_id, "py3", lambda d: build(PY3_BLOCKS, dest=d, quiet=True, fmi=3))


PY3_BLOCKS = ["Clutch", "GearMesh", "Inertia", "SpringDamper", "Load", "TorqueSource"]  # the driveline's blocks


@pytest.fixture
def load(fmu_dir):
    """load(block, instance=None, **parameters) -> an initialized Fmu, freed after the test."""
    made = []

    def _load(block, instance=None, start_time=0.0, **params):
        f = Fmu(fmu_dir / f"{block}.fmu", instance or block)
        made.append(f)
        f.initialize(start_time, None, **params)
        return f

    yield _load
    for f in made:
        f.free()


def _build_foreign(module, function, dest):
    """Run a tests/foreign builder, loaded from its file (not imported from a path entry)."""
    spec = importlib.util.spec_from_file_location(module, HERE / "foreign" / f"{module}.py")
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    return getattr(builder, function)(dest)


@pytest.fixture(scope="session")
def foreign_fmu(tmp_path_factory):
    """ForeignSpring.fmu: the hand-written C spring-damper of tests/foreign, packaged as another
    tool would export it."""
    return _build_foreign("foreign_spring", "build_foreign_spring", tmp_path_factory.mktemp("foreign"))


@pytest.fixture(scope="session")
def foreign_inertia(tmp_path_factory):
    """ForeignInertia.fmu: the hand-written C inertia of tests/foreign (the library's Inertia
    scheme term for term)."""
    return _build_foreign("foreign_inertia", "build_foreign_inertia", tmp_path_factory.mktemp("foreign_inertia"))


@pytest.fixture(scope="session")
def host(tmp_path_factory):
    """The plain C host of tests/c_host (no Python in it), compiled against fmpy's FMI headers."""
    exe = tmp_path_factory.mktemp("host") / "host"
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["cc", "-O1", "-Wall", f"-I{headers}", str(HERE / "c_host" / "host.c"), "-o", str(exe), "-ldl"],
                   check=True)
    ldd = subprocess.run(["ldd", str(exe)], capture_output=True, text=True).stdout
    assert "python" not in ldd  # the host itself knows nothing of Python
    return exe


@pytest.fixture
def overflow_system():
    """A speed source whose ramp dwdt = 1e308 rad/s^2 makes w overflow to inf at t = 1.798 s
    (step 1 ms), driving an inertia through a spring: the failure the engines must report."""
    return System("overflow", {
        "src": {"type": "SpeedSource", "params": {"w0": 0.0, "dwdt": 1e308}},
        "shaft": {"type": "SpringDamper", "params": {"c": 1.0}},
        "J": {"type": "Inertia", "params": {"J": 1.0}}},
        ["src.phi -> shaft.phi_a", "src.w -> shaft.w_a", "J.phi -> shaft.phi_b", "J.w -> shaft.w_b",
         "shaft.tau_a -> src.tau_a", "shaft.tau_b -> J.tau_a"],
        record=["src.w", "J.w"], step=1e-3, stop=3.0, output_interval=1e-2)


@pytest.fixture
def pair_system():
    """pair_system(spring=None, **system_keywords) -> two inertias, a spring-damper between them
    and a torque source: the small system the validation, swap and SSP tests change."""
    def make(spring=None, **kw):
        blocks = {
            "J1": {"type": "Inertia", "params": {"J": 2e-3}},
            "J2": {"type": "Inertia", "params": {"J": 5e-3, "phi_start": 1e-3}},
            "spring": spring or {"type": "SpringDamper", "params": {"c": 4e4, "d": 0.3}},
            "src": {"type": "TorqueSource", "params": {"tau0": 1.0, "A1": 0.5, "f1": 30.0}},
        }
        return System("pair", blocks, [
            "J1.phi -> spring.phi_a", "J1.w -> spring.w_a", "J2.phi -> spring.phi_b", "J2.w -> spring.w_b",
            "spring.tau_a -> J1.tau_a", "spring.tau_b -> J2.tau_a", "src.tau -> J1.tau_b"],
            record=["J1.phi", "J2.phi", "J2.w", "spring.tau_a"], step=1e-5, stop=0.05, output_interval=1e-4, **kw)
    return make
