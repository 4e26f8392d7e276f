"""Bad parameters: fmi2Error at initialization, a message naming block, parameter, value and
range, and a host process that lives on (checked in a separate real process)."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

CASES = [
    ("Inertia", {"J": 0.0}, "J", "(0.0, +inf)"),
    ("Inertia", {"J": -1.0}, "J", "(0.0, +inf)"),
    ("Inertia", {"J": float("nan")}, "J", "finite"),
    ("SpringDamper", {"c": -5.0}, "c", "[0.0, +inf)"),
    ("GearMesh", {"b": -1e-4}, "b", "[0.0, +inf)"),
    ("GearMesh", {"k_model": 1, "eps_alpha": 2.3}, "eps_alpha", "[1, 2)"),
    ("GearMesh", {"k_model": 2, "eps": 3.4}, "eps", "(1, 3)"),
    ("GearMesh", {"k": float("nan")}, "k", "finite"),
    ("Clutch", {"k1": -1.0}, "k1", "(0.0, +inf)"),
    ("Clutch", {"H1": 0.5, "H2": 0.2}, "H2", ">= H1"),
    ("AntibacklashSpring", {"ktor": 0.0}, "ktor", "(0.0, +inf)"),
]

SCRIPT = textwrap.dedent('''
    import json, math, sys
    from systems.engines.fmu import Fmu, FmuError
    fmu_dir, cases = sys.argv[1], json.loads(sys.argv[2])
    results = []
    for block, params, _, _ in cases:
        params = {k: (float("nan") if v == "nan" else v) for k, v in params.items()}
        f = Fmu(f"{fmu_dir}/{block}.fmu", "bad_" + block)
        try:
            f.initialize(**params)
            results.append({"status": "ok", "messages": []})
        except FmuError as e:
            results.append({"status": e.status, "function": e.function, "messages": [m for _, m in e.messages]})
        f.free()
    # the host is still usable: a good FMU runs afterwards
    g = Fmu(f"{fmu_dir}/Inertia.fmu", "good")
    g.initialize(J=2.0)
    g.set(tau_a=4.0)
    g.do_step(0.0, 1.0)
    results.append({"after": g.get("w")})
    g.free()
    print(json.dumps(results))
''')


def test_bad_parameters_give_fmi2error_and_the_host_survives(fmu_dir):
    cases = [(b, {k: ("nan" if v != v else v) for k, v in p.items()}, n, r) for b, p, n, r in CASES]
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(fmu_dir), json.dumps(cases)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    results = json.loads(proc.stdout.strip().splitlines()[-1])
    for (block, params, name, allowed), r in zip(CASES, results):
        assert r["status"] == "error", (block, params, r)
        assert r["function"] == "exitInitializationMode"
        text = "\n".join(r["messages"])
        assert block in text and f"parameter {name} =" in text and allowed in text, text
        value = next(iter(params.values())) if name not in params else params[name]
        assert (repr(value) in text) or ("nan" in text), text
    assert results[-1]["after"] == pytest.approx(2.0)


def test_nan_input_is_refused_and_no_stale_output_follows(load):
    """FMI 2.0: a refused call is fmi2Error and leaves the instance in the error state, where a
    getReal must not hand out the previous outputs with fmi2OK."""
    from systems.engines.fmu import FmuError

    sp = load("SpringDamper", c=1e3)
    assert sp.get("tau_a") == 0.0
    with pytest.raises(FmuError) as info:
        sp.set(phi_a=float("nan"))
    assert info.value.status == "error"
    assert any("SpringDamper" in m and "input phi_a = nan" in m for _, m in info.value.messages)
    with pytest.raises(FmuError) as info:
        sp.get("tau_a")
    assert any("not allowed after an error" in m for _, m in info.value.messages)
