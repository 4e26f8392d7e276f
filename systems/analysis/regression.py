"""The regression cases: every topology's default run through the FMUs and the monolithic path,
and four points of seed 001's internal-pair sweep.  Their results before a restructuring are in
tests/reference (scripts/regression.py records and checks them; tests/test_regression.py runs them)."""
from __future__ import annotations

from ..engines.cosim import run_cosim
from ..engines.monolithic import run_monolithic
from ..topologies import get
from ..topologies.internal_pair import internal_pair, natural_frequency

# outputs renamed or re-signed since the references were recorded: old -> (new, factor)
RENAMED: dict = {
    # every two-flange element: phi_rel = phi_b - phi_a and tau = Modelica's flange_b.tau (components.interfaces)
    "clutch.dtheta": ("clutch.phi_rel", -1.0),
    "clutch.tau": ("clutch.tau", -1.0),
    "spring.T23": ("spring.tau", 1.0),
}

SWEEP_RATIOS = (0.3, 0.6, 1.0, 1.4)  # f_mesh / f_n of the internal pair (scripts/meshing_states.py)
SWEEP_PERIODS = 120


def cases():
    """name -> run(fmu_dir) -> Results."""
    def topology(name, engine):
        def run(fmu_dir):
            system = get(name).build()
            if engine == "fmu":
                return run_cosim(system, fmu_dir)
            return run_monolithic(system)
        return run

    def sweep(ratio):
        def run(fmu_dir):
            system = internal_pair(ratio * natural_frequency(), periods=SWEEP_PERIODS)
            return run_cosim(system, fmu_dir)
        return run

    out = {}
    for name in ("driveline", "antibacklash", "powersplit"):
        out[f"{name}-fmu"] = topology(name, "fmu")
        out[f"{name}-monolithic"] = topology(name, "monolithic")
    for r in SWEEP_RATIOS:
        out[f"internal_pair-{r:g}"] = sweep(r)
    return out
