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

A block declares these in one `Kernel` record (the only way to declare a block's physics; the
catalog checks every block's record when it loads: `check`).  `@kernel` only records a
function, so that components.jit can find every function a kernel may call; it does not change it.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Callable, Optional

KERNELS: dict = {}
INLINED: set = set()  # ids of the kernels numba inlines into their callers (components.jit)


def kernel(f):
    KERNELS[f"{f.__module__}.{f.__qualname__}"] = f
    return f


def inlined(f):
    """A kernel (under @kernel) that numba compiles into each caller instead of calling it: a
    small helper handed a tuple of arrays (the table lookups), where a call costs more than its
    arithmetic: the speed source's evaluate with a table, 23 ns a call with its lookups inlined,
    39 ns with them called (with numba's reference counting off, components.jit.INNER).  The
    interpreted function is unchanged.  Each inlined copy is compiled again in every caller: a
    kernel that inlines a helper three times compiles three copies, for every block and loop that
    calls it (a lookup that did so took the speed source's first compile from 4 to 23 s; the
    whole speed source inlined into its loops took a cold power-split compile to 437 s).
    Measure a cold compile (an empty XDG_CACHE_HOME) before inlining more."""
    INLINED.add(id(f))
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


@dataclass(frozen=True)
class Kernel:
    """A block's physics: the functions above (those left out: no memory, nothing at the start,
    nothing to commit), and its switching surfaces.  Optional, beside them:

    explain(P, S, t, u) -> str        why the kernel refuses an input (a wedged mesh), for messages
    with_states(P, S, q, v) -> S      a block with state axes (BlockSpec.states) whose other outputs
                                      depend on its positions q and speeds v: its memory with them
                                      put in, so that an integrator that owns (q, v) evaluates the
                                      block at its own state (without it: they depend on the inputs only)
    """

    prepare: Callable
    evaluate: Callable
    initial: Callable = no_memory
    start: Callable = keep_start
    update: Callable = keep_update
    has_memory: Callable = never
    SWITCHES: tuple = ()
    switches: Optional[Callable] = None
    explain: Optional[Callable] = None
    with_states: Optional[Callable] = None
    # the names of evaluate's outputs y, in the order it returns them (the catalog checks them against
    # the BlockSpec's outputs), and of the memory S's slots, in initial()'s order
    outputs: tuple = ()
    memory: tuple = ()
    # paths into P (index tuples) of the tuples of floats whose length is the data's: a measured
    # table's points, a list of engine orders.  A compiled loop takes each as an array, so that
    # the loop's types, and its compile, do not depend on how long the data is.
    arrays: tuple = ()


ARITY = {"prepare": 1, "initial": 1, "has_memory": 1, "start": 4, "evaluate": 4, "update": 7, "switches": 4,
         "explain": 4,
         "with_states": 4}
STEP = ("start", "evaluate", "update", "switches")  # called inside the loops: numba compiles them


def check(block: str, k) -> list:
    """What is wrong with block's kernel record (an empty list: nothing)."""
    if not isinstance(k, Kernel):
        return [f"{block}: kernel is a {type(k).__name__}, not a components.kernel.Kernel"]
    problems = []
    for name, n in ARITY.items():
        f = getattr(k, name)
        if f is None:
            continue
        if not callable(f):
            problems.append(f"{block}: kernel.{name} is not a function")
            continue
        try:
            params = inspect.signature(f).parameters.values()
        except (TypeError, ValueError):
            continue
        positional = [q for q in params if q.kind in (q.POSITIONAL_ONLY, q.POSITIONAL_OR_KEYWORD)]
        if len(positional) != n:
            problems.append(f"{block}: kernel.{name} takes {len(positional)} arguments, the protocol {n}")
        if name in STEP and f"{f.__module__}.{f.__qualname__}" not in KERNELS:
            problems.append(f"{block}: kernel.{name} ({f.__qualname__}) is not marked @kernel, so numba "
                            f"cannot compile it")
    if bool(k.SWITCHES) != (k.switches is not None):
        problems.append(f"{block}: SWITCHES and switches() come together")
    for entry in k.SWITCHES:
        if not (isinstance(entry, tuple) and len(entry) == 2 and isinstance(entry[0], str) and entry[1] in (-1, 0, 1)):
            problems.append(f"{block}: SWITCHES entry {entry!r} is not (name, direction in -1, 0, +1)")
    return problems
