"""The FMU binary's Python loader is a resource of the FMU (resources/pyfmu_loader.py, from
components/fmi/native/pyfmu_loader.py), not a C string: the FMU carries the very file, and an FMU
without it is refused at fmi2Instantiate with a message naming the file, in a fresh process (the
binary compiles the loader once per process)."""
from __future__ import annotations

import subprocess
import sys
import zipfile

from components.fmi import build

SCRIPT = """
import sys
from systems.engines.fmu import Fmu, FmuError
try:
    Fmu(sys.argv[1], "J")
except Exception as e:
    print(type(e).__name__, e)
"""


def test_the_fmu_carries_the_loader_file(fmu_dir):
    with zipfile.ZipFile(fmu_dir / "Inertia.fmu") as z:
        assert z.read("resources/pyfmu_loader.py") == (build.NATIVE / "pyfmu_loader.py").read_bytes()


def test_an_fmu_without_its_loader_is_refused_with_a_message(fmu_dir, tmp_path):
    broken = tmp_path / "Inertia.fmu"
    with zipfile.ZipFile(fmu_dir / "Inertia.fmu") as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            if item.filename != "resources/pyfmu_loader.py":
                dst.writestr(item, src.read(item))
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(broken)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr  # refused, not crashed
    assert "pyfmu_loader.py is missing" in proc.stdout + proc.stderr, proc.stdout + proc.stderr
