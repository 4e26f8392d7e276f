"""The plain C host's plans (tests/c_host/host.c): which inputs each block FMU gets, the host's
command line, and the values fmpy reads for the same calls."""
from __future__ import annotations

from fmpy import read_model_description

from systems.engines.fmu import Fmu

# a few inputs per block so the outputs are not all zero: (name, value)
INPUTS = {
    "Inertia": [("J", 2.0), ("tau_a", 4.0), ("tau_d", -1.0)],
    "SpringDamper": [("c", 100.0), ("d", 0.5), ("phi_b", 0.3), ("w_a", 2.0)],
    "Clutch": [("phi_a", 0.1), ("w_a", 1.0)],
    "GearMesh": [("phi_a", 0.01), ("w_a", 1.0), ("k_model", 0)],
    "AntibacklashSpring": [("phi_b", 1e-3)],
    "TorqueSource": [],
    "SpeedSource": [("w0", 10.0), ("dwdt", 3.0), ("tau_a", 2.0)],
    "Load": [("T_load", 1.5), ("d_load", 0.1), ("w", 20.0)],
    "LateralBearing": [("Fx_a", 100.0), ("Fy_b", -50.0)],
    "LineOfAction": [("phi_a", 0.01), ("w_a", 1.0), ("x_a", 1e-6), ("vy_b", 1e-3), ("F", 200.0)],
    "GroundSpringDamper": [("c", 50.0), ("d", 0.2), ("phi", 0.02), ("w", 3.0)],
}


def host_plan(fmu_path, nsteps=10):
    md = read_model_description(str(fmu_path))
    byname = {v.name: v for v in md.modelVariables}
    sets = [(byname[n].valueReference, v) for n, v in INPUTS[md.modelName]]
    # Integer parameters cannot be set through fmi2SetReal: leave those at their start in the host
    sets = [(vr, v) for (vr, v), (n, _) in zip(sets, INPUTS[md.modelName]) if byname[n].type == "Real"]
    gets = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    return md, sets, gets, float(md.defaultExperiment.stepSize), nsteps


def host_args(unzipped, md, sets, gets, h, nsteps):
    out = [str(unzipped), md.coSimulation.modelIdentifier, str(nsteps), repr(h), str(len(sets))]
    for vr, v in sets:
        out += [str(vr), repr(float(v))]
    return out + [str(len(gets))] + [str(v.valueReference) for v in gets]


def fmpy_values(fmu_path, md, sets, gets, h, nsteps):
    byvr = {v.valueReference: v.name for v in md.modelVariables}
    with Fmu(fmu_path, md.modelName) as f:
        f.initialize(0.0, None, **{byvr[vr]: v for vr, v in sets})
        for n in range(nsteps):
            f.do_step(n * h, h)
        return {v.valueReference: f.get(v.name) for v in gets}
