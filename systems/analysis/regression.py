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


def _engine(engine, system, fmu_dir):
    if engine == "fmu":
        return run_cosim(system, fmu_dir)
    if engine == "compiled":
        from ..engines.compiled import run_compiled

        return run_compiled(system)
    return run_monolithic(system, events=False)  # the references were recorded without event location


def cases():
    """name -> (reference name, run(fmu_dir) -> Results).  The compiled engine's cases are held
    against the FMU co-simulation's references: it is that path's twin, to the bit."""
    def topology(name, engine):
        # the references are the defaults when they were recorded: the driveline's step was 1e-5 s then
        pinned = {"driveline": {"step": 1e-5}}.get(name, {})
        return lambda fmu_dir: _engine(engine, get(name).build(**pinned), fmu_dir)

    def sweep(ratio, engine):
        return lambda fmu_dir: _engine(engine, internal_pair(ratio * natural_frequency(), periods=SWEEP_PERIODS),
                                       fmu_dir)

    out = {}
    for name in ("driveline", "antibacklash", "powersplit"):
        out[f"{name}-fmu"] = (f"{name}-fmu", topology(name, "fmu"))
        out[f"{name}-monolithic"] = (f"{name}-monolithic", topology(name, "monolithic"))
        out[f"{name}-compiled"] = (f"{name}-fmu", topology(name, "compiled"))
    for r in SWEEP_RATIOS:
        out[f"internal_pair-{r:g}"] = (f"internal_pair-{r:g}", sweep(r, "fmu"))
        out[f"internal_pair-{r:g}-compiled"] = (f"internal_pair-{r:g}", sweep(r, "compiled"))
    return out
