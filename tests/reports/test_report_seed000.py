"""The seed 000 report script on tiny studies (16 points of 10 ms) run by the real `--run` path in a
process of its own: a section per figure, the plots, the paper's units at the study's edge."""
from __future__ import annotations

import pytest

import csv
import re
from tests.support.reports import run_report


RUN = """
[run]
stop = 0.01
settle = 0.005
[metrics]
keep = ["RDTE_x1_m", "ODTE_x1_m", "RDTE_x2_m", "ODTE_x2_m", "RDTE_xtor_m", "ODTE_xtor_m",
        "fraction_separated_x1", "fraction_separated_x2", "mean_T23_N_m", "g1_rpm_mean"]
"""
TINY = {
    "fig18_ktor": """
name = "tiny_seed000_fig18"
topology = "antibacklash"
engine = "compiled"
[fixed]
drive = 1
[sweep]
ktor = {values = [1e3, 1e9], unit = "N.mm/rad"}
reverse = [0, 1]
friction = [0, 1]
""" + RUN,
    "fig19_20_Tpre": """
name = "tiny_seed000_fig19_20"
topology = "antibacklash"
engine = "compiled"
[fixed]
drive = 1
[sweep]
Tpre = {values = [1e3, 1e4], unit = "N.mm"}
reverse = [0, 1]
friction = [0, 1]
""" + RUN,
}
HEADS = ["Fig. 18: RDTE and ODTE against the spring stiffness ktor",
         "Figs. 19 and 20: RDTE and ODTE against the preload Tpre, with and without friction",
         "The model choices: what each does to each figure"]


@pytest.mark.slow
def test_report_runs_a_tiny_study_and_writes_a_section_per_figure(tmp_path):
    text, data = run_report("seed000", TINY, tmp_path)
    heads = re.findall(r"^## (.*)$", text, flags=re.M)
    assert heads == ["Summary", "Every claim, judged"] + HEADS
    sections = dict(zip(heads, re.split(r"^## .*$", text, flags=re.M)[1:]))
    for head, pngs in ((HEADS[0], ["seed000_fig18.png"]), (HEADS[1], ["seed000_fig19.png", "seed000_fig20.png"])):
        for png in pngs:
            assert f"(img/{png})" in sections[head] and (tmp_path / "doc" / "img" / png).stat().st_size > 1000
        assert any(v in sections[head] for v in ("**agrees**", "**disagrees**", "**undecided**"))
    # the model choices whose studies did not run say which file to run
    assert "no table (`studies/seed000/fig18_ktor_aligned.toml`)" in sections[HEADS[2]]
    with open(data / "fig18_ktor.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 8 and {r["status"] for r in rows} == {"ok"}
    # the paper's N.mm/rad at the axis, SI in the table (1e3 N.mm/rad = 1 N.m/rad)
    assert sorted({float(r["ktor"]) for r in rows}) == [1.0, 1e6]
    assert sorted({float(r["ktor [N.mm/rad]"]) for r in rows}) == [1e3, 1e9]
    # the report's ODTE cells are the table's metres in um
    for r in rows:
        if r["friction"] == "1" and r["reverse"] == "0":
            assert f"| {float(r['ktor [N.mm/rad]']):.3g} | {float(r['ODTE_x1_m']) * 1e6:.3g} |" in sections[HEADS[0]]
