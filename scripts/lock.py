"""Rewrite requirements.txt, the exact environment that CI and the README's set-up install.

    pip install uv && python scripts/lock.py        # then: the set-up command, the suite, and
                                                    # python scripts/newest.py if ranges changed

The lock resolves pyproject.toml's ranges (with the test extra, and the build back-end of
requirements-build.in) to the newest versions they allow, for CPython 3.11 on x86-64 Linux with
glibc 2.28 or newer: the machines CI runs on.  Every file is pinned by its SHA-256, so pip
installs it with --require-hashes and a fresh machine gets exactly what CI tested.

uv rather than pip-tools' pip-compile: it resolves for a stated interpreter and platform
instead of the one running it, writes the hashes of every wheel of a pinned version, takes a
second, and its output is an ordinary requirements file, so installing needs only pip.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
LOCK = REPO / "requirements.txt"
PYTHON, PLATFORM = "3.11", "x86_64-manylinux_2_28"


def uv() -> list:
    exe = shutil.which("uv")
    if exe:
        return [exe]
    try:
        import uv as module  # the PyPI package carries the binary
    except ImportError:
        sys.exit("error: uv is not installed: pip install uv")
    return [module.find_uv_bin()]


def main() -> int:
    cmd = uv() + ["pip", "compile", "pyproject.toml", "requirements-build.in", "--extra", "test",
                  "--generate-hashes", "--python-version", PYTHON, "--python-platform", PLATFORM,
                  "--custom-compile-command", "python scripts/lock.py", "--upgrade", "-o", str(LOCK.relative_to(REPO))]
    return subprocess.run(cmd, cwd=REPO).returncode


if __name__ == "__main__":
    sys.exit(main())
