"""The one reader of an FMU's modelDescription.xml (through fmpy), for every part of the layer
that needs to know an FMU without running it: the FMU host, a system's ports and validation,
the calling order, the SSP and Container FMU exports.

    d = read("fmus/GearMesh.fmu")
    d.variables["tau_a"]      # Variable(name, causality, type, unit, start, value_reference, ...)
    d.dependencies["tau_a"]   # the inputs the output depends on at the same instant

An output without dependency information (no `dependencies` attribute in its ModelStructure)
is taken to depend on every input.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

INTEGER_TYPES = ("Integer", "Enumeration", "Boolean")
# the kinds of value a connection carries: an Enumeration travels as an Integer
KINDS = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean", "String": "String",
         "Float64": "Real", "Int32": "Integer"}  # FMI 3.0's: through the same families (systems.engines.fmu3)


@dataclass(frozen=True)
class Variable:
    name: str
    causality: str          # parameter | input | output | local | independent ...
    type: str               # Real | Integer | Enumeration | Boolean | String
    unit: str               # "" if none (the declared type's unit when the variable names none)
    start: object           # as written in the file; None if no start value
    value_reference: int
    variability: str
    description: str
    min: object = None      # as written in the file (a string), None if not declared
    max: object = None

    @property
    def kind(self) -> str:
        """Real, Integer (also an Enumeration), Boolean or String: which FMI get/set functions carry it."""
        return KINDS.get(self.type, self.type)

    @property
    def integer(self) -> bool:
        """Read and written through the integer functions of FMI (getInteger/setInteger)."""
        return self.type in INTEGER_TYPES


@dataclass(frozen=True)
class Description:
    path: Path
    model_name: str
    guid: str
    model_identifier: str | None  # of the co-simulation interface; None: not a co-simulation FMU
    variables: dict               # name -> Variable, in the file's order
    dependencies: dict            # output name -> frozenset of input names
    model: object = field(repr=False)  # fmpy's ModelDescription, for the fmpy tools that take it

    def model_variable(self, name):
        """fmpy's ModelVariable of that name (fmpy.container_fmu wants its own objects)."""
        for v in self.model.modelVariables:
            if v.name == name:
                return v
        raise KeyError(f"{self.path.name}: no variable {name!r}")


def _unit(v) -> str:
    return v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""


def read(path, validate=False) -> Description:
    from fmpy import read_model_description

    path = Path(path)
    if not (path.is_file() or path.is_dir()):  # a device (/dev/zero), a FIFO: would hang inside zipfile
        raise ValueError(f"{str(path)!r} is not a regular file" if path.exists() else f"{str(path)!r} does not exist")
    md = read_model_description(str(path), validate=validate)
    variables = {v.name: Variable(v.name, v.causality, v.type, _unit(v), v.start, v.valueReference,
                                  v.variability, v.description or "", getattr(v, "min", None),
                                  getattr(v, "max", None))
                 for v in md.modelVariables}
    inputs = frozenset(n for n, v in variables.items() if v.causality == "input")
    dependencies = {u.variable.name: inputs if u.dependencies is None
                    else frozenset(v.name for v in u.dependencies if v.name in inputs)
                    for u in md.outputs}
    cs = md.coSimulation
    return Description(path, md.modelName, md.guid, cs.modelIdentifier if cs is not None else None,
                       variables, dependencies, md)
