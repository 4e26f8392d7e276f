"""The rattle index from every step and at the paper's 0.1 ms sampling (issue #10 item 3): the
compiled engine's every-step mean squares against a run that records every step, and the fields
of metrics.json that say how each RI was made."""
from __future__ import annotations

import json

import numpy as np
import pytest

from systems.commands import run as cli
from systems.engines.compiled import run_compiled
from systems.topologies import driveline

STOP = 0.3  # the rattle starts at about 0.08 s; the window is the run's second half


def _ri(g, f):
    return float(np.sqrt(np.mean(g * g) / np.mean(f * f)))


def test_every_step_ri_equals_the_one_from_a_record_of_every_step():
    coarse_sys = driveline.build(stop=STOP)
    fine_sys = driveline.build(stop=STOP, output_interval=coarse_sys.step)
    coarse, fine = run_compiled(coarse_sys), run_compiled(fine_sys)
    m = driveline.metrics(coarse, coarse_sys)
    t0 = STOP / 2
    # independent of the accumulator: the every-step record itself, over the steps of (t0, stop]
    keep = fine.time > t0 + 0.5 * coarse_sys.step
    ri_all = _ri(fine["gear.a"][keep], fine["flywheel.a"][keep])
    assert m["RI_every_step"] == pytest.approx(ri_all, rel=1e-12)
    assert m["RI_every_step_sampling_s"] == coarse_sys.step
    # the 0.1 ms samples are the every-step record's samples on the 0.1 ms grid
    grid = np.abs(fine.time / 1e-4 - np.round(fine.time / 1e-4)) < 1e-6
    on = grid & (fine.time >= t0 - 1e-12)
    assert m["RI_0.1ms"] == pytest.approx(_ri(fine["gear.a"][on], fine["flywheel.a"][on]), rel=1e-12)
    assert m["RI_0.1ms"] == pytest.approx(m["RI"], rel=1e-14)  # recorded at 0.1 ms by default
    # the run recorded at every step gives the same two numbers from its samples
    mf = driveline.metrics(fine, fine_sys)
    assert mf["RI_every_step"] == pytest.approx(m["RI_every_step"], rel=1e-9)
    assert mf["RI_0.1ms"] == pytest.approx(m["RI_0.1ms"], rel=1e-12)
    # a 0.1 ms sampling sees impacts of a few tens of us at a random phase: the two differ
    assert m["RI_every_step"] != pytest.approx(m["RI_0.1ms"], rel=1e-3)
    for key in ("RI_every_step_ci95", "RI_0.1ms_ci95"):
        lo, hi = m[key]
        assert lo <= m[key.replace("_ci95", "")] <= hi


def test_metrics_json_says_how_each_ri_was_made(tmp_path):
    out = tmp_path / "run"
    assert cli.main(["driveline", "--stop", str(STOP), "--no-plots", "--no-progress", "--out", str(out)]) in (0, None)
    summary = json.loads((out / "metrics.json").read_text())
    m, prov = summary["metrics"], summary["provenance"]
    assert m["RI_0.1ms_sampling_s"] == 1e-4 and m["RI_every_step_sampling_s"] == prov["step_s"] == 5e-6
    assert prov["every_step_sampling_s"] == {"gear.a": 5e-6, "flywheel.a": 5e-6}
    assert prov["sampling_s"]["gear.a"] == 1e-4
    assert len(m["RI_every_step_ci95"]) == 2 and len(m["RI_0.1ms_ci95"]) == 2
    assert prov["metrics_window_s"][0] == pytest.approx(STOP / 2)
