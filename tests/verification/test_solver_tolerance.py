"""The monolithic regression check is right-sized (systems/verification/solver_tolerance.py): it
still passes when scipy's integrator is perturbed the way a new release perturbs it (another
rtol or atol in the eighth digit: another step sequence, another rounding of every step), and
it fails for a change of the physics as small as 1 % of one stiffness.

The release-like runs cover the trajectory part of each check: the driveline to 0.15 s, past its
0.1 s horizon (its statistics beyond it take the full 2 s run, 45 s of the suite's time: the
whole check, statistics included, is `python scripts/regression.py check`, which a release of
numpy or scipy goes through); the antibacklash gear and the power split stay predictable over
their whole runs, and are run over 40 % of them."""
from __future__ import annotations

import json

import pytest

from systems.verification.regression import ATOL, RTOL, cases
from tests.support.paths import TESTS

REFERENCE = TESTS / "reference"
CASES = cases()
RELEASE_LIKE = {
    "driveline": ({"rtol": RTOL * (1 + 1e-7)}, 0.075),
    "antibacklash": ({"atol": ATOL * (1 + 1e-7)}, 0.4),
    # the power split's steps are all at max_step (ten communication steps), where rtol changes
    # nothing: another max_step in the eighth digit moves every step
    "powersplit": ({"max_step": (1 - 1e-7)}, 0.4),  # times the default max_step, ten steps
}
# 1 % on one stiffness of each system, and how far to run it
PHYSICS = {
    "driveline": (("clutch", "k1"), 0.1),
    "antibacklash": (("spring", "ktor"), 0.01),
    "powersplit": (("shaft24H", "c"), 0.02),
}


def _reference(name):
    return json.loads((REFERENCE / f"{name}-monolithic.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("name", list(RELEASE_LIKE))
def test_a_release_like_perturbation_of_the_integrator_passes(name, fmu_dir):
    case, ref = CASES[f"{name}-monolithic"], _reference(name)
    solver, share = RELEASE_LIKE[name]
    system = case.system()
    stop = None if share is None else share * system.stop
    if "max_step" in solver:  # run_monolithic's default without event location: ten communication steps
        solver = {"max_step": solver["max_step"] * 10 * system.step}
    res = case.run(fmu_dir, stop=stop, **solver)
    c = case.check(ref, res, partial=share is not None)
    assert c["ok"], c["text"]
    assert c["detail"]["trajectory"][0] > 0.0, "the perturbation did not move the run: it shows nothing"


@pytest.mark.slow
@pytest.mark.parametrize("name", list(PHYSICS))
def test_one_percent_on_one_stiffness_fails(name, fmu_dir):
    case, ref = CASES[f"{name}-monolithic"], _reference(name)
    (block, param), stop = PHYSICS[name]

    def stiffer(system):
        system.blocks[block].params[param] = system.param(block, param) * 1.01

    changed = case.check(ref, case.run(fmu_dir, stop=stop, edit=stiffer), partial=True)
    assert not changed["ok"], f"1 % on {block}.{param} went unnoticed: {changed['text']}"
    assert "differs from the reference" in changed["text"]
    # and the same short run without the change passes, so it is the change that failed
    assert case.check(ref, case.run(fmu_dir, stop=stop), partial=True)["ok"]
