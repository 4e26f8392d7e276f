"""How a command ends: one line naming the problem and an exit code, a traceback only with --debug.

    exit 2    bad input (a system file, a --set, an option, a run folder): found before anything ran
    exit 1    a run that failed (an FMU error, a non-finite value, an initialization failure)
    exit 130  interrupted (SIGINT, SIGTERM or SIGHUP): the run stopped at its current step, kept its rows

SIGTERM and SIGHUP (the terminal closed, an ssh session dropped) are taken like Ctrl-C for the
whole command; the engines defer both to a clean point of
their loop (systems.engines.protocol.deferred_interrupts).  Once a command is being interrupted,
further signals are ignored, so the cleanup (freeing FMUs, removing their unpacked folders,
writing error.txt and the metrics) is never cut short.  Every temporary folder of the command
(the FMUs fmpy unpacks, libcosim's) is made inside one folder of its own, removed at the end
whatever happened; one left by a command killed with SIGKILL is removed by the next command
(its name carries the pid that made it).
"""
from __future__ import annotations

import contextlib
import os
import shutil
import signal
import sys
import tempfile
import threading
import traceback
from pathlib import Path

from components.errors import BadInput, RunError

from systems.engines.protocol import INTERRUPTS, on_interrupts

__all__ = ["BadInput", "RunError", "run", "first_line", "shield", "signals", "temp_root"]

EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED = 2, 1, 130


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _note(signum, frame):
    print(f"({signal.Signals(signum).name} again: still cleaning up)", file=sys.stderr)


def shield():
    """From now on the INTERRUPTS no longer interrupt: the cleanup runs to its end."""
    if threading.current_thread() is threading.main_thread():
        for s in INTERRUPTS:
            signal.signal(s, _note)


@contextlib.contextmanager
def signals():
    """SIGTERM and SIGHUP raise KeyboardInterrupt like SIGINT (the previous handlers come back after)."""
    with on_interrupts(_raise_interrupt):
        yield


def _alive(pid) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


def sweep_stale(prefix="backlash-run-", base=None):
    """Remove the temp folders that commands killed by SIGKILL (or a power cut) left behind: their
    names carry the pid that made them, and a folder whose process is gone is nobody's.  A pid
    taken again by a live process keeps its folder (on the safe side)."""
    base = Path(base or tempfile.gettempdir())
    with contextlib.suppress(OSError):
        for d in base.glob(f"{prefix}*"):
            pid = d.name[len(prefix):].split("-", 1)[0]
            if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)) and d.is_dir() \
                    and not d.is_symlink():
                shutil.rmtree(d, ignore_errors=True)


@contextlib.contextmanager
def temp_root(prefix="backlash-run-"):
    """Every temporary folder made in the block (tempfile, and TMPDIR for child processes) goes
    into one folder, removed at the end; the ones of killed commands before are removed first."""
    sweep_stale(prefix)
    root = tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-")
    old_dir, old_env = tempfile.tempdir, os.environ.get("TMPDIR")
    tempfile.tempdir, os.environ["TMPDIR"] = root, root
    try:
        yield root
    finally:
        tempfile.tempdir = old_dir
        if old_env is None:
            os.environ.pop("TMPDIR", None)
        else:
            os.environ["TMPDIR"] = old_env
        shutil.rmtree(root, ignore_errors=True)


def first_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0]}" if text else type(e).__name__


def run(command, debug=False) -> int:
    """command() -> exit code, by the kind of what ended it (components.errors): BadInput exit 2,
    one 'error:' line per problem; RunError and any other failure exit 1, one line."""
    try:
        with signals(), temp_root():
            try:
                return command()
            except KeyboardInterrupt:
                shield()
                raise
    except BadInput as e:
        if debug:
            traceback.print_exc()
        for line in e.lines():
            print(f"error: {line}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        if debug:
            traceback.print_exc()
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except RunError as e:  # the run names what failed, where and when
        if debug:
            traceback.print_exc()
        for line in e.lines():
            print(f"error: {line}", file=sys.stderr)
        return EXIT_FAILED
    except Exception as e:  # noqa: BLE001 - the one place every other failure becomes one line
        if debug:
            traceback.print_exc()
        print(f"error: {first_line(e)} (--debug shows the traceback)", file=sys.stderr)
        return EXIT_FAILED
