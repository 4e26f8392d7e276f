"""A study point run as an ensemble over start phases ([replicates], issue 25 item 3): its
metrics are the replicates' mean with a 95 % interval over them, held here to runs made through
the public run API and to numpy and scipy's Student t; where the motion is linear its mean is the
closed-form amplitude whatever the phase; a precision that is not reached is said, not hidden;
bad tables are refused by name."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from systems.engines.run import run
from systems.studies import StudyError, load, parse, run_study
from systems.studies.runner import metrics
from systems.topologies import driveline
from tests.studies.test_studies import SDOF, linear_amplitude, write_study


def test_a_linear_point_is_its_closed_form_amplitude_at_every_start_phase(tmp_path):
    """Teeth in contact (the oscillator's linear regime, f well off resonance): the steady
    amplitude does not depend on the forcing's phase, so two replicates already meet a 1 %
    precision and their mean is (F_a/k) / |1 - r^2 + 2 i zeta r|."""
    path = write_study(tmp_path, """
[sweep]
"src.f1" = [2000.0]
[run]
stop = 0.01
settle = 0.005
[metrics]
keep = ["mesh.x.amp", "mesh.x.amp_ci95", "replicates"]
[replicates]
parameter = "src.p1"
n = 2
max = 8
precision = {metric = "mesh.x.amp", rel = 0.01}
""")
    res = run_study(load(path), out=tmp_path / "out", workers=1, progress=False)
    (row,) = res.rows
    assert row["status"] == "ok" and row["replicates"] == 2, row
    assert row["mesh.x.amp"] == pytest.approx(linear_amplitude(2000.0), rel=1e-2)
    lo, hi = row["mesh.x.amp_ci95_0"], row["mesh.x.amp_ci95_1"]  # the table splits a list-valued metric
    assert lo <= row["mesh.x.amp"] <= hi and hi - lo <= 0.02 * row["mesh.x.amp"]
    assert "imprecise" not in (row["warnings"] or "")


def test_a_rattling_point_is_the_mean_of_its_phases_runs_and_says_when_it_is_imprecise(tmp_path):
    """The driveline rattling from rest, short windows: 4 replicates of engine.p1 doubled to 8
    (a precision of 1e-6 cannot be met), so the table holds the mean of the 8 runs at
    p1 = 2 pi k / 8 made here through `run` itself, Student's 95 % half-width over them
    (scipy), the count, and an 'imprecise' warning; the first four phases are not run twice."""
    stop, settle = 0.25, 0.1
    study = parse({"topology": "driveline", "engine": "compiled", "run": {"stop": stop, "settle": settle},
                   "metrics": {"keep": ["RI", "RI_ci95", "replicates", "impacts_per_s"]},
                   "replicates": {"parameter": "engine.p1", "n": 4, "max": 8,
                                  "precision": {"metric": "RI", "rel": 1e-6}}})
    res = run_study(study, out=tmp_path / "out", workers=1, progress=False)
    (row,) = res.rows
    assert row["status"] == "ok" and row["replicates"] == 8, row
    ri = []
    for k in range(8):
        s = driveline.build(stop=stop)
        s.info["t_settle"] = settle
        s.blocks["engine"].params["p1"] = s.param("engine", "p1") + 2 * math.pi * k / 8
        ri.append(metrics(run(s, "compiled"), s)["RI"])
    assert len(set(ri)) == 8  # the phases give other motions: a real spread
    assert row["RI"] == pytest.approx(np.mean(ri), rel=1e-12)
    half = stats.t.ppf(0.975, 7) * np.std(ri, ddof=1) / math.sqrt(8)
    assert [row["RI_ci95_0"], row["RI_ci95_1"]] == pytest.approx([np.mean(ri) - half, np.mean(ri) + half], rel=1e-9)
    assert "imprecise: RI" in row["warnings"] and "8 start phases of engine.p1" in row["warnings"]
    point = next((tmp_path / "out" / "points").glob("*.json"))
    import json

    rec = json.loads(point.read_text())
    assert rec["metrics"]["replicates"] == 8 and rec["timing"]["loop_cpu_s"] > 0


def test_bad_replicate_tables_are_refused_by_name():
    base = {"system": str(SDOF), "sweep": {"src.f1": [2000.0]}}
    with pytest.raises(StudyError) as e:
        parse({**base, "replicates": {"parameter": "p1", "n": 1, "max": 0, "precision": {"metric": "RI", "rel": 2},
                                      "phases": 3}})
    text = "\n".join(e.value.lines())
    assert "replicates: unknown key(s) phases" in text
    assert "replicates.parameter 'p1': a block's phase as BLOCK.PARAM" in text
    assert "replicates.n 1: an integer >= 2" in text
    assert "replicates.precision.rel 2: a fraction of the mean in (0, 1)" in text
    with pytest.raises(StudyError, match="is also swept"):
        parse({**base, "replicates": {"parameter": "src.f1"}})
    with pytest.raises(StudyError, match="no block 'nosuch'"):
        run_study(parse({**base, "replicates": {"parameter": "nosuch.p1"}}), workers=1, progress=False)
