"""The per-step physics of every block is a set of kernel functions.

A kernel function is a plain module-level function of numbers and tuples of numbers: the
block's prepared parameters P, its memory S, the time, the step and the inputs u.  It builds no
objects, looks nothing up by name and calls only other kernel functions and `math`, so that

* the FMU wrapper runs it as it is, with the standard library only;
* the monolithic reference calls the very same functions;
* numba's nopython mode compiles it unchanged (components.jit), for the compiled engine.

A block module provides, beside its BlockSpec:

    prepare(params: dict) -> P        once, in Python: derived constants, grouped by the part that uses them
    initial(P) -> S                   the memory at the start (a tuple of floats; () for none)
    start(P, S, t, u) -> S            once, with the first inputs (e.g. the clutch's first angle)
    evaluate(P, S, t, u) -> (y, z)    outputs y in the spec's order, and z what update needs
    update(P, S, t, h, u, y, z) -> S  commit the memory at the end of a step from t with step h
    has_memory(P) -> bool             whether S holds memory besides the motion states an integrator owns
                                      (the monolithic path commits it per accepted step)

and, where its right-hand side has state-dependent switches, for the event-located reference:

    SWITCHES = ((name, direction), ...)   one entry per switching surface; direction +1: only
                                      upward sign changes are events, -1 only downward, 0 both
    switches(P, S, t, u) -> tuple     the switching functions' values, in SWITCHES' order: each
                                      continuous in (t, u) for fixed memory S, changing sign where the
                                      outputs of evaluate jump or kink (contact onset, a stiffness
                                      step, a slider sticking); computed with the block's own kernels

The monolithic reference locates each sign change on its dense output, commits the memory there
(update) and restarts the solver (docs/engines.md).  A block without SWITCHES is smooth.

`@kernel` only records a function, so that components.jit can find every function a kernel may
call; it does not change it.
"""
from __future__ import annotations

KERNELS: dict = {}


def kernel(f):
    KERNELS[f"{f.__module__}.{f.__qualname__}"] = f
    return f


# -- what a block without memory uses -------------------------------------------------------------
def no_memory(P):
    return ()


def never(P):
    return False


@kernel
def keep_start(P, S, t, u):
    return S


@kernel
def keep_update(P, S, t, h, u, y, z):
    return S
