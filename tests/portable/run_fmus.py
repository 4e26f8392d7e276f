"""Run extracted FMUs in fmpy under whichever Python runs this script, and print their Real
outputs as JSON, each value as float.hex (exact).  Needs fmpy only, never this project:
tests/fmi/test_portability.py runs it in virtual environments of other CPython versions.

    python run_fmus.py PLAN.json

PLAN.json: [{"dir": unzipped FMU, "instance": name, "set": {variable: value}, "h": step, "n": steps}]
"""
import json
import sys

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave


def run(entry):
    md = read_model_description(entry["dir"])
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=entry["dir"], modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=entry["instance"])
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    byname = {v.name: v for v in md.modelVariables}
    for name, value in entry["set"].items():
        v = byname[name]
        setter = {"Real": fmu.setReal, "Integer": fmu.setInteger, "String": fmu.setString}[v.type]
        setter([v.valueReference], [value])
    fmu.exitInitializationMode()
    h = entry["h"]
    for i in range(entry["n"]):
        fmu.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
    outs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    values = fmu.getReal([v.valueReference for v in outs])
    fmu.terminate()
    fmu.freeInstance()
    return {v.name: float(x).hex() for v, x in zip(outs, values)}


def main():
    with open(sys.argv[1]) as f:
        plan = json.load(f)
    print(json.dumps({"python": sys.version.split()[0], "values": {e["instance"]: run(e) for e in plan}}))


if __name__ == "__main__":
    main()
