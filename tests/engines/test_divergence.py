"""A run that goes unstable stops in every engine at the same step with the same named error,
instead of the compiled engine running on with nonsense numbers: the default driveline at ten
times its step (1e-4 s) grows without bound and reaches inf at t = 0.0557 s.  They used to part
at 0.0554 s, where the mesh coordinate passed 2**63 and numba's int64 floor wrapped (the mesh
position is now v % 1.0 in the kernel, components/mesh/flanks.py)."""
from __future__ import annotations

import math

import pytest

from systems.commands.sets import make_system
from systems.engines.protocol import RunFailed
from systems.engines.run import run
from components.mesh.flanks import mesh_position


def test_the_mesh_position_of_a_huge_angle_is_the_same_compiled_and_interpreted():
    from components.jit import compiled

    f = compiled(mesh_position)
    for phi in (7e24, -7e24, 1e300, 123.456, -0.5):
        assert f(19, 0.25, phi) == mesh_position(19, 0.25, phi)
        assert 0.0 <= mesh_position(19, 0.25, phi) < 1.0
    assert math.isnan(mesh_position(19, 0.25, math.inf))


def test_an_unstable_run_stops_alike_in_every_engine(fmu_dir):
    system = make_system("driveline", ["step=1e-4"], stop=0.06)
    stops = {}
    for engine in ("compiled", "fmu", "fmpy"):  # the numba loop, the C master, the Python master
        with pytest.raises(RunFailed) as info:
            run(system, engine, fmu_dir=fmu_dir)
        e = info.value
        stops[engine] = (e.cause.block, e.cause.time, len(e.results.time))
        assert "drag_shaft" in str(e) and "inf" in str(e)
    assert stops["compiled"] == stops["fmu"] == stops["fmpy"], stops
    assert stops["compiled"][1] == pytest.approx(0.0557, abs=1e-9)
