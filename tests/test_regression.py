"""Default runs of every topology, and points of the internal-pair sweep, give the numbers they
gave before the architecture change (tests/reference, recorded by scripts/regression.py from the
code as it was): bit for bit, or to 1e-12 of each series' largest magnitude where an arithmetic
order changed.  Full default horizons, through the FMUs and through the monolithic path; the
compiled engine's runs are held against the FMU path's references."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from systems.analysis.compare import compare
from systems.analysis.regression import RENAMED, cases

REFERENCE = Path(__file__).parent / "reference"
CASES = cases()


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_unchanged(name, fmu_dir):
    reference, run = CASES[name]
    ref = json.loads((REFERENCE / f"{reference}.json").read_text())
    c = compare(ref, run(fmu_dir), RENAMED)
    assert c["bitwise"] or c["worst"][1] <= 1e-12, f"{name}: {c['worst'][0]} differs by {c['worst'][1]:.3g}"
