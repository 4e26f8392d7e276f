"""Run the test suite under the newest versions pyproject.toml allows, not the lock's.

    python scripts/newest.py                       # this Python (the lock's 3.11)
    python scripts/newest.py --python python3.13   # another interpreter: its newest wheels differ
    python scripts/newest.py --keep DIR            # keep the venv (default: a temporary folder)

The lock (requirements.txt) is what CI and the README install; pyproject.toml keeps ranges,
since the package is a library that others install beside their own pins.  This script is the
check that the ranges are true: a fresh venv, `pip install .[test]` with no lock and no cache
(pip takes the newest allowed release of everything), the FMUs built there, and the suite run
in parallel as the README runs it.  It prints the versions that differ from the lock, then the
suite's result; its exit code is the suite's.  Where it fails, fix the code, or narrow the range
in pyproject.toml with the reason beside it.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LOCK = REPO / "requirements.txt"


def locked() -> dict:
    return {m.group(1).lower(): m.group(2) for m in re.finditer(r"^([A-Za-z0-9_.\-]+)==([^ \\\n]+)", LOCK.read_text(), re.M)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--python", default=sys.executable, help="the interpreter of the venv (default: this one)")
    ap.add_argument("--keep", type=Path, help="make the venv here and keep it")
    ap.add_argument("pytest_args", nargs="*", help="passed to pytest after -q -n auto")
    args = ap.parse_args(argv)
    root = args.keep or Path(tempfile.mkdtemp(prefix="newest-"))
    venv, cache = root / "venv", root / "cache"
    env = {**os.environ, "PIP_NO_CACHE_DIR": "1", "XDG_CACHE_HOME": str(cache)}
    py = venv / "bin" / "python"
    try:
        t0 = time.time()
        subprocess.run([args.python, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--upgrade", "pip"], check=True, env=env)
        # a copy of the checkout, so that the editable install and the FMU build are the venv's own
        src = root / "src"
        shutil.copytree(REPO, src, ignore=shutil.ignore_patterns(".venv", "fmus", "runs", "build", "*.egg-info",
                                                                  "__pycache__", ".pytest_cache"))
        subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--upgrade-strategy", "eager", "-e", ".[test]"],
                       check=True, cwd=src, env=env)
        installed = json.loads(subprocess.run([str(py), "-m", "pip", "list", "--format", "json"], check=True,
                                              capture_output=True, text=True, env=env).stdout)
        lock = locked()
        version = subprocess.run([str(py), "-c", "import sys; print(sys.version.split()[0])"], capture_output=True,
                                 text=True).stdout.strip()
        print(f"newest: Python {version}, installed in {time.time() - t0:.0f} s")
        for p in sorted(installed, key=lambda p: p["name"].lower()):
            name = p["name"].lower().replace("_", "-")
            was = lock.get(name)
            if was != p["version"] and name not in ("pip", "backlash-fmu"):
                print(f"  {p['name']:24s} {p['version']:12s} (lock: {was or 'not in the lock'})")
        subprocess.run([str(py), "-m", "components.fmi.build"], check=True, cwd=src, env=env, stdout=subprocess.DEVNULL)
        t1 = time.time()
        rc = subprocess.run([str(py), "-m", "pytest", "-q", "-n", "auto", "-p", "no:cacheprovider", *args.pytest_args],
                            cwd=src, env=env).returncode
        print(f"newest: the suite exited {rc} after {time.time() - t1:.0f} s (Python {version})")
        return rc
    finally:
        if args.keep is None:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
