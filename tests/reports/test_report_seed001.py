"""The seed 001 report script on a tiny study (a continuation line of 2 frequencies up and down, one
phase point, 40 mesh periods each) run by the real `--run` path in a process of its own: a section per
figure, the Poincare artefact in the copied data, and the low-frequency double-tooth share against
the contact ratio worked out here from the involute geometry."""
from __future__ import annotations

import csv
import json
import math
import re

import pytest
from tests.support.reports import run_report

SHORT = """
[fixed]
periods = 40
settle_periods = 20
steps_per_period = 100
"""
TINY = {
    "states": 'topology = "internal_pair"\nengine = "compiled"\n' + SHORT + """
[sweep]
f_mesh = [300.0, 1400.0]
[continuation]
parameter = "f_mesh"
[artefacts]
states = ["mesh.state"]
poincare = ["mesh.x", "mesh.x_dot", "mesh.state"]
""",
    "phase": 'topology = "internal_pair"\nengine = "compiled"\n' + SHORT + """
[sweep]
f_mesh = [1400.0]
[artefacts]
poincare = ["mesh.x", "mesh.x_dot", "mesh.F", "mesh.state"]
orbit_periods = 2
""",
}
HEADS = ["Eq. (1)-(6)", "Meshing states", "Poincare sections", "Phase diagrams", "Load and speed", "Sensitivity",
         "Speed"]


def involute_internal_contact_ratio(m=5e-3, zp=21, zg=84, alpha=0.35):
    rbp, rbg = m * zp / 2 * math.cos(alpha), m * zg / 2 * math.cos(alpha)
    rap, rag = m * zp / 2 + m, m * zg / 2 - m
    return (math.sqrt(rap**2 - rbp**2) - math.sqrt(rag**2 - rbg**2) + m * (zg - zp) / 2 * math.sin(alpha)) / (
        math.pi * m * math.cos(alpha))


@pytest.mark.slow
def test_report_runs_a_tiny_study_and_writes_a_section_per_figure(tmp_path):
    text, data = run_report("seed001", TINY, tmp_path)
    heads = re.findall(r"^## (.*)$", text, flags=re.M)
    assert heads[:2] == ["Summary", "Every claim, judged"]
    assert [next((h for h in HEADS if t.startswith(h)), t) for t in heads[2:]] == HEADS
    sections = dict(zip(HEADS, re.split(r"^## .*$", text, flags=re.M)[3:]))
    for fig in ("Load and speed",):
        assert "No table for `studies/seed001/load.toml`" in sections[fig]
    for fig, png in (("Meshing states", "seed001_states.png"), ("Poincare sections", "seed001_poincare.png"),
                     ("Phase diagrams", "seed001_phase.png")):
        assert f"(img/{png})" in sections[fig] and (tmp_path / "doc" / "img" / png).stat().st_size > 1000
        assert any(v in sections[fig] for v in ("**agrees**", "**disagrees**", "**undecided**"))
    with open(data / "states.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["branch"], float(r["f_mesh"])) for r in rows] == [("up", 300.0), ("up", 1400.0), ("down", 1400.0),
                                                                 ("down", 300.0)]
    assert {r["status"] for r in rows} == {"ok"}
    for r in rows:  # the table's cells are the study's numbers
        assert f"| {float(r['f_mesh']):.0f} | {float(r['f_mesh_over_f_n']):.2f} | {r['branch']} | " \
               f"{float(r['share_drive_double']):.3f} |" in sections["Meshing states"]
    # quasi-static (0.28 f_n, drive flank throughout): two pairs for eps - 1 of the time, eps from the geometry
    low = rows[0]
    eps = involute_internal_contact_ratio()
    assert float(low["share_separated"]) == 0.0
    assert float(low["share_drive_double"]) == pytest.approx(eps - 1, abs=0.01)
    assert f"{eps:.4f}" in sections["Eq. (1)-(6)"]
    # the Poincare artefact: one sample per mesh period over the window (periods 20..40), kept beside the table
    art = json.loads((data / "phase.artefacts.json").read_text())["0"]["poincare"]
    assert len(art["section"]["mesh.x"]) == 21 and art["period_s"] == 1 / 1400.0
    assert set(art["orbit"]) == {"t_s", "mesh.x", "mesh.x_dot", "mesh.F", "mesh.state"}
    assert art["orbit"]["t_s"][-1] - art["orbit"]["t_s"][0] >= 2 / 1400.0 * 0.99
