"""How a run's numbers were made, for metrics.json: engine, step, sampling, the window the
metrics use, and the software that ran (package version, git revision, interpreter, numba)."""
from __future__ import annotations

import platform
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def package_version(name="backlash-fmu") -> str | None:
    """The installed version of a distribution, read from its metadata (not by importing it:
    numba's import is a fifth of a run's start-up); "unknown" for this project run from a
    checkout that is not installed, None for another package that is not installed."""
    try:
        from importlib.metadata import version

        return version(name)
    except Exception:
        return "unknown" if name == "backlash-fmu" else None


def git_revision() -> str | None:
    """HEAD of the checkout this code runs from, with '+dirty' if files differ from it; None
    outside a git checkout."""
    try:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10)
        if rev.returncode != 0:
            return None
        # --no-optional-locks: status would otherwise refresh the index under .git/index.lock, and a
        # git command run meanwhile in the same checkout would fail on the lock
        dirty = subprocess.run(["git", "--no-optional-locks", "-C", str(REPO), "status", "--porcelain",
                                "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return rev.stdout.strip() + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return None


def provenance(results, system, window) -> dict:
    """window: (t_start, t_end) of the samples the metrics use."""
    numba_version = package_version("numba")
    interval = system.output_interval or system.step
    return {
        "engine": results.meta.get("engine"),
        "step_s": system.step,
        "stop_s": system.stop,
        "sampling_s": {name: interval for name in results.names},
        # signals whose mean square the compiled engine also took over every step (RI_every_step)
        "every_step_sampling_s": {name: system.step for name in results.meta.get("every_step_ms", {})},
        "metrics_window_s": [float(window[0]), float(window[1])],
        "samples_in_window": int(window[2]) if len(window) > 2 else None,
        "software": {"backlash-fmu": package_version(), "git": git_revision(), "python": platform.python_version(),
                     "numba": numba_version},
    }
