"""A whole System as one FMU, with FMPy's Container FMU (fmpy.container_fmu).

    export_container(system, fmu_dir, "driveline.fmu")

The container holds our block FMUs in resources/ and FMPy's compiled
container binary, which instantiates them, steps them all with the
fixed step, then transfers the connections one after another in the order
given.  We give the connections in our master's dependency order (inertia
states first, then the torques the force elements compute from them), so
the container reproduces our Gauss-Seidel master exactly.

FMPy puts its container binary in for darwin64, linux64 and win64; we keep
only the platforms every nested FMU carries a binary for (ours: linux64), so
that the container claims no platform it cannot run on.

Container variables: "time", every block parameter as `block.param`
(start = the system's value, applied to the block at instantiation, so a
user can change it in the container), and every recorded variable as an
output `block.port`.  Its ModelStructure says what each output depends on:
no input (it has none), and at initialization the container parameters that
reach it through the blocks' own InitialUnknowns and the connections, so a
tool sees no algebraic loop at initialization where there is none.
"""
from __future__ import annotations

import tempfile
import uuid
from pathlib import Path

from systems.model import order
from systems.model.modeldescription import read


def export_container(system, fmu_dir, path, parallel=False) -> Path:
    from fmpy.container_fmu import Configuration
    from fmpy.container_fmu.cli import create_container_fmu
    from fmpy.container_fmu.config import Component, Connection
    from fmpy.model_description import (BaseUnit, CoSimulation, DefaultExperiment, ModelDescription, ModelVariable,
                                        Unit, Unknown)

    from components.units import UNITS

    path = Path(path)
    system.validate(fmu_dir)
    components, descriptions = {}, {}
    for name in system.blocks:
        fmu = Path(system.fmu_path(name, fmu_dir))
        descriptions[name] = read(fmu, validate=True)
        components[name] = Component(name=name, filename=fmu, modelDescription=descriptions[name].model)

    def var(block, variable):
        return descriptions[block].model_variable(variable)

    # connections in the dependency order of our master, from the FMUs' own ModelStructure
    stages = order(system.fmu_connections(), {n: d.dependencies for n, d in descriptions.items()})
    connections = [Connection(startElement=components[c.src], startConnectors=[var(c.src, c.output)],
                              endElement=components[c.dst], endConnectors=[var(c.dst, c.input)])
                   for stage in stages for c in stage]

    variables = [ModelVariable(name="time", type="Real", causality="independent", variability="continuous",
                               description="Simulation time", unit="s")]
    mappings = {}
    for name, b in system.blocks.items():
        for k, value in zip(b.params, b.fmu_parameters().values()):
            src = var(name, b.variable(k))
            start = ("true" if value else "false") if src.type == "Boolean" else str(value)
            v = ModelVariable(name=f"{name}.{k}", type=src.type, causality="parameter", variability="fixed",
                              initial="exact", start=start, description=src.description, unit=src.unit)
            variables.append(v)
            mappings[v] = [(components[name], src)]
    for ref in system.record:
        block, port = ref.split(".", 1)
        src = var(block, system.blocks[block].variable(port))
        v = ModelVariable(name=ref, type=src.type, causality="output", variability=src.variability,
                          initial="calculated", description=src.description, unit=src.unit)
        variables.append(v)
        mappings[v] = [(components[block], src)]
    md = ModelDescription(
        fmiVersion="2.0", modelName=system.name, instantiationToken="{" + str(uuid.uuid4()) + "}",
        description=f"{system.name} (backlash-fmu) as one FMU: {len(system.blocks)} nested FMUs",
        generationTool="backlash-fmu with fmpy.container_fmu",
        coSimulation=CoSimulation(modelIdentifier="container_fmu", fixedInternalStepSize=system.step,
                                  canHandleVariableCommunicationStepSize=True),
        defaultExperiment=DefaultExperiment(startTime="0.0", stopTime=repr(system.stop), stepSize=repr(system.step)),
        modelVariables=variables)
    # the library's units, else as another tool's FMU defines them
    theirs = {u.name: u for d in descriptions.values() for u in d.model.unitDefinitions}
    md.unitDefinitions = [Unit(name=u, baseUnit=BaseUnit(**UNITS[u])) if u in UNITS else theirs[u]
                          for u in sorted({v.unit for v in variables if v.unit})]
    # the container has no inputs: its outputs depend on none; at initialization each depends on the
    # container parameters that reach it, through the blocks' own InitialUnknowns and the wiring
    outs = [Unknown(index=i + 1, variable=v, dependencies=[]) for i, v in enumerate(variables)
            if v.causality == "output"]
    knowns = initial_knowns(system, descriptions)
    by_name = {v.name: v for v in variables}
    md.outputs = outs
    md.initialUnknowns = [Unknown(index=u.index, variable=u.variable,
                                  dependencies=[by_name[n] for n in knowns(*_port(system, u.variable.name))
                                                if n in by_name])
                          for u in outs]
    config = Configuration(parallelDoStep=parallel, modelDescription=md, components=list(components.values()),
                           connections=connections, variableMappings=mappings)
    with tempfile.TemporaryDirectory(prefix="container_") as tmp:
        raw = Path(tmp) / "raw.fmu"
        (Path(tmp) / "unzipped").mkdir()  # create_container_fmu empties it first
        create_container_fmu(config, Path(tmp) / "unzipped", raw)
        _repair(raw, path, nested_platforms(c.filename for c in components.values()))
    return path


def _port(system, ref):
    block, port = ref.split(".", 1)
    return block, system.blocks[block].variable(port)


def initial_knowns(system, descriptions):
    """knowns(block, fmu_variable) -> the container parameters (`block.param`, in the container's
    variable order) an output depends on in initialization mode: its block's parameters and inputs
    as the block's InitialUnknowns declare them (all of them where it declares nothing), an input
    followed back along its connection to the output that feeds it.  A block parameter the system
    does not expose is a constant of the container, not a known."""
    feeds = {(c.dst, c.input): (c.src, c.output) for c in system.fmu_connections()}
    exposed = {(name, b.variable(k)): f"{name}.{k}" for name, b in system.blocks.items() for k in b.params}
    order = list(exposed.values())
    memo = {}

    def declared(block, variable):
        model = descriptions[block].model
        u = next((u for u in model.initialUnknowns if u.variable.name == variable), None)
        if u is not None and u.dependencies is not None:
            return u.dependencies
        if u is None and model.initialUnknowns:  # not an initial unknown: exact, known from its start
            return []
        return [v for v in model.modelVariables if v.causality in ("parameter", "input")]

    def walk(block, variable, seen=()):
        key = (block, variable)
        if key in memo:
            return memo[key]
        if key in seen:  # a loop at initialization: the FMUs' iteration, not ours to resolve
            return set()
        out = set()
        for d in declared(block, variable):
            if d.causality == "parameter" and (block, d.name) in exposed:
                out.add(exposed[(block, d.name)])
            elif d.causality == "input" and (block, d.name) in feeds:
                out |= walk(*feeds[(block, d.name)], seen + (key,))
        memo[key] = out
        return out

    return lambda block, variable: [n for n in order if n in walk(block, variable)]


def nested_platforms(fmus) -> set[str]:
    """The FMI 2.0 platforms (binaries/<platform>/) every one of the FMUs carries."""
    from fmpy import supported_platforms

    common = None
    for fmu in fmus:
        have = set(supported_platforms(str(fmu))) - {"c-code"}
        common = have if common is None else common & have
    return common or set()


def _repair(raw: Path, path: Path, platforms: set[str]):
    """Three fixes to what fmpy 0.3.32 writes for an FMI 2.0 container: connection types stay
    "Real"/"Integer" in container.json, which its own binary rejects ("unknown variant `Real`");
    the archive holds a stray Container.zip (the archive caught writing itself); and it carries
    the container binary of every platform fmpy ships, whatever the nested FMUs run on."""
    import json
    import zipfile

    if not platforms:
        raise ValueError("the nested FMUs share no platform: a container of them could run nowhere")

    types = {"Real": "Float64", "Integer": "Int32"}
    with zipfile.ZipFile(raw) as src, zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if item.filename == "Container.zip":
                continue
            parts = item.filename.split("/")
            if parts[0] == "binaries" and len(parts) > 2 and parts[1] not in platforms:
                continue
            data = src.read(item.filename)
            if item.filename == "resources/container.json":
                conf = json.loads(data)
                for c in conf["connections"]:
                    c["variableType"] = types.get(c["variableType"], c["variableType"])
                data = json.dumps(conf, indent=2).encode()
            dst.writestr(item, data)
