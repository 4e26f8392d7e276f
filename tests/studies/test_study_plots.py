"""Plots of study results (systems.studies.plots) and the per-point artefacts ([artefacts]: binned
spectra, state shares) on a real study of the preloaded gear pair with backlash of
studies/systems/sdof_backlash.toml (tests/studies/test_studies.py derives its numbers), in its linear
regime (the teeth never separate), where the response is known in closed form:
amplitude (F_a/k) / |1 - r^2 + 2 i zeta r| at the excitation frequency.  The plots are checked by
the data they return, not by pixels."""
from __future__ import annotations

import math

import numpy as np
import pytest

from systems.analysis.campbell import Campbell, Crossing, Order
from systems.studies import parse, run_study
from systems.studies import plots
from tests.support.paths import REPO

ROOT = REPO
SDOF = ROOT / "studies" / "systems" / "sdof_backlash.toml"
K, M_E, ZETA, F_A = 2e8, 0.2, 0.05, 200.0
F_N = math.sqrt(K / M_E) / (2 * math.pi)
FREQS = [2000.0, 3000.0, 4000.0, 6000.0]  # on the spectrum's 100 Hz grid (a 10 ms window)


def linear_amplitude(f):
    r = f / F_N
    return F_A / K / math.sqrt((1 - r * r) ** 2 + (2 * ZETA * r) ** 2)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("plots")
    s = parse({"name": "plots", "system": str(SDOF), "engine": "compiled",
               "sweep": {"src.f1": FREQS}, "run": {"stop": 0.02, "settle": 0.01},
               "metrics": {"keep": ["mesh.x.amp"]},
               "artefacts": {"spectra": ["mesh.x"], "fmax": 8000.0, "bins": 80, "states": ["mesh.state"]}})
    r = run_study(s, out=out / "s", workers=1, progress=False)
    assert r.counts.get("ok") == len(FREQS)
    return plots.load(out / "s")


def test_metric_against_parameter_is_the_closed_form(study):
    lines = plots.metric_vs_parameter(study, "src.f1", "mesh.x.amp", path=study.out / "m.png")
    (x, y), = lines.values()
    assert x.tolist() == FREQS
    assert y == pytest.approx([linear_amplitude(f) for f in FREQS], rel=0.03)
    assert (study.out / "m.png").stat().st_size > 0


def test_peaks_and_campbell_crossings_beside_them(study):
    """The response's one interior maximum (4000 Hz, nearest to f_n = 5033 Hz on this grid) is marked,
    with a crossing within one grid step listed beside it and a far one not."""
    near, far = Crossing("mesh mesh x1", 1.0, 2, 4100.0, 4100.0), Crossing("mesh mesh x2", 2.0, 2, 2500.0, 2500.0)
    c = Campbell("sdof", "pinion", (2000.0, 6000.0), [Order("mesh mesh x1", "mesh", 1.0, 1, ["mesh"])],
                 [(2, 4100.0)], [far, near])
    drawn = plots.response_vs_speed(study, "src.f1", "mesh.x.amp", campbell=c, path=study.out / "p.png")
    assert [(rpm, round(y / linear_amplitude(4000.0), 1), hits) for _, rpm, y, hits in drawn["peaks"]] == \
        [(4000.0, 1.0, [near])]
    assert sorted(drawn["crossings"].tolist()) == [2500.0, 4100.0]


def test_spectrum_map_peaks_at_the_excitation(study):
    xs, f, A = plots.spectrum_map(study, "src.f1", "mesh.x", path=study.out / "s.png")
    assert xs.tolist() == FREQS and A.shape == (len(FREQS), 80) and f[-1] < 8000.0
    assert f[A.argmax(axis=1)] == pytest.approx(FREQS, abs=50.0)  # the bin holding f1 (100 Hz wide)
    assert A.max(axis=1) == pytest.approx([linear_amplitude(x) for x in FREQS], rel=0.03)


def test_state_map_in_contact_throughout(study):
    """Amplitude below the static deflection: the teeth never leave the drive flank."""
    xs, shares = plots.state_map(study, "src.f1", "mesh.state", path=study.out / "st.png")
    assert xs.tolist() == FREQS
    total = sum(shares.values())
    np.testing.assert_allclose(total, 1.0, rtol=1e-12)
    assert set(shares) <= {"1", "2"} and all(float(k) > 0 for k in shares)


def test_an_unsettled_point_is_drawn_apart_and_is_not_a_result(tmp_path):
    """A point whose RI the run flagged unsettled (RI_settled False in its row: the start had not
    decayed) is off the line and out of what the plot returns; one with no flag (None) stays."""
    s = plots.StudyData(tmp_path, {"k1": np.array([1.0, 2.0, 3.0, 4.0]), "RI": np.array([5.0, 9.0, 6.0, 7.0]),
                                   "RI_settled": np.array([1.0, 0.0, 1.0, np.nan])}, {})
    lines = plots.metric_vs_parameter(s, "k1", "RI", path=tmp_path / "ri.png")
    xs, ys = lines[0.0]
    assert xs.tolist() == [1.0, 3.0, 4.0] and ys.tolist() == [5.0, 6.0, 7.0]
    assert (tmp_path / "ri.png").stat().st_size > 0
