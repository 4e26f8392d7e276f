"""The regression cases: every topology's default run through the FMUs and the monolithic path,
and four points of seed 001's internal-pair sweep.  Their results before a restructuring are in
tests/reference (scripts/regression.py records and checks them; tests/test_regression.py runs them)."""
from __future__ import annotations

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
            from systems.topologies import get

            system = get(name).build()
            if engine == "fmu":
                return _run_cosim()(system, fmu_dir)
            return _run_monolithic()(system)
        return run

    def sweep(ratio):
        def run(fmu_dir):
            internal_pair, natural_frequency = _meshing()
            system = internal_pair(ratio * natural_frequency(), periods=SWEEP_PERIODS)
            return _run_cosim()(system, fmu_dir)
        return run

    out = {}
    for name in ("driveline", "antibacklash", "powersplit"):
        out[f"{name}-fmu"] = topology(name, "fmu")
        out[f"{name}-monolithic"] = topology(name, "monolithic")
    for r in SWEEP_RATIOS:
        out[f"internal_pair-{r:g}"] = sweep(r)
    return out


def _run_cosim():
    try:
        from systems.engines import run_cosim
    except ImportError:
        from systems.cosim import run_cosim
    return run_cosim


def _run_monolithic():
    try:
        from systems.engines import run_monolithic
    except ImportError:
        from systems.monolithic import run_monolithic
    return run_monolithic


def _meshing():
    try:
        from systems.topologies.internal_pair import internal_pair, natural_frequency
    except ImportError:
        from systems.meshing import internal_pair, natural_frequency
    return internal_pair, natural_frequency


