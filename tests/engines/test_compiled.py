"""Engine `compiled`: the system's kernels in one numba loop, the FMU co-simulation's twin.
The full default horizons are held bit for bit against the FMU path's references in
tests/verification/test_regression.py; here: short runs against the FMUs directly (every recorded variable,
the bond energies), a Johnson/friction mesh, the disk cache of a second process, a failure
that names the block, Ctrl-C keeping the rows, and a foreign FMU refused in one line."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

pytest.importorskip("numba")

from systems.results import Results  # noqa: E402
from systems.engines.compiled import NotCompilable, compilable, run_compiled  # noqa: E402
from systems.engines.cosim import run_cosim
from systems.engines.fmu_master import run_fmu_compiled
from systems.engines.protocol import RunFailed  # noqa: E402
from systems.topologies import antibacklash, driveline, powersplit  # noqa: E402
from tests.support.paths import REPO



def _same(a, b):
    assert np.array_equal(a.time, b.time)
    for name in b.names:
        assert np.array_equal(a[name], b[name]), name
    assert a.meta["bonds"] == b.meta["bonds"]


@pytest.mark.parametrize("system", [
    driveline.build(stop=0.05), antibacklash.build(stop=0.004), antibacklash.build(stop=0.004, reverse=1),
    powersplit.build(stop=0.01)], ids=["driveline", "antibacklash", "antibacklash-reverse", "powersplit"])
@pytest.mark.slow
def test_equals_the_fmu_cosimulation_bit_for_bit(system, fmu_dir):
    # the driveline against the Python master itself; the rest against our C master over the same
    # FMUs, the Python master's twin to the bit (tests/engines/test_fmu_master.py), in a fraction of its time
    master = run_cosim if system.name == "driveline" else run_fmu_compiled
    _same(run_compiled(system), master(system, fmu_dir))


@pytest.mark.slow
def test_memory_laws_equal_too(fmu_dir):
    """Johnson approach-speed memory, tooth friction and the mirrored back flank in one mesh."""
    s = antibacklash.build(stop=0.004)
    for m in ("mesh12", "mesh13"):
        s.blocks[m].params.update(contact="johnson", ce=0.7, mu_model="dowson")
        s.record += [f"{m}.E_diss", f"{m}.E_fric", f"{m}.v_minus", f"{m}.state"]
    _same(run_compiled(s), run_fmu_compiled(s, fmu_dir))


@pytest.mark.slow
def test_mesh_laws_equal_too(fmu_dir):
    """The optional mesh laws: six-harmonic STE with damping on the line of action always
    (unclipped), and Modelica's ElastoBacklash law without the clip."""
    s = antibacklash.build(stop=0.004)
    s.blocks["mesh12"].params.update(contact="viscous", damping="always", clip="off", e1=2e-6, e2=1e-6,
                                     e_phase2=0.4, e5=5e-7, e_phase5=-1.3, e6=3e-7)
    s.blocks["mesh13"].params.update(contact="elasto_backlash", clip="off", e3=1e-6)
    s.record += ["mesh12.E_diss", "mesh13.E_diss", "mesh12.x_dot", "mesh13.F"]
    _same(run_compiled(s), run_fmu_compiled(s, fmu_dir))


def test_a_foreign_block_is_refused_in_one_line(tmp_path):
    s = driveline.build(stop=0.01)
    s.blocks["input_shaft"].fmu = str(tmp_path / "Other.fmu")
    why = compilable(s)
    assert "\n" not in why and "input_shaft" in why and "another tool's FMU" in why
    with pytest.raises(NotCompilable):
        run_compiled(s)


def test_a_failure_names_the_block_and_keeps_the_rows(tmp_path, overflow_system):
    """A speed ramp to 1e308 rad/s^2 overflows at t = 1.798 s: named, rows up to it kept."""
    s = overflow_system
    csv = tmp_path / "results.csv"
    with pytest.raises(RunFailed) as info:
        run_compiled(s, csv_path=csv)
    msg = str(info.value)
    assert "block 'src'" in msg and "w" in msg and "t = 1.798" in msg, msg
    on_disk = Results.read(csv)
    assert on_disk.time[-1] == pytest.approx(1.79, abs=1e-9)
    assert len(info.value.results.time) == len(on_disk.time)


SECOND = textwrap.dedent("""
    import json, sys
    from systems.engines import compiled as C
    from systems.model import System
    from components.jit import _TWINS
    # a small system (no GearMesh, whose kernels are most of a first compile): the claim is the
    # cache's, not a topology's
    s = System("pair", {"J1": {"type": "Inertia", "params": {"J": 2e-3}},
                        "J2": {"type": "Inertia", "params": {"J": 5e-3, "phi_start": 1e-3}},
                        "spring": {"type": "SpringDamper", "params": {"c": 4e4, "d": 0.3}},
                        "src": {"type": "TorqueSource", "params": {"tau0": 1.0}}},
               ["J1.phi -> spring.phi_a", "J1.w -> spring.w_a", "J2.phi -> spring.phi_b", "J2.w -> spring.w_b",
                "spring.tau_a -> J1.tau_a", "spring.tau_b -> J2.tau_a", "src.tau -> J1.tau_b"],
               record=["J2.phi"], step=1e-5, stop=1e-3)
    C.run_compiled(s)
    chunk, _ = C.load(C.Plan(s))
    print(json.dumps({"hits": sum(chunk.stats.cache_hits.values()), "misses": sum(chunk.stats.cache_misses.values()),
                      "kernels_compiled": sum(sum(d.stats.cache_misses.values()) for d in _TWINS.values())}))
""")


@pytest.mark.slow
def test_a_second_process_compiles_nothing(tmp_path):
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    runs = [json.loads(subprocess.run([sys.executable, "-c", SECOND], capture_output=True, text=True, env=env,
                                      cwd=REPO, timeout=600, check=True).stdout.splitlines()[-1]) for _ in range(2)]
    assert runs[0]["misses"] == 1 and runs[0]["kernels_compiled"] > 0  # the first process compiled
    assert runs[1] == {"hits": 1, "misses": 0, "kernels_compiled": 0}


INTERRUPTED = textwrap.dedent("""
    import sys
    from systems.topologies import driveline
    from systems.engines.compiled import run_compiled, load, Plan
    from systems.engines.protocol import RunInterrupted
    s = driveline.build(stop=2000.0, output_interval=1e-2)
    load(Plan(s))  # compiled before the run starts, so the signal lands inside the loop
    print("running", flush=True)
    try:
        run_compiled(s, csv_path=sys.argv[1], chunk_steps=20000)
    except RunInterrupted as e:
        print("kept", len(e.results.time), flush=True)
""")


def test_ctrl_c_keeps_the_rows_recorded_so_far(tmp_path):
    csv = tmp_path / "results.csv"
    proc = subprocess.Popen([sys.executable, "-c", INTERRUPTED, str(csv)], stdout=subprocess.PIPE, text=True,
                            cwd=REPO)
    assert proc.stdout.readline().strip() == "running"
    # the signal once the loop writes rows (run_compiled still compiles the kernels' checks
    # after load(): a fixed sleep landed inside numba's compiler on a loaded machine)
    deadline = time.time() + 300
    while time.time() < deadline and not (csv.exists() and csv.stat().st_size > 20_000):
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=120)
    kept = int(out.split()[-1])
    assert kept > 10
    rows = Results.read(csv)
    assert len(rows.time) == kept and rows.time[-1] < 2000.0
    assert np.all(np.isfinite(rows["gear.a"]))


def test_the_cli_keeps_an_interrupted_run(tmp_path):
    """SIGTERM during `run`: exit 130, error.txt says so, the rows and the metrics of what ran stay."""
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "systems", "driveline", "--stop", "5000", "--set",
                             "output_interval=0.01", "--set", "t_settle=0", "--out", str(out), "--no-progress",
                             "--no-plots"], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    csv = out / "results.csv"
    deadline = time.time() + 300
    while time.time() < deadline and not (csv.exists() and csv.stat().st_size > 50_000):
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert (out / "error.txt").read_text().startswith("interrupted at t = ")  # where it stopped
    rows = Results.read(csv)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["stop_s"] == rows.time[-1] < 5000 and metrics["engine"] == "compiled"


@pytest.mark.parametrize("step, warned", [(None, False), (5e-5, True)])
def test_an_under_resolved_run_says_so(tmp_path, step, warned):
    """At 5e-5 s the driveline's ~100 us contacts last 2 steps (a drop test loses 90 % of its
    restitution at 2 steps per contact); at the default step they last ~20: the run warns at 5e-5,
    in its summary and in metrics.json, and not at the default."""
    out = tmp_path / "run"
    args = ["--set", f"step={step}"] if step else []
    proc = subprocess.run([sys.executable, "-m", "systems", "driveline", *args, "--out", str(out), "--no-progress",
                           "--no-plots"], capture_output=True, text=True, cwd=REPO, timeout=600)
    assert proc.returncode == 0, proc.stderr
    res = json.loads((out / "metrics.json").read_text())["resolution"]
    assert bool(res["warnings"]) == warned and ("warning: under-resolved" in proc.stdout) == warned
    mesh = res["meshes"]["mesh"]
    assert mesh["contacts"] > 10  # the gear rattles: there are contacts to judge
    assert (mesh["short_fraction"] > 0.5) == warned


MEMORY_KERNELS = textwrap.dedent("""
    from components.kernel import kernel


    @kernel
    def evaluate(P, S, t, u):
        return (u[0],), ()


    @kernel
    def update_int(P, S, t, h, u, y, z):
        return (S[0] + 1,)


    @kernel
    def update_float(P, S, t, h, u, y, z):
        return (S[0] + 0.5,)  # an int in initial()'s memory that turns float
""")

MEMORY_CHECK = textwrap.dedent("""
    import importlib.util, json, sys
    from types import SimpleNamespace
    # the module loaded from its file (numba caches by the file), registered as kernels before
    # the numba twins are built
    spec = importlib.util.spec_from_file_location("memory_kernels", sys.argv[1] + "/memory_kernels.py")
    m = importlib.util.module_from_spec(spec)
    sys.modules["memory_kernels"] = m
    spec.loader.exec_module(m)
    from components.kernel import keep_start
    from systems.engines.compiled import memory_type_error
    why = {name: memory_type_error("blk", SimpleNamespace(evaluate=m.evaluate, update=up, start=keep_start),
                                   False, True, (1.0,), (0,), (0.0,))
           for name, up in (("int", m.update_int), ("float", m.update_float))}
    print(json.dumps(why))
""")


def test_memory_that_changes_type_is_refused_before_the_loop_compiles(tmp_path):
    """The check runs on the kernels compiled for the loop's argument types, before the loop is
    compiled and cached (it used to read only the overloads a compile had left, none from the cache)."""
    (tmp_path / "memory_kernels.py").write_text(MEMORY_KERNELS)
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    out = subprocess.run([sys.executable, "-c", MEMORY_CHECK, str(tmp_path)], capture_output=True, text=True,
                         env=env, cwd=REPO, timeout=300)
    assert out.returncode == 0, out.stderr
    why = json.loads(out.stdout.strip().splitlines()[-1])
    assert why["int"] is None
    assert "block 'blk'" in why["float"] and "update_float returns its memory as" in why["float"]
    assert "initial() gave" in why["float"] and "float64" in why["float"] and "int64" in why["float"], why
