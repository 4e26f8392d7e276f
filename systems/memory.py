"""Memory a long run has freed handed back to the system, so that the run's peak (its RSS, what a
user's machine sees) is what it holds, not what it once held.

glibc's malloc keeps the pages of freed heap mapped until malloc_trim is called: after a 600 s
run's Parquet was written, 21 MB that no object held any more still counted in the process's
RSS, and the plots drawn after it peaked that much higher."""
from __future__ import annotations

import ctypes
import ctypes.util


def _malloc_trim():
    try:
        return ctypes.CDLL(ctypes.util.find_library("c") or None).malloc_trim
    except (OSError, AttributeError):  # another C library (musl, macOS, Windows): nothing to trim
        return None


_TRIM = _malloc_trim()


def trim() -> None:
    """The C heap's free pages back to the system (glibc; elsewhere nothing).  Costs about a
    millisecond: call it after a phase that freed much, not in a loop."""
    if _TRIM is not None:
        _TRIM(0)
