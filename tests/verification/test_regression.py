"""The regression cases of systems/verification/regression.py against tests/reference: our own
arithmetic (FMU co-simulation, compiled engine, the internal-pair sweep) bit for bit, the FMU
cases over the first rows of their default runs (the prefix the reference keeps; the compiled
engine, their twin to the bit, runs the whole default horizon against the whole reference);
the monolithic reference, which goes through scipy's integrator, to its own integration error
over its predictable horizon (the antibacklash gear's and the power split's whole runs are
predictable, and are run over 40 %) and by statistics beyond it (tests/verification/test_solver_tolerance.py shows
that bound is right-sized), both against today's reference and against the one the previous
environment recorded (tests/reference/previous)."""
from __future__ import annotations

import json

import pytest

from systems.verification.regression import cases
from tests.support.paths import TESTS

REFERENCE = TESTS / "reference"
CASES = cases()


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_unchanged(name, fmu_dir):
    case = CASES[name]
    ref = json.loads((REFERENCE / f"{case.reference}.json").read_text())
    # an FMU case through our C loop over the same FMUs: fmpy's numbers to the bit
    # (tests/engines/test_fmu_master.py) in a fraction of its time; scripts/regression.py check takes fmpy
    res = case.run(fmu_dir, stop=case.suite_stop, fmu_engine="fmu")
    c = case.check(ref, res, partial=case.suite_stop is not None)
    assert c["ok"], f"{name}: {c['text']}"
    previous = REFERENCE / "previous" / f"{case.reference}.json"
    if previous.exists():
        # the same run against the reference the environment before the lock recorded (older
        # numpy and scipy; bit for bit 1.96 of a scale away on the driveline), with its integration
        # error measured under today's versions: a check across two real releases, over the
        # trajectory (that reference kept no statistics)
        p = case.check(json.loads(previous.read_text()), res, partial=True)
        assert p["ok"], f"{name} against the previous environment's reference: {p['text']}"

