"""The seed 003 report script on a tiny study (Fig. 3: 3 speeds x 2 backlash values, Fig. 4: 2 shaft
stiffnesses, 0.02 s each) run by the real `--run` path in a process of its own: a section per figure, the
tables' numbers in it, the figure whose study did not run (Fig. 5, the lateral variant) naming its file;
and the peak finder against a curve with known maxima."""
from __future__ import annotations

import pytest

import csv
import re

from systems.studies.report import peaks
from tests.support.reports import run_report


TINY = {
    "fig3_speed": """
name = "tiny_seed003_fig3"
topology = "powersplit"
engine = "compiled"
[sweep]
speed_rpm = [1000.0, 2000.0, 3000.0]
b0 = {values = [0.3, 1.3], unit = "mm"}
[run]
stop = 0.02
settle = 0.01
[metrics]
keep = ["rms_output_acceleration_m_s2", "rms_output_displacement_m", "rms_output_acceleration_drift"]
""",
    "fig4_shaft": """
name = "tiny_seed003_fig4"
topology = "powersplit"
engine = "compiled"
[fixed]
speed_rpm = 3000.0
[sweep]
k_s = [1e5, 1e7]
b0 = {values = [0.3], unit = "mm"}
[run]
stop = 0.02
settle = 0.01
[metrics]
keep = ["rms_output_acceleration_m_s2", "rms_output_displacement_m", "rms_output_acceleration_drift"]
""",
}

FIGURES = ["Fig. 3", "Fig. 4", "Fig. 5"]


def test_peaks_of_a_known_curve():
    rows = [{"x": float(x), "y": y} for x, y in enumerate([1.0, 3.0, 1.0, 1.0, 1.02, 1.0, 5.0, 2.0])]
    assert peaks(rows, "x", "y") == [(1.0, 3.0), (6.0, 5.0)]  # the 2 % bump at x = 4 is no peak


def test_resonances_find_a_top_between_two_grid_points_and_not_a_ramp():
    """A damped resonance sampled so that its top falls between two points (neither is 5 % above
    the other: peaks() misses it), on a rising ramp that has no peak."""
    from scripts.report_seed003 import resonances

    xs = [1000.0 + 100.0 * i for i in range(51)]
    f0, zeta = 2650.0, 0.03  # |H| of a one-degree-of-freedom oscillator, plus a rising ramp
    ys = [1.0 / (((1 - (x / f0) ** 2) ** 2 + (2 * zeta * x / f0) ** 2) ** 0.5) + 1e-3 * x for x in xs]
    rows = [{"x": x, "y": y} for x, y in zip(xs, ys)]
    found = resonances(rows, "x", "y")
    assert [x for x, _ in found] in ([2600.0], [2700.0]) and peaks(rows, "x", "y") == []
    assert resonances([{"x": x, "y": 1e-3 * x} for x in xs], "x", "y") == []


def test_a_claim_reads_only_the_points_settled_in_its_own_signal():
    from scripts.report_seed003 import is_settled, settled

    acc, disp = "rms_output_acceleration_m_s2", "rms_output_lateral_displacement_m"
    rows = [{"k": 1.0, "rms_output_acceleration_drift": 0.01, "rms_output_lateral_displacement_drift": 0.4},
            {"k": 2.0, "rms_output_acceleration_drift": 0.2, "rms_output_lateral_displacement_drift": 0.0},
            {"k": 3.0}]  # no check kept: settled
    assert [r["k"] for r in settled(rows, acc)] == [1.0, 3.0]
    assert [r["k"] for r in settled(rows, disp)] == [2.0, 3.0]
    assert not is_settled(rows[0]) and not is_settled(rows[1]) and is_settled(rows[2])  # every signal


@pytest.mark.slow
def test_report_runs_a_tiny_study_and_writes_a_section_per_figure(tmp_path):
    text, data = run_report("seed003", TINY, tmp_path)
    heads = re.findall(r"^## (Fig\. \d)", text, flags=re.M)
    assert heads == FIGURES
    sections = dict(zip(heads, re.split(r"^## Fig\. \d.*$", text, flags=re.M)[1:]))
    assert "No table for `studies/seed003/fig5_support.toml`" in sections["Fig. 5"]
    for fig, png in (("Fig. 3", "seed003_fig3_acc.png"), ("Fig. 4", "seed003_fig4_acc.png")):
        assert f"(img/{png})" in sections[fig] and (tmp_path / "doc" / "img" / png).stat().st_size > 1000
        # a verdict, or none where the tiny run's points are unsettled (no verdict from an unsettled point)
        assert any(v in sections[fig] for v in ("**agrees**", "**disagrees**", "**undecided**", "**not decided**"))
    with open(data / "fig4_shaft.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 and {r["status"] for r in rows} == {"ok"}
    for r in rows:
        assert f"{float(r['rms_output_acceleration_m_s2']):.3g}" in sections["Fig. 4"]
    # the Campbell crossings were computed for the speed plot (the power split's modes)
    assert (data / "campbell.json").exists() and "Campbell crossings" in sections["Fig. 3"]
    assert "Speed: the Fig. 3 sweep" in text
