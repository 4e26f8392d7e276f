"""The FMUs keep SI and tell FMI tools how to show it: every Real in rad, rad/s or N.m/rad names
a displayUnit, defined in UnitDefinitions with the factor pint gives for the same conversion; the
FMUs still pass fmpy's own validation (tests/fmi/test_fmu_standard.py runs it on every FMU)."""
from __future__ import annotations

import fmpy
import pytest
from fmpy.validation import validate_fmu

from components.catalog import SPECS
from systems.units import to_unit

EXPECTED = {"rad": "deg", "rad/s": "rpm", "N.m/rad": "N*m/deg"}


@pytest.mark.parametrize("name", ["Clutch", "SpeedSource", "GearMesh"])
def test_fmus_declare_display_units(fmu_dir, name):
    path = str(fmu_dir / f"{name}.fmu")
    assert validate_fmu(path) == []
    md = fmpy.read_model_description(path)
    defs = {u.name: {d.name: d for d in u.displayUnits} for u in md.unitDefinitions}
    seen = set()
    for v in md.modelVariables:
        if v.type != "Real" or v.unit not in EXPECTED:
            continue
        seen.add(v.unit)
        shown = defs[v.unit][v.displayUnit]
        assert shown.factor == pytest.approx(to_unit(f"1 {v.unit.replace('.', '*')}", EXPECTED[v.unit]), rel=1e-15)
        assert (shown.offset or 0.0) == 0.0
    assert seen == {u for u in EXPECTED if any(x.unit == u and x.type == "Real" for x in SPECS[name].variables)}
    assert seen  # each of these FMUs has at least one such variable
