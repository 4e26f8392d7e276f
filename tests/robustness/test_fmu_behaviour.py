"""Our FMUs under the FMI 2.0 calling sequence and status semantics, driven through fmpy in child
processes (tests/robustness/fmu_cases.py): every refused call is fmi2Error with a message naming
the block, the variable (or call) and the value; after an error no call answers fmi2OK (no stale
values) until fmi2Reset; malformed resource URIs and a wrong GUID are named at fmi2Instantiate.
Also: two builds of one block in one process each run their own code, and instantiate/free
cycles with fresh unzip folders keep memory and memory maps flat (the full 10 000 cycles:
scripts/fmu_cycles.py)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent
REPO = HERE.parents[1]

# case -> fragments that must all be in the logged messages ("" for a case that must succeed)
EXPECT = {
    "exit_without_enter": ["Inertia 'x': fmi2ExitInitializationMode: not allowed in the state 'instantiated'"],
    "enter_twice": ["fmi2EnterInitializationMode: not allowed in the state 'initialization mode'"],
    "step_before_init": ["Inertia 'x': fmi2DoStep: not allowed in the state 'instantiated'"],
    "outputs_before_init": ["Inertia 'x': fmi2GetReal: outputs are known from fmi2EnterInitializationMode on"],
    "step_after_terminate": ["fmi2DoStep: not allowed in the state 'terminated'"],
    "terminate_twice": ["fmi2Terminate: not allowed in the state 'terminated'"],
    "setup_after_init": ["fmi2SetupExperiment: not allowed in the state 'slave initialized'"],
    "get_unknown_vr": ["Inertia 'x': fmi2GetReal: no variable with value reference 99999"],
    "set_unknown_vr": ["Inertia 'x': fmi2SetReal: no variable with value reference 99999"],
    "get_integer_of_real": ["value reference 0 is J, a Real variable, not Integer"],
    "set_output": ["Inertia 'x': fmi2SetReal: phi is an output", "1.0"],
    "set_J_after_init": ["Inertia 'x': fmi2SetReal: parameter J is fixed", "value 2.0 refused"],
    "set_k_table_after_init": ["GearMesh 'x': fmi2SetString: parameter k_table is fixed", "'1e8, 3e8'"],
    "set_k_model_after_init": ["GearMesh 'x': fmi2SetInteger: parameter k_model is fixed", "value 1 refused"],
    "set_J_in_init_mode": "",
    "step_zero": ["Inertia 'x': fmi2DoStep: communicationStepSize = 0.0", "allowed: a finite number > 0 s"],
    "step_negative": ["communicationStepSize = -1e-05"],
    "step_nan": ["communicationStepSize = nan"],
    "step_inf": ["communicationStepSize = inf"],
    "time_nan": ["currentCommunicationPoint = nan is not finite"],
    "nan_input": ["SpringDamper 'x': fmi2SetReal: input phi_a = nan is not finite"],
    "inf_input": ["GearMesh 'x': fmi2SetReal: input w_a = -inf is not finite"],
    "reset_after_error": ["parameter J is fixed"],
    "tip_below_base": ["GearMesh 'x': GearMesh: parameter ra_a = 0.04 is out of range; allowed: above the base radius 0.05 m"],
    "k_table_underscore": ["GearMesh: parameter k_table = '1e8, 1_0e8' is out of range"],
    "wrong_guid": ["Inertia: fmi2Instantiate: fmuGUID = \"{00000000-0000-0000-0000-000000000000}\" is not this FMU's GUID"],
    "uri_bad_hex": ["\"file:///tmp/a%zzb/resources\" is not a valid file URI: a '%' is not followed by two hex digits"],
    "uri_nul": ["is not a valid file URI: it encodes a NUL character (%00)"],
    "uri_trailing_percent": ["\"file:///tmp/resources%\" is not a valid file URI: a '%' is not followed by two hex"],
    "uri_other_scheme": ["is not a valid file URI: its scheme is not file:"],
    "uri_encoded_ok": "",
    "uri_too_long": ["is not a valid file URI: it names a path longer than 3900 bytes (decoded)"],
    "uri_non_utf8": "",
    "free_twice": "",
    "call_after_free": [],  # fmi2Error, and nothing to log through: the instance is gone
}



def run_cases(fmu_dir, names, tmp):
    proc = subprocess.run([sys.executable, str(HERE / "fmu_cases.py"), str(fmu_dir), *names], capture_output=True,
                          text=True, timeout=300, cwd=REPO, env=dict(os.environ, PYTHONPATH=str(REPO), TMPDIR=str(tmp)))
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


# the cases the native build (docs/native.md) shares: all but the resource URI, which a native FMU
# has no use for (it reads no resources)
NATIVE_CASES = [c for c in EXPECT if not c.startswith("uri_")]


@pytest.mark.slow
def test_calling_sequence_matrix(fmu_dir, tmp_path):
    check_matrix(fmu_dir, list(EXPECT), tmp_path)


@pytest.mark.slow
def test_calling_sequence_matrix_native(native_dir, tmp_path):
    """The same cases, the same words, against the native FMUs."""
    check_matrix(native_dir, NATIVE_CASES, tmp_path)


def check_matrix(fmu_dir, cases, tmp_path):
    results = run_cases(fmu_dir, cases, tmp_path)
    assert [r["case"] for r in results] == cases
    for r in results:
        case, expect, calls, text = r["case"], EXPECT[r["case"]], r["calls"], "\n".join(r["messages"])
        assert r["rc"] == 0 and "exception" not in r, r  # no crash, no hang (alarm), no host-side failure
        statuses = [c[1] for c in calls]
        if expect == "":
            assert set(statuses) == {"ok"}, r
            continue
        bad = [i for i, s in enumerate(statuses) if s != "ok"]
        assert bad, (case, "accepted silently", r)
        first = bad[0]
        assert statuses[first] in ("error", "null"), r  # fmi2Error (or no instance), never fatal
        after = statuses[first + 1:]
        if case == "reset_after_error":
            assert calls[first + 1][0] == "reset" and set(after) == {"ok"}, r
            assert calls[-1][2][1] == pytest.approx(1e-3), r  # J back at its start value after fmi2Reset
        else:
            assert set(after) <= {"error"}, (case, "a call after the error answered OK", r)
        for fragment in expect:
            assert fragment in text, (case, fragment, text)
        assert "Traceback" not in text, text  # named, not generic


@pytest.mark.slow
def test_two_builds_of_one_block_each_run_their_own_code(tmp_path):
    """Two builds of Inertia whose code differs (the second's J default doubled in its own copy of
    the sources), loaded in one process: each instance reports its own build's J."""
    alt = tmp_path / "alt"
    shutil.copytree(REPO / "components", alt / "components", ignore=shutil.ignore_patterns("__pycache__"))
    src = alt / "components" / "inertia.py"
    text = src.read_text()
    assert 'param("J", "kg.m2", "Moment of inertia", 1e-3,' in text
    src.write_text(text.replace('param("J", "kg.m2", "Moment of inertia", 1e-3,', 'param("J", "kg.m2", "Moment of inertia", 2e-3,'))
    for root, dest in ((REPO, tmp_path / "a"), (alt, tmp_path / "b")):
        subprocess.run([sys.executable, "-m", "components.fmi.build", "--dest", str(dest), "Inertia"], cwd=root,
                       check=True, capture_output=True, env=dict(os.environ, PYTHONPATH=str(root)))
    script = """if True:
        import sys
        from systems.engines.fmu import Fmu
        out = []
        for path in sys.argv[1:]:
            f = Fmu(path, "J")
            f.initialize(0.0, None)
            out.append(f.get("J"))
        print(out)
    """
    proc = subprocess.run([sys.executable, "-c", script, str(tmp_path / "a" / "Inertia.fmu"), str(tmp_path / "b" / "Inertia.fmu")],
                          capture_output=True, text=True, timeout=120, cwd=REPO, env=dict(os.environ, PYTHONPATH=str(REPO)))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[0.001, 0.002]"


@pytest.mark.slow
def test_instantiate_free_cycles_keep_memory_and_maps_flat(fmu_dir, tmp_path):
    """250 cycles, each unpacked into a folder of its own (fmu_cycles.py), sampled every 25 after the
    100-cycle warm-up: the memory maps do not grow and RSS grows by less than 2 kB a cycle (20 MB
    over 10 000)."""
    proc = subprocess.run([sys.executable, str(REPO / "scripts" / "fmu_cycles.py"), "--fmu", str(fmu_dir / "Inertia.fmu"),
                           "--cycles", "250", "--every", "25"], capture_output=True, text=True, timeout=300, cwd=REPO,
                          env=dict(os.environ, PYTHONPATH=str(REPO), TMPDIR=str(tmp_path)))
    rows = [line.split() for line in proc.stdout.splitlines() if line.strip().endswith(tuple("0123456789")) and "cycles" in line
            and "RSS" in line and ":" not in line]
    cycles = [int(r[0]) for r in rows]
    rss = [float(r[3]) for r in rows]
    maps = [int(r[6]) for r in rows]
    assert len(rows) >= 6, proc.stdout + proc.stderr
    n = len(cycles)
    mc, mr = sum(cycles) / n, sum(rss) / n
    slope_kb = 1024 * sum((c - mc) * (r - mr) for c, r in zip(cycles, rss)) / sum((c - mc) ** 2 for c in cycles)
    assert slope_kb < 2.0, (slope_kb, proc.stdout)
    assert max(maps) - min(maps) <= 2, proc.stdout  # before: +2 maps (binary and pyfmu_impl.so) every cycle
