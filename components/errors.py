"""The library's one error tree.  Every exception the project raises on purpose is one of two kinds,
and a command, a study or an FMU wrapper decides what to do by the kind alone:

    LibraryError
    +-- BadInput    input refused before anything ran: a parameter out of range, a system, study,
    |               SSP or unit that does not hold, a run folder (a command exits 2; a study
    |               records the point "failed" with the message; an FMU returns fmi2Error)
    +-- RunError    a run that started and stopped: an FMU call refused, a non-finite value, a
                    kernel that raised (a command exits 1, keeping the rows it recorded)

Each also is the built-in exception it used to be (BadInput a ValueError, RunError a
RuntimeError), so that code which catches those still does.  An interruption is not an error: the
engines raise systems.engines.protocol.RunInterrupted, a KeyboardInterrupt (exit 130).

`code` is the exit code of a command that ends with one; `lines()` is what the user reads, one
line per problem.
"""
from __future__ import annotations


class LibraryError(Exception):
    code = 1

    def lines(self) -> list:
        return str(self).strip().splitlines() or [type(self).__name__]


class BadInput(LibraryError, ValueError):
    """Input refused before anything ran; each line of the message is one problem."""

    code = 2


class RunError(LibraryError, RuntimeError):
    """A run that started and could not go on."""

    code = 1
