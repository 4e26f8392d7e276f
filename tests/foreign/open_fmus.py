"""Build the third-party FMUs of the open-systems tests, as other tools would export them.

    build(dest_dir, "EngineMap") -> dest_dir/EngineMap.fmu     (also "SpeedGovernor", "TorqueProbe")

Each is a hand-written C model (tests/foreign/open/<model>.c) compiled with the system C compiler
against fmpy's FMI 2.0 headers around a shared runtime (open/fmi2_skeleton.c), with a
modelDescription.xml written here: their own variable names, value references, units, start
values, ranges and ModelStructure, none of them the library's.  The variable table below is the
one source of both the XML and the C header (vars.h) the model includes.  Importable by path.
"""
from __future__ import annotations

import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import fmpy

HERE = Path(__file__).resolve().parent / "open"

# unit -> SI base exponents (the units these tools declare)
UNITS = {"N.m": {"kg": 1, "m": 2, "s": -2}, "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
         "rad/s": {"rad": 1, "s": -1}, "rad": {"rad": 1}, "Hz": {"s": -1}, "s": {"s": 1}, "s/rad": {"s": 1, "rad": -1},
         "1": {}}

# (name, value reference, type, causality, unit, start, min, max, description)
MODELS = {
    "EngineMap": dict(
        file="engine_map.c", guid="{3b1e9f0a-7c44-4d21-8e6b-5a0f2c9d7e31}", tool="EngineSim 7.2 (mean-value export)",
        description="Mean-value engine: crank torque from throttle, active cylinders, ignition and crank speed",
        variables=[
            ("torqueMax", 1001, "Real", "parameter", "N.m", 150.0, 0.0, None, "Full-load torque"),
            ("pulseAmplitude", 1002, "Real", "parameter", "N.m", 0.0, None, None, "Firing pulsation amplitude"),
            ("pulseFrequency", 1003, "Real", "parameter", "Hz", 25.0, 0.0, None, "Firing pulsation frequency"),
            ("friction", 1004, "Real", "parameter", "N.m.s/rad", 0.0, 0.0, None, "Viscous friction of the crank"),
            ("cylinders", 1005, "Integer", "parameter", None, 4, 1, 16, "Number of cylinders"),
            ("crankSpeed", 11, "Real", "input", "rad/s", 0.0, None, None, "Crankshaft speed"),
            ("throttle", 12, "Real", "input", "1", 0.0, 0.0, 1.0, "Throttle position"),
            ("activeCylinders", 13, "Integer", "input", None, 4, 0, 16, "Cylinders firing"),
            ("ignition", 14, "Boolean", "input", None, True, None, None, "Ignition on (false: fuel cut)"),
            ("crankTorque", 50, "Real", "output", "N.m", None, None, None, "Torque on the crankshaft"),
        ],
        depends={"crankTorque": ["crankSpeed", "throttle", "activeCylinders", "ignition"]}),
    "SpeedGovernor": dict(
        file="speed_governor.c", guid="{c0a85e11-2f6d-4b7e-9d03-61e4b8a2f5c7}", tool="CtrlGen 3.1",
        description="PI speed governor with cylinder deactivation and overspeed fuel cut",
        variables=[
            ("Kp", 1, "Real", "parameter", "s/rad", 0.05, 0.0, None, "Proportional gain, throttle per rad/s"),
            ("Ti", 2, "Real", "parameter", "s", 0.5, 0.0, None, "Integral time"),
            ("speedTarget", 3, "Real", "parameter", "rad/s", 80.0, None, None, "Speed set point"),
            ("lowLoad", 4, "Real", "parameter", "1", 0.2, 0.0, 1.0, "Throttle below which half the cylinders fire"),
            ("overspeed", 5, "Real", "parameter", "rad/s", 1.0e9, None, None, "Speed above which the fuel is cut"),
            ("integralStart", 6, "Real", "parameter", "rad", 0.0, None, None, "Initial integral of the error"),
            ("cylinders", 7, "Integer", "parameter", None, 4, 2, 16, "Cylinders of the engine"),
            ("label", 8, "String", "parameter", None, "governor", None, None, "Name shown in the tool's log"),
            ("measuredSpeed", 20, "Real", "input", "rad/s", 0.0, None, None, "Measured speed"),
            ("enable", 21, "Boolean", "input", None, True, None, None, "Controller enabled"),
            ("throttle", 30, "Real", "output", "1", None, None, None, "Throttle demand, clamped to [0, 1]"),
            ("error", 31, "Real", "output", "rad/s", None, None, None, "Speed error speedTarget - measuredSpeed"),
            ("integral", 32, "Real", "output", "rad", None, None, None, "Integral of the error"),
            ("saturated", 33, "Boolean", "output", None, None, None, None, "Throttle demand clamped"),
            ("cylinderRequest", 34, "Integer", "output", None, None, None, None, "Cylinders to fire"),
            ("ignition", 35, "Boolean", "output", None, None, None, None, "Ignition on (false at overspeed)"),
        ],
        depends={"throttle": ["measuredSpeed", "enable"], "error": ["measuredSpeed"], "integral": [],
                 "saturated": ["measuredSpeed", "enable"], "cylinderRequest": ["measuredSpeed", "enable"],
                 "ignition": ["measuredSpeed"]}),
    "TorqueProbe": dict(
        file="torque_probe.c", guid="{9e2d4c6b-1a3f-4f58-b7c2-0d8e6a4f1b93}", tool="MeasureKit 1.0",
        description="Pass-through torque probe: torqueOut = torqueIn",
        variables=[
            ("torqueIn", 100, "Real", "input", "N.m", 0.0, None, None, "Torque into the probe"),
            ("torqueOut", 200, "Real", "output", "N.m", None, None, None, "Torque out of the probe"),
            ("steps", 201, "Integer", "output", None, None, None, None, "Steps taken"),
        ],
        depends={"torqueOut": ["torqueIn"], "steps": []}),
}


def _c_value(kind, start):
    if kind == "Real":
        return repr(float(start or 0.0))
    if kind == "String":
        return '"' + (start or "") + '"'
    return str(int(bool(start)) if kind == "Boolean" else int(start or 0))


def _header(name, m) -> str:
    """vars.h: the variable table, the start values and the instance of the model."""
    stores = {"Real": ("R", []), "Integer": ("I", []), "Boolean": ("B", []), "String": ("S", [])}
    slots = {"Real": [], "Int": [], "String": []}
    lines = ["/* generated by tests/foreign/open_fmus.py: do not edit */", '#include "fmi2Functions.h"',
             f'#define MODEL_GUID "{m["guid"]}"', "",
             "typedef struct { fmi2ValueReference vr; char kind; char causality; int slot; const char *name; } Var;"]
    table = []
    for v in m["variables"]:
        vname, vr, kind, causality, *_ = v
        store = "Real" if kind == "Real" else "String" if kind == "String" else "Int"
        slot = len(slots[store])
        slots[store].append(_c_value(kind, v[5]))
        prefix = stores[kind][0]
        lines.append(f"#define {prefix}_{vname} {slot}")
        table.append(f"    {{{vr}u, '{kind[0]}', '{causality[0]}', {slot}, \"{vname}\"}},")
    n_real, n_int, n_str = (len(slots[k]) for k in ("Real", "Int", "String"))
    lines += [f"#define N_REAL {n_real}", f"#define N_INT {n_int}", f"#define N_STRING {n_str}",
              "static const Var VARS[] = {", *table, "};",
              f"static const double REAL_START[N_REAL + 1] = {{{', '.join(slots['Real'] + ['0.0'])}}};",
              f"static const int INT_START[N_INT + 1] = {{{', '.join(slots['Int'] + ['0'])}}};",
              f"static const char *const STRING_START[N_STRING + 1] = {{{', '.join(slots['String'] + ['0'])}}};",
              "typedef struct {", "    char *name;", "    fmi2CallbackLogger logger;",
              "    fmi2ComponentEnvironment env;", "    int logging, mode;", "    double time;",
              "    double r[N_REAL + 1];", "    int i[N_INT + 1];", "    char *s[N_STRING + 1];", "} Model;", ""]
    return "\n".join(lines)


def _xml(name, m) -> str:
    index = {v[0]: i for i, v in enumerate(m["variables"], start=1)}
    units = sorted({v[4] for v in m["variables"] if v[4]})
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{m["guid"]}"',
           f'  description={quoteattr(m["description"])} generationTool={quoteattr(m["tool"])}',
           '  variableNamingConvention="flat" numberOfEventIndicators="0">',
           f'  <CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true"'
           ' canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false"'
           ' providesDirectionalDerivative="false"/>',
           '  <UnitDefinitions>']
    for u in units:
        attrs = " ".join(f'{k}="{e}"' for k, e in UNITS[u].items())
        out.append(f'    <Unit name="{u}"><BaseUnit {attrs}/></Unit>')
    out += ['  </UnitDefinitions>', '  <LogCategories><Category name="logStatusError"/><Category name="logAll"/>'
            '</LogCategories>', '  <ModelVariables>']
    for vname, vr, kind, causality, unit, start, lo, hi, desc in m["variables"]:
        if causality == "parameter":
            head = 'causality="parameter" variability="fixed" initial="exact"'
        elif causality == "input":
            head = 'causality="input" variability="discrete"' if kind != "Real" else \
                'causality="input" variability="continuous"'
        else:
            head = ('causality="output" variability="continuous"' if kind == "Real" else
                    'causality="output" variability="discrete"') + ' initial="calculated"'
        attrs = ""
        if unit:
            attrs += f' unit="{unit}"'
        if lo is not None:
            attrs += f' min="{lo}"'
        if hi is not None:
            attrs += f' max="{hi}"'
        if start is not None:
            value = ("true" if start else "false") if kind == "Boolean" else start
            attrs += f' start={quoteattr(str(value))}'
        out.append(f'    <ScalarVariable name="{vname}" valueReference="{vr}" description={quoteattr(desc)} {head}>'
                   f'<{kind}{attrs}/></ScalarVariable>')
    out += ['  </ModelVariables>', '  <ModelStructure>', '    <Outputs>']
    outputs = [v[0] for v in m["variables"] if v[3] == "output"]
    for o in outputs:
        deps = " ".join(str(index[i]) for i in m["depends"][o])
        out.append(f'      <Unknown index="{index[o]}" dependencies="{deps}"/>')
    out += ['    </Outputs>', '    <InitialUnknowns>']
    knowns = [v[0] for v in m["variables"] if v[3] in ("parameter", "input")]
    for o in outputs:
        out.append(f'      <Unknown index="{index[o]}" dependencies="{" ".join(str(index[k]) for k in knowns)}"/>')
    out += ['    </InitialUnknowns>', '  </ModelStructure>', '</fmiModelDescription>', '']
    return "\n".join(out)


def build(dest_dir, name) -> Path:
    """Compile and package one model; return dest_dir/<name>.fmu."""
    m = MODELS[name]
    dest_dir = Path(dest_dir)
    dest_dir.mkdir(parents=True, exist_ok=True)
    headers = Path(fmpy.__file__).parent / "c-code"
    with tempfile.TemporaryDirectory(prefix=f"{name}_") as tmp:
        root = Path(tmp)
        src = root / "sources"
        src.mkdir()
        for f in (m["file"], "fmi2_skeleton.c"):
            shutil.copy2(HERE / f, src / f)
        (src / "vars.h").write_text(_header(name, m))
        binary = root / "binaries" / "linux64" / f"{name}.so"
        binary.parent.mkdir(parents=True)
        cmd = ["cc", "-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=gnu99", "-Wall", "-Wextra",
               "-Wno-unused-parameter", "-I", str(headers), "-I", str(src), "-o", str(binary), str(src / m["file"]),
               "-lm"]
        result = subprocess.run(cmd, capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"compiling {m['file']} failed:\n{' '.join(cmd)}\n{result.stderr}")
        (root / "modelDescription.xml").write_text(_xml(name, m), encoding="utf-8")
        fmu = dest_dir / f"{name}.fmu"
        with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
            for path in sorted(root.rglob("*")):
                if path.is_file():
                    z.write(path, path.relative_to(root).as_posix())
    return fmu


def build_all(dest_dir) -> dict:
    return {name: build(dest_dir, name) for name in MODELS}


if __name__ == "__main__":
    import sys

    print(build_all(sys.argv[1] if len(sys.argv) > 1 else "."))
