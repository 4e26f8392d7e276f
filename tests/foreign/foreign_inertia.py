"""Build ForeignInertia.fmu: a hand-written C inertia packaged as another tool would export it.

Importable by path (no relative imports): ``build_foreign_inertia(dest_dir)`` compiles inertia.c
with the system C compiler against the FMI 2.0 headers shipped with fmpy, writes
modelDescription.xml and zips both into ``dest_dir/ForeignInertia.fmu``.  The physics is the
library's Inertia term for term, so the binary is built with -ffp-contract=off (no fused
multiply-add) to round as Python does.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import zipfile
from datetime import datetime, timezone
from pathlib import Path
from xml.sax.saxutils import quoteattr

import fmpy

MODEL_IDENTIFIER = "ForeignInertia"
SOURCE = Path(__file__).resolve().parent / "inertia.c"
TORQUES = [f"torque{i}" for i in range(1, 7)]

# (name, value reference, causality, unit, description, start)
VARIABLES = [
    ("inertia", 1, "parameter", "kg.m2", "Moment of inertia", 1.0e-3),
    ("angleStart", 2, "parameter", "rad", "Angle before the first step", 0.0),
    ("speedStart", 3, "parameter", "rad/s", "Angular speed before the first step", 0.0),
    *[(name, 11 + i, "input", "N.m", f"Torque applied to the body by connection {i + 1}", 0.0)
      for i, name in enumerate(TORQUES)],
    ("angle", 30, "output", "rad", "Absolute rotation angle", None),
    ("speed", 31, "output", "rad/s", "Angular speed (synchronous estimate at the communication point)", None),
    ("acceleration", 32, "output", "rad/s2", "Angular acceleration from the torques currently applied", None),
]

# output -> the variables it depends on: (at communication points, at initialization)
DEPENDENCIES = {
    "angle": ([], ["angleStart"]),
    "speed": ([], ["speedStart"]),
    "acceleration": (TORQUES, ["inertia", *TORQUES]),
}

# unit name -> SI base unit exponents
UNITS = {
    "kg.m2": {"kg": 1, "m": 2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
}


def _guid() -> str:
    match = re.search(r'#define\s+FI_GUID\s+"([^"]+)"', SOURCE.read_text())
    if not match:
        raise RuntimeError(f"no FI_GUID in {SOURCE}")
    return match.group(1)


def _model_description() -> str:
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<fmiModelDescription',
        '  fmiVersion="2.0"',
        f'  modelName="{MODEL_IDENTIFIER}"',
        f'  guid="{_guid()}"',
        '  description="Rotational inertia with six torque inputs (hand-written C, foreign to the library)"',
        '  author="tests/foreign"',
        '  version="1.0"',
        '  generationTool="hand-written C, tests/foreign/foreign_inertia.py"',
        f'  generationDateAndTime="{stamp}"',
        '  variableNamingConvention="flat"',
        '  numberOfEventIndicators="0">',
        f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}"',
        '    canHandleVariableCommunicationStepSize="true"',
        '    canInterpolateInputs="false"',
        '    maxOutputDerivativeOrder="0"',
        '    canRunAsynchronuously="false"',
        '    canBeInstantiatedOnlyOncePerProcess="false"',
        '    canNotUseMemoryManagementFunctions="false"',
        '    canGetAndSetFMUstate="true"',
        '    canSerializeFMUstate="true"',
        '    providesDirectionalDerivative="true">',
        '    <SourceFiles>',
        f'      <File name="{SOURCE.name}"/>',
        '    </SourceFiles>',
        '  </CoSimulation>',
        '  <UnitDefinitions>',
    ]
    for unit, exponents in UNITS.items():
        attrs = " ".join(f'{k}="{v}"' for k, v in exponents.items())
        lines += [f'    <Unit name="{unit}">', f'      <BaseUnit {attrs}/>', '    </Unit>']
    lines += [
        '  </UnitDefinitions>',
        '  <LogCategories>',
        '    <Category name="logStatusError" description="Calls that return fmi2Error"/>',
        '    <Category name="logCalls" description="Life-cycle calls"/>',
        '  </LogCategories>',
        '  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>',
        '  <ModelVariables>',
    ]
    for index, (name, vr, causality, unit, description, start) in enumerate(VARIABLES, start=1):
        if causality == "parameter":
            head = 'causality="parameter" variability="fixed" initial="exact"'
        elif causality == "input":
            head = 'causality="input" variability="continuous"'
        else:
            head = 'causality="output" variability="continuous" initial="calculated"'
        real = f'<Real unit="{unit}"' + ("" if start is None else f' start="{start!r}"')
        if name == "inertia":
            real += ' min="0"'
        lines += [
            f'    <!-- index {index} -->',
            f'    <ScalarVariable name="{name}" valueReference="{vr}" description={quoteattr(description)} {head}>',
            f'      {real}/>',
            '    </ScalarVariable>',
        ]
    index = {v[0]: i for i, v in enumerate(VARIABLES, start=1)}
    deps = lambda names: " ".join(str(index[n]) for n in names)  # noqa: E731
    lines += ['  </ModelVariables>', '  <ModelStructure>', '    <Outputs>']
    # angle and speed depend on no input: a master reads them first, and no loop closes through a damper
    lines += [f'      <Unknown index="{index[o]}" dependencies="{deps(d[0])}"/>' for o, d in DEPENDENCIES.items()]
    lines += ['    </Outputs>', '    <InitialUnknowns>']
    lines += [f'      <Unknown index="{index[o]}" dependencies="{deps(d[1])}"/>' for o, d in DEPENDENCIES.items()]
    lines += ['    </InitialUnknowns>', '  </ModelStructure>', '</fmiModelDescription>', '']
    return "\n".join(lines)


def build_foreign_inertia(dest_dir) -> Path:
    """Compile and package ForeignInertia; return the path of dest_dir/ForeignInertia.fmu."""
    dest_dir = Path(dest_dir)
    dest_dir.mkdir(parents=True, exist_ok=True)
    headers = Path(fmpy.__file__).parent / "c-code"
    compiler = shutil.which("cc")
    if compiler is None:
        raise RuntimeError("no C compiler 'cc' on PATH")
    with tempfile.TemporaryDirectory(prefix="foreign_inertia_") as tmp:
        root = Path(tmp)
        binary = root / "binaries" / "linux64" / f"{MODEL_IDENTIFIER}.so"
        binary.parent.mkdir(parents=True)
        cmd = [compiler, "-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=c99", "-Wall", "-Wextra",
               "-I", str(headers), "-o", str(binary), str(SOURCE)]
        result = subprocess.run(cmd, capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"compiling {SOURCE.name} failed:\n{' '.join(cmd)}\n{result.stdout}{result.stderr}")
        (root / "sources").mkdir()
        shutil.copy2(SOURCE, root / "sources" / SOURCE.name)
        (root / "modelDescription.xml").write_text(_model_description(), encoding="utf-8")

        fmu = dest_dir / f"{MODEL_IDENTIFIER}.fmu"
        with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
            for path in sorted(root.rglob("*")):
                if path.is_file():
                    z.write(path, path.relative_to(root).as_posix())
    return fmu


if __name__ == "__main__":
    import sys

    print(build_foreign_inertia(sys.argv[1] if len(sys.argv) > 1 else "."))
