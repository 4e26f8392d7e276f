"""The run folder of one `run` command: unique even for two commands started in the same second,
never an existing folder's results overwritten without --force, and a name taken from the
system that cannot leave runs/ (a system named '../../x' or '/etc' gets runs/x-<time>)."""
from __future__ import annotations

import datetime as _dt
import os
import re
from pathlib import Path

from components.errors import BadInput

# what a run writes; --force removes exactly these from a folder it reuses, nothing else
RESULT_FILES = ("system.toml", "results.csv", "results.npy", "results.every_step_ms.npy", "results.parquet",
                "metrics.json", "error.txt")


class FolderError(BadInput):
    """A run folder that cannot be made or would overwrite results (bad input: exit 2)."""


def safe_name(name) -> str:
    """The system's name as one path component: letters, digits, '.', '_', '-' only, no leading
    dot (so no '..'), at most 80 characters."""
    text = re.sub(r"[^A-Za-z0-9._-]+", "_", str(name)).strip("._-")
    return text[:80] or "system"


def new_folder(base: Path, name) -> Path:
    """base/<name>-<YYYYmmdd-HHMMSS>[-k]: mkdir without exist_ok is atomic, so of two processes
    that pick the same name one gets it and the other takes the next suffix."""
    base = Path(base)
    try:
        base.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise FolderError(f"cannot create the runs folder {str(base)!r}: {e.strerror or e}") from None
    stem = f"{safe_name(name)}-{_dt.datetime.now().strftime('%Y%m%d-%H%M%S')}"
    for k in range(1, 10_000):
        out = base / (stem if k == 1 else f"{stem}-{k}")
        if out.resolve().parent != base.resolve():  # cannot happen with safe_name; kept as the guarantee
            raise FolderError(f"run folder {str(out)!r} would be outside {str(base)!r}")
        try:
            out.mkdir()
            return out
        except FileExistsError:
            continue
        except OSError as e:
            raise FolderError(f"cannot create the run folder {str(out)!r}: {e.strerror or e}") from None
    raise FolderError(f"no free run folder name {stem}-k in {str(base)!r}")


def given_folder(out: Path, force=False) -> Path:
    """--out: created if missing; an existing folder with anything in it only with --force, which
    removes the previous run's result files and plots (and nothing else) so none is mistaken for
    this run's."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise FolderError(f"--out {str(out)!r} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()):
        if not force:
            raise FolderError(f"--out {str(out)!r} exists and is not empty; pass --force to overwrite "
                              f"its results, or choose another folder")
        for f in [out / n for n in RESULT_FILES] + list(out.glob("*.png")):
            if f.is_file():
                f.unlink()
    return writable(out, "--out", "the run folder")


def writable(out: Path, flag="--out", what="the folder") -> Path:
    """out made if missing and written to once (permissions alone do not tell: root, read-only
    mounts, /proc), so that a command finds a folder it cannot write before it computes anything."""
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise FolderError(f"{flag} {str(out)!r}: cannot write {what}: {e.strerror or e}") from None
    return out
