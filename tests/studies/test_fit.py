"""study fit (systems.studies.fit) recovers parameters it is not told from targets the library made
itself at them, with the noise of a figure's reading: seed 004's clutch, its stage-2 stiffness k2
and stage boundary theta12, from the mean clutch twist at three engine torques (the driveline at
its operating point, so each run is the quasi-static twist of eq. 1).  The truth must lie inside
the 95 % slice interval the fit reports; the same fit run again takes every evaluation it has and
runs nothing; a run that fails costs the loss inf and is recorded with its error."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from systems.studies.fit import Loss, parse, run_fit
from systems.studies.spec import load

TRUTH = {"k2": 8.0, "theta12": 3.5}  # N.m/deg, deg: what the fit is not told
SIGMA = 0.02  # deg: reading a twist off a figure
TORQUES = (0.8, 1.6, 3.0)  # N.m: all in the clutch's second stage (k1 theta12 = 0.35 N.m)

STUDY = """
name = "recover_clutch"
topology = "driveline"
engine = "compiled"
[fixed]
start = "operating"
T_amp = 0.0
[run]
stop = 0.004
settle = 0.002
[fit]
metric = "clutch_dtheta_mean_deg"
seed = 2
polish = true
maxiter = 1
popsize = 3
slice_points = 3
[[fit.free]]
name = "k2"
range = [2.0, 20.0]
unit = "N.m/deg"
source = "test: a decade about seed 004's 10 N.m/deg"
[[fit.free]]
name = "theta12"
range = [1.0, 4.2]
unit = "deg"
source = "seed 004 section 5.1: the stage boundary swept 1 to 4.2 deg"
"""


def _targets(tmp_path):
    """The study file with its targets: the library at TRUTH, plus seeded reading noise."""
    text = STUDY + "".join(f"[[fit.target]]\nat = {{T_mean = {T}}}\nvalue = 0.0\nsigma = {SIGMA}\n" for T in TORQUES)
    (tmp_path / "probe.toml").write_text(text)
    study = load(tmp_path / "probe.toml")
    truth = [TRUTH["k2"] / math.radians(1.0), math.radians(TRUTH["theta12"])]
    clean, error = Loss(study, parse(study, study.fit)).model(truth)
    assert not error
    # the twist of seed 004 eq. (1) under T, written here: the runs are the clutch's stage law
    k1 = 0.1
    assert np.allclose(clean, [TRUTH["theta12"] + (T - k1 * TRUTH["theta12"]) / TRUTH["k2"] for T in TORQUES], atol=1e-9)
    noisy = clean + np.random.default_rng(11).normal(0.0, SIGMA, len(clean))
    text = STUDY + "".join(f"[[fit.target]]\nat = {{T_mean = {T}}}\nvalue = {float(v)!r}\nsigma = {SIGMA}\n"
                           for T, v in zip(TORQUES, noisy))
    path = tmp_path / "fit.toml"
    path.write_text(text)
    return path


@pytest.mark.slow
def test_the_fit_recovers_what_made_its_targets_within_its_own_intervals(tmp_path):
    path = _targets(tmp_path)
    out = tmp_path / "fit"
    s = run_fit(load(path), out, workers=2)
    truth_si = {"k2": TRUTH["k2"] / math.radians(1.0), "theta12": math.radians(TRUTH["theta12"])}
    for f in s["free"]:
        lo, hi = f["slice_ci95"]
        assert lo is not None and hi is not None, f  # both identifiable from three torques
        assert hi - lo < 0.5 * (f["range"][1] - f["range"][0])
        lo, hi = f["ci95"]  # the profiles' tolerance (Gauss-Newton: k2 and theta12 are correlated)
        assert lo <= truth_si[f["name"]] <= hi, (f["name"], truth_si[f["name"]], f)
        assert f["slice_ci95"][0] >= lo and f["slice_ci95"][1] <= hi  # a slice is never wider than a profile
    assert s["dof"] == 1 and s["chi2"] < 10.0
    assert (out / "fit.png").stat().st_size > 0 and (out / "slices.png").stat().st_size > 0
    saved = json.loads((out / "fit.json").read_text())
    assert saved["best"] == s["best"] and saved["free"][0]["source"].startswith("test:")
    # resumed: every evaluation is kept, none runs again (the file that records each run as it
    # finishes gains no line), the same answer
    lines = (out / "evals.jsonl").read_text().splitlines()
    again = run_fit(load(path), out, workers=1)
    assert (out / "evals.jsonl").read_text().splitlines() == lines and again["best"] == s["best"]


def test_a_failed_run_costs_inf_and_says_why(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(STUDY + "[[fit.target]]\nat = {T_mean = 1.0, gear = 9}\nvalue = 3.6\nsigma = 0.02\n")
    study = load(path)
    e = Loss(study, parse(study, study.fit))([400.0, 0.06])
    assert e["loss"] == math.inf and "gear = 9 is not a gear pair" in e["error"]


POWERSPLIT = """
name = "recover_branch_stiffness"
topology = "powersplit"
engine = "compiled"
[fixed]
start = "operating"
[run]
stop = 0.005
settle = 0.0025
[fit]
metric = "load_sharing_coefficient_I_stage_HP"
seed = 4
maxiter = 1
popsize = 5
slice_points = 3
polish = true
[[fit.free]]
name = "shaft24H.c"
range = [C_LO, C_HI]
source = "test: the default branch shaft's stiffness -50 % to +50 %"
"""


def test_the_fit_recovers_a_power_split_branch_stiffness_from_its_load_sharing(tmp_path):
    """Seed 003's power split: the stiffness of one HP branch shaft (shaft24H.c) from the load sharing
    coefficients it causes (the HP first stage's and the second stage's, one target each, each with
    its own metric), made by the library at 0.8 of the default with 0.005 of reading noise."""
    from systems.topologies import powersplit

    c0 = powersplit.build().param("shaft24H", "c")
    base = POWERSPLIT.replace("C_LO", repr(0.5 * c0)).replace("C_HI", repr(1.5 * c0))
    metrics = ("load_sharing_coefficient_I_stage_HP", "load_sharing_coefficient_II_stage")
    probe = tmp_path / "probe.toml"
    probe.write_text(base + "".join(f'[[fit.target]]\nmetric = "{m}"\nvalue = 1.0\nsigma = 0.005\n' for m in metrics))
    study = load(probe)
    clean, error = Loss(study, parse(study, study.fit)).model([0.8 * c0])
    assert not error and clean[0] > 1.1 and clean[1] > 1.02  # the softer branch shaft unbalances both stages
    noisy = clean + np.random.default_rng(3).normal(0.0, 0.005, 2)
    path = tmp_path / "fit.toml"
    path.write_text(base + "".join(f'[[fit.target]]\nmetric = "{m}"\nvalue = {float(v)!r}\nsigma = 0.005\n'
                                   for m, v in zip(metrics, noisy)))
    s = run_fit(load(path), tmp_path / "fit", workers=1)
    (f,) = s["free"]
    lo, hi = f["ci95"]
    assert lo <= 0.8 * c0 <= hi and hi - lo < 0.2 * c0, (0.8 * c0, f)
    assert s["dof"] == 1 and [t["metric"] for t in s["targets"]] == list(metrics)


def test_difference_points_stay_in_the_range_and_give_the_derivative_on_a_bound():
    """A best set on its upper bound (where the covariance's points used to be clipped onto the
    best itself: a zero step, no interval): the points step back inside, and the quotient of a
    plane through them is its gradient."""
    from systems.studies.fit import _difference_points

    x, steps, hi = [2.0, 0.5], [1e-6, 1e-6], [2.0, 1.0]  # x0 on its upper bound, x1 inside
    xs = _difference_points(x, steps, hi)
    assert all(p[i] <= hi[i] for p in xs for i in range(2))

    def plane(p):
        return 3.0 * p[0] - 2.0 * p[1]

    grad = [(plane(xs[i + 1]) - plane(xs[0])) / (xs[i + 1][i] - xs[0][i]) for i in range(2)]
    assert grad == pytest.approx([3.0, -2.0], rel=1e-8)
    assert xs[1][0] < x[0] and xs[2][1] > x[1]


def test_the_workers_give_the_in_process_losses_and_a_failed_point_fails_only_its_set(tmp_path):
    """The fit's map over the study layer's worker processes (fit._Workers, two of them): each
    set's loss and model equal the in-process evaluation's to the bit (the same system, engine
    and metric, through the worker protocol), and a set whose run fails (a clutch stiffness below
    its range, refused by validation) costs inf with the parameter named, while the others finish."""
    from systems.studies.fit import _Workers

    study = load(_targets(tmp_path))
    loss = Loss(study, parse(study, study.fit))
    rad = math.radians(1.0)
    xs = [[8.0 / rad, math.radians(3.5)], [-1.0, math.radians(3.0)], [12.0 / rad, math.radians(2.0)]]
    with _Workers(2, 60, None) as pool:
        got = pool.map(loss, xs)
    good = [loss(x) for x in (xs[0], xs[2])]
    assert [got[0]["loss"], got[2]["loss"]] == [g["loss"] for g in good]
    assert [got[0]["model"], got[2]["model"]] == [g["model"] for g in good]
    assert got[1]["loss"] == math.inf and "k2" in got[1]["error"]


def test_a_point_past_the_time_limit_fails_its_set_and_the_replaced_workers_go_on(tmp_path):
    """A target whose run outlasts the [run] timeout (a step of 1e-10 s: 4e7 steps) is killed with
    its worker: that set costs inf with "timeout" in its error, its other target keeps its value,
    and the same pool, its workers replaced, then evaluates a set as this process does."""
    from dataclasses import replace

    from systems.studies.fit import Target, _Workers

    study = load(_targets(tmp_path))
    spec = parse(study, study.fit)
    loss = Loss(study, spec)
    first = spec.targets[0]
    slow = Loss(study, replace(spec, targets=[first, Target({**first.at, "step": 1e-10}, first.value, first.sigma)]))
    x = [8.0 / math.radians(1.0), math.radians(3.5)]
    with _Workers(2, 3.0, None) as pool:
        got = pool.map(slow, [x])[0]
        again = pool.map(loss, [x])[0]
    assert got["loss"] == math.inf and "timeout" in got["error"]
    assert got["model"][0] == loss(x)["model"][0] and math.isnan(got["model"][1])
    assert again == loss(x)
