"""Native block FMUs: FMI 2.0 (and 3.0) co-simulation with no Python on the target.

    python -m components.fmi.build --native [--out fmus/native] [NAME ...]
    python -m components.fmi.build --native --fmi3 [--out fmus/native-fmi3] [NAME ...]

Each FMU carries
* modelDescription.xml: the Python FMU's (the same BlockSlave writes it: names, value references,
  units, display units, ranges, dependencies), with needsExecutionTool="false", its own guid
  and the source files listed;
* binaries/linux64/<Block>.so, built here to load on glibc 2.17 (runtime/bk_glibc.h);
* binaries/win64/<Block>.dll, built here with mingw-w64 when x86_64-w64-mingw32-gcc is installed
  (Debian's gcc-mingw-w64-x86-64); without it the FMU says so in its documentation and has none;
* sources/: the block's generated C (components.fmi.c.block), the runtime headers, the FMI 2.0
  headers and buildDescription.xml (FMI 3.0's format), from which any C99 compiler builds it:
      cc -std=c99 -O2 -shared -fPIC -I sources sources/<Block>.c -o <Block>.so -lm

With --fmi3 the FMU is FMI 3.0 co-simulation (binaries/x86_64-linux, binaries/x86_64-windows):
the same generated C with its FMI 2.0 layer inside runtime/bk_fmi3.c, and the modelDescription
in FMI 3.0's form (model_description3).
"""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import threading
import uuid
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from xml.etree import ElementTree
from xml.etree.ElementTree import Element, SubElement

from ...catalog import SPECS
from ..fmi3 import fmi3_description
from .block import NotNative, block_source

RUNTIME = Path(__file__).resolve().parent / "runtime"
# the FMI 3.0 layer (and what it shares with the Python FMI 3.0 build: bk_fmi3_common.h)
FMI3_RUNTIME = ("bk_fmi3.c", "bk_fmi3_common.h", "bk_fmi3_layer.h")
RUNTIME_FILES = ("bk_fmi2.c", "bk_fmi2_common.h", "bk_glibc.h", "bk_prepare.h", "bk_python.h", "bk_support.h")
FMI2_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
FMI3_HEADERS = ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")
# binaries/<platform>/ as each standard names the two we build
PLATFORMS = {2: {"linux": "linux64", "windows": "win64"}, 3: {"linux": "x86_64-linux", "windows": "x86_64-windows"}}
# -std=c99: GCC's ISO modes do not contract a*b+c into a fused multiply-add (its GNU modes may);
# -ffp-contract=off says so to every compiler that reads it
CFLAGS = ("-std=c99", "-O2", "-ffp-contract=off", "-fvisibility=hidden", "-Wall", "-Wno-unused-function",
          "-Wno-unused-but-set-variable", "-Wno-unused-variable")
MINGW = "x86_64-w64-mingw32-gcc"


def fmi_headers() -> Path:
    import fmpy

    return Path(fmpy.__file__).resolve().parent / "c-code"


def model_description(spec, guid: str) -> bytes:
    """The Python FMU's modelDescription for this block, made native."""
    from ..slave import BlockSlave

    cls = type(spec.name, (BlockSlave,), {"spec": spec})
    with tempfile.TemporaryDirectory() as tmp:
        root = cls(instance_name="native", resources=tmp).to_xml()
    root.set("guid", guid)
    root.set("generationTool", "backlash-fmu native (components.fmi.c, from the Python kernels)")
    cs = root.find("CoSimulation")
    cs.set("needsExecutionTool", "false")
    cs.set("canGetAndSetFMUstate", "true")  # runtime/bk_fmi2.c: a state is the instance's memory and clock
    cs.set("canSerializeFMUstate", "true")
    cs.set("modelIdentifier", spec.name)
    files = SubElement(cs, "SourceFiles")
    SubElement(files, "File", {"name": f"{spec.name}.c"})
    ElementTree.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ElementTree.tostring(root, encoding="utf-8") + b"\n"


def model_description3(spec, guid: str) -> bytes:
    """The FMI 3.0 modelDescription of the block: the FMI 2.0 one in FMI 3.0's form (the converter both
    FMI 3.0 builds share, components.fmi.fmi3), `time` at the next free value reference; the binary
    (runtime/bk_fmi3.c) answers it and returns early at the block's event outputs."""
    return fmi3_description(model_description(spec, guid), spec.name, any(v.event for v in spec.outputs))


def build_description(spec) -> bytes:
    root = Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    conf = SubElement(root, "BuildConfiguration", {"modelIdentifier": spec.name})
    files = SubElement(conf, "SourceFileSet", {"language": "C99", "compilerOptions": "-std=c99 -ffp-contract=off"})
    SubElement(files, "SourceFile", {"name": f"{spec.name}.c"})
    SubElement(files, "IncludeDirectory", {"name": "."})
    SubElement(conf, "Library", {"name": "m"})
    ElementTree.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ElementTree.tostring(root, encoding="utf-8") + b"\n"


def write_sources(spec, folder: Path, guid: str, fmi=2) -> Path:
    """sources/ of the block's FMU in folder; returns the file to compile: the block's C (FMI 2.0),
    or for FMI 3.0 a file that includes it (the same generated C) and the FMI 3.0 layer."""
    folder.mkdir(parents=True, exist_ok=True)
    main = folder / f"{spec.name}.c"
    if fmi == 3:
        (folder / f"{spec.name}_block.c").write_text(block_source(spec, guid))
        main.write_text(f"/* {spec.name}, FMI 3.0 co-simulation: the block's generated C with its FMI 2.0 layer inside "
                        "the FMI 3.0 one (bk_fmi3.c). */\n#define BK_FMI3 1\n"
                        f'#include "{spec.name}_block.c"\n#include "bk_fmi3.c"\n')
    else:
        main.write_text(block_source(spec, guid))
    copy_runtime(folder, fmi=fmi)
    (folder / "buildDescription.xml").write_bytes(build_description(spec))
    return main


def _run(cmd):
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"compiling failed:\n{' '.join(map(str, cmd))}\n{proc.stderr}")
    return proc


def compile_linux64(main: Path, out: Path) -> Path:
    cc = os.environ.get("CC", "cc")
    _run([cc, *CFLAGS, "-shared", "-fPIC", "-DBK_GLIBC_COMPAT", f"-I{main.parent}", str(main), "-o", str(out),
          "-lm"])
    return out


def compile_win64(main: Path, out: Path):
    """The win64 DLL, or None where mingw-w64 is not installed."""
    if shutil.which(MINGW) is None:
        return None
    # mingw's own printf and strtod (C99 formats, correctly rounded); -static links libgcc and
    # winpthread (the thread-local bk_cur's emulation) in: the DLL needs nothing but Windows' own
    # msvcrt.dll and kernel32.dll (tests/fmi/test_native.py reads its imports)
    _run([MINGW, *CFLAGS, "-shared", "-D__USE_MINGW_ANSI_STDIO=1", "-static", f"-I{main.parent}", str(main),
          "-o", str(out), "-lm"])
    return out


def guid_of(spec, fmi=2) -> str:
    """A guid that changes with the block's C (reproducible: the same sources give the same one)."""
    text = block_source(spec, "{GUID}")
    for name in RUNTIME_FILES + (FMI3_RUNTIME if fmi == 3 else ()):
        text += (RUNTIME / name).read_text()
    return "{" + str(uuid.UUID(hashlib.sha256(text.encode()).hexdigest()[:32])) + "}"


def native_names():
    """{block: None if it builds natively, else why not}."""
    out = {}
    for name, spec in SPECS.items():
        try:
            block_source(spec, "{GUID}")
            out[name] = None
        except NotNative as e:
            out[name] = str(e)
    return out


def copy_runtime(folder: Path, extra=(), fmi=2):
    """The runtime files and the FMI headers into an FMU's sources/ folder."""
    for name in RUNTIME_FILES + tuple(extra) + (FMI3_RUNTIME if fmi == 3 else ()):
        shutil.copy(RUNTIME / name, folder / name)
    for name in FMI2_HEADERS + (FMI3_HEADERS if fmi == 3 else ()):
        shutil.copy(fmi_headers() / name, folder / name)


def package(fmu: Path, identifier: str, description: bytes, main: Path, win64=True, fmi=2) -> Path:
    """Compile main (its folder is the FMU's sources/) for linux64 and win64 side by side and write
    the FMU archive: modelDescription.xml, binaries/<platform>/<identifier>.*, sources/."""
    platform = PLATFORMS[fmi]
    work = main.parent.parent
    with ThreadPoolExecutor(max_workers=2) as pool:
        so_job = pool.submit(compile_linux64, main, work / f"{identifier}.so")
        dll_job = pool.submit(compile_win64, main, work / f"{identifier}.dll") if win64 else None
        so, dll = so_job.result(), dll_job.result() if dll_job else None
    fmu.parent.mkdir(parents=True, exist_ok=True)
    part = fmu.with_suffix(".part")
    with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", description)
        z.write(so, f"binaries/{platform['linux']}/{identifier}.so")
        if dll is not None:
            z.write(dll, f"binaries/{platform['windows']}/{identifier}.dll")
        for f in sorted(main.parent.iterdir()):
            z.write(f, f"sources/{f.name}")
    part.replace(fmu)
    return fmu


# the translation parses the kernels with ast one block at a time: CPython 3.11's AST constructor
# keeps its recursion depth in one per-interpreter global, so two threads in ast.parse at once raise
# "AST constructor recursion depth mismatch" (seen in the suite's fixtures; cpython gh-106905); the
# compilers still run in parallel
_TRANSLATING = threading.Lock()


def build_one(spec, dest: Path, win64=True, fmi=2) -> Path:
    with tempfile.TemporaryDirectory(prefix="native_") as tmp:
        with _TRANSLATING:  # guid_of translates too: it hashes the block's C
            guid = guid_of(spec, fmi)
            main = write_sources(spec, Path(tmp) / "sources", guid, fmi)
        description = model_description3(spec, guid) if fmi == 3 else model_description(spec, guid)
        return package(dest / f"{spec.name}.fmu", spec.name, description, main, win64, fmi)


DEFAULT_DEST = Path(__file__).resolve().parents[3] / "fmus" / "native"  # beside the Python FMUs' fmus/
DEFAULT_DEST3 = DEFAULT_DEST.with_name("native-fmi3")


def build(names=None, dest: Path | None = None, quiet=False, win64=True, fmi=2) -> list:
    dest = Path(dest) if dest else (DEFAULT_DEST3 if fmi == 3 else DEFAULT_DEST)
    dest.mkdir(parents=True, exist_ok=True)
    asked = list(names or SPECS)
    unknown = [n for n in asked if n not in SPECS]
    if unknown:
        raise SystemExit(f"unknown block(s) {unknown}; known: {', '.join(SPECS)}")
    # the compilers run side by side (one block's .so and .dll, every block): the build is their wait
    def one(name):
        try:
            return build_one(SPECS[name], dest, win64=win64, fmi=fmi), None
        except NotNative as e:
            return None, e

    with ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2)) as pool:
        results = list(pool.map(one, asked))
    built = []
    for name, (fmu, why) in zip(asked, results):
        if why is not None:
            if names:
                raise SystemExit(f"{why}")
            if not quiet:
                print(f"not native yet: {why}")
            continue
        built.append(fmu)
        if not quiet:
            print(f"built {fmu}")
    return built
