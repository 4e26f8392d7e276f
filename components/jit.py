"""The kernels compiled by numba's nopython mode, unchanged (numba is needed only here).

    from components.jit import compiled, inner
    evaluate = compiled(SPECS["GearMesh"].kernel.evaluate)
    y, z = evaluate(P, S, t, u)            # the same numbers as the interpreted call
    ev = inner(SPECS["GearMesh"].kernel.evaluate)   # for compiled code only (the engine's loop)

Each components module that holds kernels gets a shadow module whose kernel functions are
numba dispatchers built from the same code objects, with globals in which every kernel and
every shadowed module is its compiled twin; a kernel's calls to other kernels (directly or as
module attributes such as st.stiffness) therefore resolve to compiled code.  The original
functions and modules are left as they are, so the FMU wrapper and the monolithic reference
are untouched.

The twins the compiled engine calls, inner(f), are built without numba's CPython and C
wrappers (no_cpython_wrapper, no_cfunc_wrapper): only other compiled code calls them, and numba's
wrapper, which unboxes a block's nested parameter tuple from Python objects, is a function of its
own to compile for every kernel (docs/engines.md, "First compile").  Called from Python such a
twin crashes the interpreter, so it is never handed out as `compiled`: compiled(f) is a twin
with the wrapper, its own dispatcher over the same inner twins, built when first asked for and
cached under its own name (numba's cache index is keyed on the code and the signature, not on
these options, so the two must not share a name).

cache=True keeps the machine code on disk between processes, in a folder named by a hash of
every components source file: numba keys its cache on the caller's own file only, so a kernel
that inlined a callee would otherwise keep the callee's old code after the callee changed.
"""
from __future__ import annotations

import hashlib
import os
import sys
import types
from pathlib import Path

from .kernel import INLINED, KERNELS

def numba_module():
    """numba, imported without its BLAS probe: numba.np.arraymath (imported by numba's first
    compile or cache load) imports scipy.linalg at import time (about 0.2 s of CPU, a sixth of a
    run's start-up) only to learn whether np.dot may be compiled.  The kernels are scalar code
    and call no BLAS; so scipy.linalg is hidden while numba imports (numba then compiles no
    np.dot, np.linalg: a typing error that names BLAS), and is importable again at once for
    whoever needs it (modes, the studies' statistics)."""
    if "numba" in sys.modules:
        return sys.modules["numba"]
    hidden = "scipy.linalg" not in sys.modules
    if hidden:
        sys.modules["scipy.linalg"] = None  # an ImportError for numba's probe, which it expects
    try:
        import numba
        import numba.np.arraymath  # noqa: F401 - the probe runs here, not at the first compile
    finally:
        if hidden and sys.modules.get("scipy.linalg", False) is None:
            del sys.modules["scipy.linalg"]
    return numba


_SHADOWS: dict = {}
_TWINS: dict = {}
_PY_TWINS: dict = {}
_CACHE = [True]
# the options of every function only compiled code calls (inner(), the loop's helpers).  numba's
# reference counting is off in them (_nrt=False): a block's parameters may hold arrays (its
# tables), and every call took and dropped a reference to each, atomically (a speed source's
# table lookup 43 ns with the counting, 17.5 ns without).  The rule that makes it safe: these
# functions allocate nothing and hand back no array or string (the kernels' contract,
# components.kernel: numbers and tuples of numbers), so no reference crosses out of them; the
# loop and compiled() keep the counting and hold every array across the calls.  A kernel that
# allocated would not compile; one that returned an array is refused by
# systems.engines.compiled.memory_type_error (returns_counted below).
INNER = dict(no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)


def returns_counted(numba_type) -> bool:
    """Whether a value of this numba type holds reference-counted memory (an array, a string,
    a list; in a tuple too): what a function compiled with INNER must never return."""
    from numba.core.registry import cpu_target

    context = cpu_target.target_context
    context.refresh()  # the data models of every type numba knows (strings' among them), loaded
    return context.data_model_manager[numba_type].contains_nrt_meminfo()


def source_hash() -> str:
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "backlash-fmu" / "numba" / source_hash()


def _build(cache):
    numba = numba_module()

    if cache:
        numba.config.CACHE_DIR = str(cache_dir())
    _CACHE[0] = cache

    originals = {id(f): f for f in KERNELS.values()}
    modules = {f.__module__ for f in KERNELS.values()}
    for name in modules:
        _SHADOWS[name] = types.ModuleType(name + "__jit")
    for name, shadow in _SHADOWS.items():
        ns = shadow.__dict__
        ns.update({k: v for k, v in vars(sys.modules[name]).items() if k not in ("__name__", "__spec__", "__loader__")})
        ns["__name__"] = name  # numba's cache is keyed on the module and the source file
    for name, shadow in _SHADOWS.items():
        ns = shadow.__dict__
        for key, value in list(ns.items()):
            if id(value) in originals:
                continue  # replaced below, once every twin exists
            if isinstance(value, types.ModuleType) and value.__name__ in _SHADOWS:
                ns[key] = _SHADOWS[value.__name__]
    for f in KERNELS.values():
        ns = _SHADOWS[f.__module__].__dict__
        copy = types.FunctionType(f.__code__, ns, f.__name__, f.__defaults__, f.__closure__)
        copy.__qualname__, copy.__module__ = f.__qualname__, f.__module__
        _TWINS[id(f)] = numba.njit(cache=cache, inline="always" if id(f) in INLINED else "never", **INNER)(copy)
    for shadow in _SHADOWS.values():
        ns = shadow.__dict__
        for key, value in list(ns.items()):
            if id(value) in _TWINS:
                ns[key] = _TWINS[id(value)]


def _twin(f, cache):
    if not _TWINS:
        _build(cache)
    if id(f) not in _TWINS:
        raise KeyError(f"{f.__module__}.{f.__qualname__} is not a kernel (components.kernel.kernel)")
    return _TWINS[id(f)]


def inner(f, cache=True):
    """The numba twin of kernel function f for other compiled code only (no Python wrapper: a
    call from Python crashes the interpreter); compiled on its first use."""
    return _twin(f, cache)


def compiled(f, cache=True):
    """The numba twin of kernel function f, callable from Python (compiled on its first call)."""
    _twin(f, cache)
    if id(f) not in _PY_TWINS:
        numba = numba_module()

        copy = types.FunctionType(f.__code__, _SHADOWS[f.__module__].__dict__, f.__name__, f.__defaults__,
                                  f.__closure__)
        copy.__qualname__, copy.__module__ = f.__qualname__ + "__py", f.__module__
        _PY_TWINS[id(f)] = numba.njit(cache=_CACHE[0])(copy)
    return _PY_TWINS[id(f)]
