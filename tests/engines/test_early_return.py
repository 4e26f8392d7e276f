"""The early-return master (systems.engines.early) over the FMI 3.0 native FMUs: without early
return it is the fixed-step master, bit for bit (the same calls as run_cosim over the Python
FMUs); with it, its steps land on the gear mesh's contact onsets and separations, the first
onset of the driveline case of docs/convergence.md falls within 1e-7 s of the event-located
monolithic reference at four times the default step, and every landed onset is where the mesh
changed side."""
from __future__ import annotations

import numpy as np
import pytest

from systems.engines.cosim import run_cosim
from systems.engines.early import run_early
from systems.engines.monolithic import run_monolithic
from systems.topologies import driveline


def test_without_early_return_it_is_the_fixed_step_master_bit_for_bit(native3_dir, fmu_dir):
    s = driveline.build(stop=0.03, step=2e-5)
    s.output_interval = 2e-5
    s.record = ["mesh.x", "gear.w", "shaft.w", "clutch.tau"]
    a, b = run_early(s, native3_dir, early=False), run_cosim(s, fmu_dir)
    assert a.steps == 1500 and a.early_returns == 0
    for n in s.record:
        assert np.array_equal(a[n], b[n]), n


@pytest.mark.slow
def test_steps_land_on_the_contact_onsets(native3_dir):
    s = driveline.build(stop=0.03, step=2e-5, T_amp=1.5)
    s.record = ["mesh.x", "mesh.side"]
    run = run_early(s, native3_dir, contact_step=1e-6)
    ref = run_monolithic(driveline.build(stop=0.03, T_amp=1.5), rtol=1e-12)
    onsets = [t for t, k in ref.meta["event_log"] if k.startswith("mesh.") and k.endswith("_contact:up")]
    assert onsets and run.onsets["mesh"], (onsets, run.onsets)
    assert abs(run.onsets["mesh"][0] - onsets[0]) < 1e-7  # after 23 ms of flight at 2e-5 s steps
    assert run.early_returns >= 2 * len(run.onsets["mesh"]) - 1  # an onset and a separation each
    b = s.param("mesh", "b")
    for t in run.onsets["mesh"]:
        # landed where the mesh changed side, x at the flank but for the inertias' leapfrog against
        # the FMU's linear carry of its flanges over the step (a s^2: 1e-11 m here, b/2 = 5e-5 m)
        i = int(np.searchsorted(run.time, t))
        assert run.time[i] == t and run["mesh.side"][i] == 1 and run["mesh.side"][i - 1] == 0
        assert abs(run["mesh.x"][i] - b / 2) < 1e-9
    grid = run.time[np.isclose(run.time / 2e-5, np.round(run.time / 2e-5), rtol=0, atol=1e-9)]
    assert len(grid) >= 1501  # every point of the base grid is a communication point
