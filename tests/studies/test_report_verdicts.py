"""The reports' verdicts read against the points' 95 % intervals (issue #25 item 3): agree only
where every interval lies on the claim's side, disagree only where one lies wholly on the other,
undecided where one holds both.  The rows are written by hand, with the answer beside each."""
from __future__ import annotations

import math

from systems.studies.report import (UNDECIDED, above, below, every, greater, mean_span, span, span_at,
                                    summary_line, verdict)


def row(v, lo=None, hi=None, **keys):
    r = {"RI": v, **keys}
    if lo is not None:
        r["RI_ci95_0"], r["RI_ci95_1"] = lo, hi
    return r


def test_a_bound_is_judged_on_every_interval():
    clear = [row(30.0, 25.0, 35.0), row(20.0, 18.0, 39.0)]
    assert below(clear, "RI", 40) is True and above(clear, "RI", 10) is True
    # one interval reaches over the bound, none lies wholly beyond it: the value alone (30 < 40) does not decide
    straddles = clear + [row(30.0, 22.0, 41.0)]
    assert below(straddles, "RI", 40) is UNDECIDED
    # one lies wholly above it: the claim is refuted, whatever the straddling one says
    assert below(straddles + [row(45.0, 41.0, 50.0)], "RI", 40) is False
    assert below([], "RI", 40) is None and below([{"RI": math.nan}], "RI", 40) is None


def test_two_points_are_told_apart_only_when_their_intervals_are():
    assert greater((10.0, 12.0, 14.0), (5.0, 7.0, 9.0)) is True
    assert greater((5.0, 7.0, 9.0), (10.0, 12.0, 14.0)) is False
    assert greater((8.0, 12.0, 14.0), (5.0, 7.0, 9.0)) is UNDECIDED
    assert greater(None, (1.0, 1.0, 1.0)) is None


def test_all_of_several_claims():
    assert every([True, True]) is True
    assert every([True, UNDECIDED]) is UNDECIDED
    assert every([UNDECIDED, False, None]) is False  # one refuted claim refutes them all
    assert every([True, None]) is None and every([]) is None


def test_spans_means_and_rows():
    assert span(row(3.0), "RI") == (3.0, 3.0, 3.0)  # a metric kept without an interval is its own
    assert span(row(3.0, 1.0, 4.0), "RI") == (1.0, 3.0, 4.0)
    assert span({"RI": math.nan}, "RI") is None
    # the mean's interval is the mean of the bounds: (1 + 3) / 2, (2 + 6) / 2, (3 + 9) / 2
    assert mean_span([row(2.0, 1.0, 3.0), row(6.0, 3.0, 9.0)], "RI") == (2.0, 4.0, 6.0)
    rows = [row(2.0, 1.0, 3.0, gear=1.0), row(6.0, 3.0, 9.0, gear=2.0)]
    assert span_at(rows, "RI", gear=2.0) == (3.0, 6.0, 9.0) and span_at(rows, "RI", gear=3.0) is None


def test_the_summary_counts_undecided_claims():
    body = f"a: {verdict(True)}; b: {verdict(UNDECIDED)}; c: {verdict(UNDECIDED)}; d: {verdict(False)}"
    assert summary_line("Fig. 1: x", body) == "| Fig. 1 | 1 agrees, 1 disagrees, 2 undecided |"
