"""Build ForeignSpring.fmu: a hand-written C spring-damper packaged as another tool would export it.

Importable by path (no relative imports): ``build_foreign_spring(dest_dir)`` compiles
spring_damper.c with the system C compiler against the FMI 2.0 headers shipped with fmpy,
writes modelDescription.xml and zips both into ``dest_dir/ForeignSpring.fmu``.  Built with
-ffp-contract=off: where the target has FMA (aarch64, -march=native) GCC would otherwise fuse
c*x + d*y and round differently from the library's SpringDamper.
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

MODEL_IDENTIFIER = "ForeignSpring"
SOURCE = Path(__file__).resolve().parent / "spring_damper.c"

# (name, value reference, causality, unit, description, start)
VARIABLES = [
    ("stiffness", 100, "parameter", "N.m/rad", "Torsional stiffness of the spring", 1.0e4),
    ("damping", 101, "parameter", "N.m.s/rad", "Viscous damping coefficient", 0.0),
    ("angleOffset", 102, "parameter", "rad", "Relative angle angleB - angleA at which the spring is unloaded", 0.0),
    ("angleA", 7, "input", "rad", "Absolute angle of flange A", 0.0),
    ("speedA", 8, "input", "rad/s", "Angular speed of flange A", 0.0),
    ("angleB", 9, "input", "rad", "Absolute angle of flange B", 0.0),
    ("speedB", 10, "input", "rad/s", "Angular speed of flange B", 0.0),
    ("torqueA", 20, "output", "N.m", "Torque exerted on the body at flange A (+springTorque)", None),
    ("torqueB", 21, "output", "N.m", "Torque exerted on the body at flange B (-springTorque)", None),
    ("springTorque", 22, "output", "N.m",
     "Spring-damper torque stiffness*(angleB-angleA-angleOffset) + damping*(speedB-speedA)", None),
]

# unit name -> SI base unit exponents
UNITS = {
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
}


def _guid() -> str:
    match = re.search(r'#define\s+FS_GUID\s+"([^"]+)"', SOURCE.read_text())
    if not match:
        raise RuntimeError(f"no FS_GUID in {SOURCE}")
    return match.group(1)


def _model_description() -> str:
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<fmiModelDescription',
        '  fmiVersion="2.0"',
        f'  modelName="{MODEL_IDENTIFIER}"',
        f'  guid="{_guid()}"',
        '  description="Rotational spring-damper between two flanges (hand-written C, foreign to the library)"',
        '  author="tests/foreign"',
        '  version="1.0"',
        '  generationTool="hand-written C, tests/foreign/build.py"',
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
        if name == "stiffness":
            real += ' min="0"'
        lines += [
            f'    <!-- index {index} -->',
            f'    <ScalarVariable name="{name}" valueReference="{vr}" description={quoteattr(description)} {head}>',
            f'      {real}/>',
            '    </ScalarVariable>',
        ]
    index = {v[0]: i for i, v in enumerate(VARIABLES, start=1)}
    inputs = " ".join(str(index[v[0]]) for v in VARIABLES if v[2] == "input")
    knowns = " ".join(str(index[v[0]]) for v in VARIABLES if v[2] in ("parameter", "input"))
    outputs = [v[0] for v in VARIABLES if v[2] == "output"]
    lines += ['  </ModelVariables>', '  <ModelStructure>', '    <Outputs>']
    lines += [f'      <Unknown index="{index[o]}" dependencies="{inputs}"/>' for o in outputs]
    lines += ['    </Outputs>', '    <InitialUnknowns>']
    lines += [f'      <Unknown index="{index[o]}" dependencies="{knowns}"/>' for o in outputs]
    lines += ['    </InitialUnknowns>', '  </ModelStructure>', '</fmiModelDescription>', '']
    return "\n".join(lines)


def build_foreign_spring(dest_dir) -> Path:
    """Compile and package ForeignSpring; return the path of dest_dir/ForeignSpring.fmu."""
    dest_dir = Path(dest_dir)
    dest_dir.mkdir(parents=True, exist_ok=True)
    headers = Path(fmpy.__file__).parent / "c-code"
    compiler = shutil.which("cc")
    if compiler is None:
        raise RuntimeError("no C compiler 'cc' on PATH")
    with tempfile.TemporaryDirectory(prefix="foreign_spring_") as tmp:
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

    print(build_foreign_spring(sys.argv[1] if len(sys.argv) > 1 else "."))
