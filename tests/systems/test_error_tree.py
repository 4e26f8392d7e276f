"""One error tree (components.errors): every exception class the library defines is bad input
(exit 2), a failed run (exit 1) or an interruption (exit 130), and the commands map by that kind."""
from __future__ import annotations

import importlib
import inspect
import pkgutil
import subprocess
import sys

import pytest

import components
import systems
from components.errors import BadInput, LibraryError, RunError

SKIP = {"systems.__main__", "components.fmi.build"}  # entry points that do work when imported


def _modules():
    for pkg in (components, systems):
        for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
            if info.name not in SKIP and not info.name.endswith("__main__"):
                yield info.name


def _exception_classes():
    for name in _modules():
        module = importlib.import_module(name)
        for _, obj in inspect.getmembers(module, inspect.isclass):
            if issubclass(obj, BaseException) and obj.__module__ == name:
                yield obj


def test_every_library_exception_is_under_one_base():
    found = list(_exception_classes())
    assert len(found) >= 15  # the classes this test exists for (ParameterError, StepFailed, ...)
    stray = [f"{c.__module__}.{c.__name__}" for c in found
             if c is not LibraryError
             and not (issubclass(c, (BadInput, RunError)) or issubclass(c, KeyboardInterrupt))]
    assert not stray, f"exception classes outside components.errors' tree: {stray}"
    both = [c.__name__ for c in found if issubclass(c, BadInput) and issubclass(c, RunError)]
    assert not both


def test_kinds_keep_the_builtin_they_were():
    # code that catches ValueError for a bad parameter, or RuntimeError for a failed run, still does
    from components.ports import ParameterError
    from systems.engines.master import StepFailed

    assert issubclass(ParameterError, ValueError) and issubclass(StepFailed, RuntimeError)
    assert BadInput.code == 2 and RunError.code == 1 and issubclass(BadInput, LibraryError)


@pytest.mark.parametrize("argv, code, words", [
    (["--set", "mesh.ra_a=1e-6", "--stop", "0.001"], 2, "ra_a"),          # ParameterError: bad input
    (["--system", "/nonexistent/system.toml"], 2, "nonexistent"),          # SystemError_ or a missing file
])
def test_command_exit_code_follows_the_kind(argv, code, words, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "systems", "driveline", *argv, "--out", str(tmp_path / "r"),
                           "--no-plots", "--no-progress"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == code, proc.stderr
    assert words in proc.stderr and "Traceback" not in proc.stderr
