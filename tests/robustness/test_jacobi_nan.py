"""The Jacobi order checks every transferred value as the Gauss-Seidel order does.  Another tool's
spring (tests/foreign, which returns inf with fmi2OK; our FMUs refuse non-finite outputs
themselves) with an overflowing stiffness: the run stops naming the spring and its torque (not,
a step later, the inertia it fed), with the rows before kept.  In a child process: a NaN must
not take the test session with it."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

from tests.support.robustness import REPO

SCRIPT = textwrap.dedent('''
    import json, sys
    from systems.engines.cosim import run_cosim
    from systems.engines.protocol import RunFailed
    from systems.model import System
    s = System.from_toml(sys.argv[2])
    s.blocks["spring"].fmu = sys.argv[3]
    s.blocks["spring"].map = {"c": "stiffness", "d": "damping", "phi_rel0": "angleOffset", "phi_a": "angleA",
                              "w_a": "speedA", "phi_b": "angleB", "w_b": "speedB", "tau_a": "torqueA",
                              "tau_b": "torqueB", "tau": "springTorque"}
    s.blocks["spring"].params["c"] = 1e308
    s.record = ["J1.phi", "J2.phi"]  # the spring's outputs are not recorded: only the transfer can see them
    out = {}
    for order in ("jacobi", "gauss-seidel"):
        try:
            run_cosim(s, sys.argv[1], order=order)
            out[order] = ["ok", ""]
        except RunFailed as e:
            out[order] = [str(e), len(e.results.time)]
    print(json.dumps(out))
''')


def test_jacobi_transfer_refuses_non_finite_values(tmp_path, fmu_dir, foreign_fmu, pair_toml):
    path = pair_toml()
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(fmu_dir), str(path), str(foreign_fmu)], capture_output=True, text=True,
                          timeout=120, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.splitlines()[-1])
    for order in ("jacobi", "gauss-seidel"):
        text, rows = out[order]
        assert "block 'spring', variable 'torqueA'" in text and "output is -inf" in text, (order, text)
        assert rows >= 1
