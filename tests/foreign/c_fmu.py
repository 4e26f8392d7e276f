"""What the builders of the two hand-written C FMUs (foreign_spring.py, foreign_inertia.py) share:
their modelDescription.xml from a variable table, and the compile-and-zip of one C file (plus the
fmi2_common.c it includes) against fmpy's FMI 2.0 headers.  Importable by path, like them.

-ffp-contract=off: where the target has FMA (aarch64, -march=native) GCC would otherwise fuse
a*b + c and round differently from the library's Python physics, which these FMUs match bit for bit.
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

HERE = Path(__file__).resolve().parent
COMMON = HERE / "fmi2_common.c"  # included by each model's file, shipped beside it in sources/


def guid(source: Path, macro: str) -> str:
    match = re.search(rf'#define\s+{macro}\s+"([^"]+)"', source.read_text())
    if not match:
        raise RuntimeError(f"no {macro} in {source}")
    return match.group(1)


def model_description(identifier, guid_, description, tool, source, units, variables, dependencies,
                      bounded=()) -> str:
    """variables: (name, value reference, causality, unit, description, start); dependencies:
    output -> (the variables it depends on at communication points, at initialization);
    bounded: the parameters declared min="0"."""
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<fmiModelDescription',
        '  fmiVersion="2.0"',
        f'  modelName="{identifier}"',
        f'  guid="{guid_}"',
        f'  description="{description}"',
        '  author="tests/foreign"',
        '  version="1.0"',
        f'  generationTool="{tool}"',
        f'  generationDateAndTime="{stamp}"',
        '  variableNamingConvention="flat"',
        '  numberOfEventIndicators="0">',
        f'  <CoSimulation modelIdentifier="{identifier}"',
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
        f'      <File name="{source.name}"/>',
        '    </SourceFiles>',
        '  </CoSimulation>',
        '  <UnitDefinitions>',
    ]
    for unit, exponents in units.items():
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
    for index, (name, vr, causality, unit, text, start) in enumerate(variables, start=1):
        if causality == "parameter":
            head = 'causality="parameter" variability="fixed" initial="exact"'
        elif causality == "input":
            head = 'causality="input" variability="continuous"'
        else:
            head = 'causality="output" variability="continuous" initial="calculated"'
        real = f'<Real unit="{unit}"' + ("" if start is None else f' start="{start!r}"')
        if name in bounded:
            real += ' min="0"'
        lines += [
            f'    <!-- index {index} -->',
            f'    <ScalarVariable name="{name}" valueReference="{vr}" description={quoteattr(text)} {head}>',
            f'      {real}/>',
            '    </ScalarVariable>',
        ]
    index = {v[0]: i for i, v in enumerate(variables, start=1)}

    def deps(names):
        return " ".join(str(index[n]) for n in names)
    lines += ['  </ModelVariables>', '  <ModelStructure>', '    <Outputs>']
    lines += [f'      <Unknown index="{index[o]}" dependencies="{deps(d[0])}"/>' for o, d in dependencies.items()]
    lines += ['    </Outputs>', '    <InitialUnknowns>']
    lines += [f'      <Unknown index="{index[o]}" dependencies="{deps(d[1])}"/>' for o, d in dependencies.items()]
    lines += ['    </InitialUnknowns>', '  </ModelStructure>', '</fmiModelDescription>', '']
    return "\n".join(lines)


def package(identifier, source: Path, xml: str, dest_dir) -> Path:
    """Compile source into binaries/linux64, ship it (and fmi2_common.c) in sources/, zip as
    dest_dir/<identifier>.fmu."""
    dest_dir = Path(dest_dir)
    dest_dir.mkdir(parents=True, exist_ok=True)
    headers = Path(fmpy.__file__).parent / "c-code"
    compiler = shutil.which("cc")
    if compiler is None:
        raise RuntimeError("no C compiler 'cc' on PATH")
    with tempfile.TemporaryDirectory(prefix=f"{identifier}_") as tmp:
        root = Path(tmp)
        binary = root / "binaries" / "linux64" / f"{identifier}.so"
        binary.parent.mkdir(parents=True)
        cmd = [compiler, "-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=c99", "-Wall", "-Wextra",
               "-I", str(headers), "-o", str(binary), str(source)]
        result = subprocess.run(cmd, capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"compiling {source.name} failed:\n{' '.join(cmd)}\n{result.stdout}{result.stderr}")
        (root / "sources").mkdir()
        for path in (source, COMMON):
            shutil.copy2(path, root / "sources" / path.name)
        (root / "modelDescription.xml").write_text(xml, encoding="utf-8")
        fmu = dest_dir / f"{identifier}.fmu"
        with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
            for path in sorted(root.rglob("*")):
                if path.is_file():
                    z.write(path, path.relative_to(root).as_posix())
    return fmu
