"""The seed 004 report script on a tiny study (4 points of 0.2 s) run by the real `--run` path in a
process of its own, and the face-width / helix modification of a Table 1 pair against closed forms."""
from __future__ import annotations

import csv
import math
import re

import pytest

from components.mesh.stiffness import seed004_pair
from components.units import DEG
from systems.topologies.driveline import modified_pair
from tests.support.reports import run_report


TINY = {
    "fig6a_k1_undamped": """
name = "tiny_fig6a"
topology = "driveline"
engine = "compiled"
[fixed]
H1 = 0.0
c_s = 0.0
[sweep]
gear = [5]
k1 = {values = [0.1, 0.5], unit = "N.m/deg"}
[run]
stop = 0.2
settle = 0.1
[metrics]
keep = ["RI", "RI_ci95", "RI_ac", "RI_ac_ci95", "impacts_per_s"]
""",
    "fig8_theta12": """
name = "tiny_fig8"
topology = "driveline"
engine = "compiled"
[fixed]
c_s = 0.5
gear = 5
H1 = 0.0
H2 = 0.0
[sweep]
theta12 = {values = [3.9, 4.2], unit = "deg"}
[run]
stop = 0.2
settle = 0.1
[metrics]
keep = ["RI", "RI_ci95", "clutch_dtheta_mean_deg", "clutch_dtheta_range_deg", "clutch_fraction_drive",
        "clutch_fraction_idle", "gear_a_peak_rad_s2", "impacts_per_s", "fraction_separated"]
""",
}

FIGURES = ["Fig. 6a", "Fig. 6b", "Fig. 7", "Fig. 8", "Fig. 9", "Fig. 10a", "Fig. 10b", "Fig. 11a", "Fig. 11b"]


@pytest.mark.slow
def test_report_runs_a_tiny_study_and_writes_a_section_per_figure(tmp_path):
    text, data = run_report("seed004", TINY, tmp_path)
    heads = re.findall(r"^## (Fig\. \d+[ab]?)", text, flags=re.M)
    assert heads == FIGURES
    sections = dict(zip(heads, re.split(r"^## Fig\. \d+[ab]?.*$", text, flags=re.M)[1:]))
    # the figures whose study did not run say which file to run
    for fig in ("Fig. 6b", "Fig. 7", "Fig. 10a", "Fig. 10b", "Fig. 11a", "Fig. 11b"):
        assert "No table for `studies/seed004/" in sections[fig]
    # the ones that did carry a plot that exists, a verdict, and the tables' numbers
    for fig, png in (("Fig. 6a", "seed004_fig6a.png"), ("Fig. 8", "seed004_fig8b.png")):
        assert f"(img/{png})" in sections[fig] and (tmp_path / "doc" / "img" / png).stat().st_size > 1000
        assert any(v in sections[fig] for v in ("**agrees**", "**disagrees**", "**undecided**"))
    with open(data / "fig6a_k1_undamped.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 and {r["status"] for r in rows} == {"ok"}
    for r in rows:
        cell = f"{float(r['RI_ac']):.3g} [{float(r['RI_ac_ci95_0']):.3g}, {float(r['RI_ac_ci95_1']):.3g}]"
        assert cell in sections["Fig. 6a"]
    # Fig. 9 reads the theta12 = 3.9 deg point of the Fig. 8 table
    assert "peak gear acceleration" in sections["Fig. 9"]


TINY_FIT = {
    "fig7_operating_point": """
name = "tiny_fig7"
topology = "driveline"
engine = "compiled"
[fixed]
c_s = 0.5
gear = 5
[sweep]
H1 = [0.0, 0.4]
[run]
stop = 1.0
settle = 0.5
[metrics]
keep = ["clutch_dtheta_t1s_deg", "clutch_dtheta_t2s_deg", "clutch_dtheta_t6s_deg", "RI", "RI_ci95"]
""",
    "fits/fig7_clutch": """
name = "tiny_fig7_fit"
topology = "driveline"
engine = "compiled"
[fixed]
c_s = 0.5
gear = 5
[run]
stop = 1.0
settle = 0.5
[fit]
metric = "clutch_dtheta_t1s_deg"
seed = 1
maxiter = 1
popsize = 2
slice_points = 3
[[fit.free]]
name = "H2"
range = [0.0, 2.0]
source = "a test's range"
[[fit.target]]
at = {H1 = 0.0}
value = 4.16
sigma = 0.02
""",
}


@pytest.mark.slow
def test_the_reports_fit_is_run_and_its_set_reaches_the_table_of_claims(tmp_path):
    """--run also runs studies/<seed>/fits/ (systems.studies.report.run_fits); the Fig. 7 section
    prints the fit the fit.json holds, and the table of claims carries its set and a class."""
    import json

    text, data = run_report("seed004", TINY_FIT, tmp_path)
    fit = json.loads((data / "fits" / "fig7_clutch.fit.json").read_text())
    section = text.split("## Fig. 7")[1].split("## Fig. 8")[0]
    assert "Fitted (`studies/seed004/fits/fig7_clutch.toml`" in section
    model = fit["targets"][0]["model"]
    assert f"| H1 = 0 | `clutch_dtheta_t1s_deg` | 4.16 | 0.02 | {model:.4g} |" in section
    assert "![fig7_clutch slices](../data/fits/fig7_clutch.slices.png)" in section
    assert (data / "fits" / "fig7_clutch.slices.png").stat().st_size > 1000
    claims = text.split("## Every claim, judged")[1].split("\n## ")[0]
    row = next(r for r in claims.splitlines() if r.startswith("| 7 | Delta-theta about 4.16 deg"))
    assert "fitted jointly to 1 of Fig. 7's numbers" in row and ("| (a) |" in row or "| (b) |" in row or "| - |" in row)


@pytest.mark.parametrize("gear", [1, 2, 3, 4, 5])
def test_modified_pair_closed_forms(gear):
    pair = seed004_pair(gear)
    same = modified_pair(gear, 1.0, 0.0, -20.0)
    # unmodified: Table 1's contact ratio and mean stiffness come back (k_p's calibration undone)
    assert same["eps"] == pytest.approx(pair["eps"], rel=1e-12)
    assert same["k_mean"] == pytest.approx(pair["k_mean"], rel=1e-12)
    # width: eps_beta = w sin(beta)/(pi m_n) scales with w, eps_alpha does not, k_p scales with w
    thin = modified_pair(gear, 0.7, 0.0, -20.0)
    eps_beta = pair["eps"] - pair["eps_alpha"]
    assert thin["eps_alpha"] == pytest.approx(pair["eps_alpha"], rel=1e-12)
    assert thin["eps"] - thin["eps_alpha"] == pytest.approx(0.7 * eps_beta, rel=1e-12)
    assert thin["k_p"] == pytest.approx(0.7 * same["k_p"], rel=1e-12)
    # helix: with m_n held, X_z = pi m_n cos(alpha_t)/cos(beta); eps_beta = w sin(beta)/(pi m_n), by hand
    beta, an = pair["beta"] + 2 * DEG, 20 * DEG
    at0 = math.atan(math.tan(an) / math.cos(pair["beta"]))
    m_n = pair["X_z"] * math.cos(pair["beta"]) / (math.pi * math.cos(at0))
    steep = modified_pair(gear, 1.0, 2 * DEG, -20.0)
    assert steep["X_z"] == pytest.approx(math.pi * m_n * math.cos(math.atan(math.tan(an) / math.cos(beta)))
                                         / math.cos(beta), rel=1e-12)
    assert steep["eps"] - steep["eps_alpha"] == pytest.approx(pair["width"] * math.sin(beta) / (math.pi * m_n), rel=1e-9)
    with pytest.raises(ValueError, match="driveline: helix_shift"):
        modified_pair(gear, 1.0, 60 * DEG, -20.0)
