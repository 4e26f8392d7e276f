"""An FMI 2.0 co-simulation modelDescription rewritten in FMI 3.0's form: the one converter of both
FMI 3.0 builds, the native one (components.fmi.c.export, --native --fmi3) and the Python one
(components.fmi.build, --fmi3).

The same variables, value references, descriptions, causalities, variabilities, units, display
units, ranges and start values; the ModelStructure's Outputs and InitialUnknowns as `Output` and
`InitialUnknown` with the same dependencies, by value reference; the unit definitions and the
default experiment as they are.  FMI 3.0 requires an independent variable: `time`, at the next
free value reference (the number of the FMI 2.0 variables), which the binaries answer with the
FMU's clock.  The instantiation token is the FMI 2.0 guid.  The capabilities are the FMI 2.0
ones (needsExecutionTool, FMU state, variable steps), with no event mode and no intermediate
update; mightReturnEarlyFromDoStep is the caller's word (a block with event outputs).
"""
from __future__ import annotations

from xml.etree import ElementTree
from xml.etree.ElementTree import Element, SubElement

FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}


def fmi3_description(two: bytes, model_identifier: str, might_return_early: bool) -> bytes:
    """The FMI 3.0 modelDescription.xml of the FMI 2.0 one `two` (bytes of its XML)."""
    two = ElementTree.fromstring(two)
    cs2 = two.find("CoSimulation")
    root = Element("fmiModelDescription", {"fmiVersion": "3.0", "modelName": two.get("modelName"),
                                           "instantiationToken": two.get("guid"),
                                           "description": two.get("description", ""),
                                           "generationTool": two.get("generationTool"),
                                           "variableNamingConvention": "flat"})
    for key in ("author", "version", "license"):
        if two.get(key):
            root.set(key, two.get(key))
    SubElement(root, "CoSimulation", {
        "modelIdentifier": model_identifier,
        "needsExecutionTool": cs2.get("needsExecutionTool", "false"),
        "canBeInstantiatedOnlyOncePerProcess": cs2.get("canBeInstantiatedOnlyOncePerProcess", "false"),
        "canGetAndSetFMUState": cs2.get("canGetAndSetFMUstate", "false"),
        "canSerializeFMUState": cs2.get("canSerializeFMUstate", "false"),
        "canHandleVariableCommunicationStepSize": cs2.get("canHandleVariableCommunicationStepSize", "false"),
        "hasEventMode": "false",
        "providesIntermediateUpdate": "false",
        # a block with event outputs returns early at them when the host allows it
        "mightReturnEarlyFromDoStep": "true" if might_return_early else "false"})
    units = two.find("UnitDefinitions")
    if units is not None:
        root.append(units)  # the same elements in both versions: Unit, BaseUnit, DisplayUnit
    exp = two.find("DefaultExperiment")
    if exp is not None:
        root.append(exp)
    variables = SubElement(root, "ModelVariables")
    scalars = list(two.find("ModelVariables"))
    vr_of = {i: sv.get("valueReference") for i, sv in enumerate(scalars, start=1)}
    time_vr = str(len(scalars))
    SubElement(variables, "Float64", {"name": "time", "valueReference": time_vr, "causality": "independent",
                                      "variability": "continuous", "description": "Simulation time"})
    for sv in scalars:
        typed = sv[0]
        attrs = {k: sv.get(k) for k in ("name", "valueReference", "description", "causality", "variability",
                                        "initial") if sv.get(k) is not None}
        for k in ("unit", "displayUnit", "min", "max"):
            if typed.get(k) is not None:
                attrs[k] = typed.get(k)
        var = SubElement(variables, FMI3_TYPES[typed.tag], attrs)
        if typed.get("start") is not None:
            if typed.tag == "String":
                SubElement(var, "Start", {"value": typed.get("start")})
            else:
                var.set("start", typed.get("start"))
    structure = SubElement(root, "ModelStructure")
    two_structure = two.find("ModelStructure")
    for tag2, tag3 in (("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")):
        for u in two_structure.find(tag2) if two_structure.find(tag2) is not None else []:
            attrs = {"valueReference": vr_of[int(u.get("index"))]}
            if u.get("dependencies") is not None:
                attrs["dependencies"] = " ".join(vr_of[int(i)] for i in u.get("dependencies").split())
            SubElement(structure, tag3, attrs)
    ElementTree.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ElementTree.tostring(root, encoding="utf-8") + b"\n"
