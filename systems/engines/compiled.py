"""Engine `compiled`: the whole system as one numba-compiled step loop over the blocks' kernels.

    results = run_compiled(system, csv_path=None, progress=False)

The fast twin of the FMU co-simulation (systems.engines.cosim in Gauss-Seidel order): the same
kernel functions (components.kernel) in the same calling order, with the FMUs' own fixed-step
scheme, so the numbers are the same bit for bit.  What the FMU path does and this loop repeats:

* at t_n the connections are transferred stage by stage (systems.model.scheduling); a block is
  evaluated when one of its outputs is read after an input changed, at the time its FMU holds,
  t_{n-1} + h (0 at the start), and its first evaluation is preceded by start();
* every transferred value and every output of an evaluation must be finite;
* the bonds' delivered and received energies, then the record every output interval;
* doStep: each block's update() at t_n with the outputs at its final inputs, and the force
  elements' flange angles carried to the end of the step (phi += w h), as the FMU does.

The loop is generated as Python source from the system (one statement per connection), written
to a file named by its hash in the kernels' cache folder and compiled with numba's disk cache,
so a second process compiles nothing.  Between chunks the blocks' parameters, memory and inputs
live in one float array (Plan.W0; the layout below says why); inside a chunk the inputs are
values the loop carries, the record row and the bonds' energies are written by one small function
each over tuples, and the loop's body has no branch per block, so that numba's
compile time grows slowly with the blocks (docs/engines.md, "First compile").  Every function
but the chunk itself is compiled without numba's Python wrapper (components.jit.INNER).  It runs
in chunks: between two chunks Python writes the CSV rows, moves the progress bar and lets Ctrl-C
through, keeping every row recorded so far.
"""
from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import math
import sys
import time

import numpy as np

from components.catalog import SPECS
from components.errors import BadInput
from components.kernel import keep_start, keep_update

from systems.results import Results
from systems.model.scheduling import order
from systems.engines.observation import Observation
from systems.engines.master import StepFailed
from systems.engines.protocol import Clock, Sink, deferred_interrupts

ENGINE = "compiled"


class NotCompilable(BadInput):
    """A system the compiled engine cannot run (a block that is not one of ours)."""


def compilable(system) -> str | None:
    """None if every block is ours, else the reason in one line."""
    foreign = [n for n, b in system.blocks.items() if b.fmu is not None]
    if foreign:
        return (f"the compiled engine runs the library's own blocks only; {', '.join(foreign)} "
                f"{'is' if len(foreign) == 1 else 'are'} another tool's FMU")
    return None


# -- the layout: every block's numbers in one float array ------------------------------------------
# Between chunks each block's parameters P, memory S and inputs u are float64 leaves of one array W
# (block b's from base[b]: P | S | u).  Integer and Boolean leaves are exact in a float64
# (|i| < 2**53, checked), so a tuple rebuilt from W holds the same numbers in the same numba types
# as the one prepare() and initial() gave.  The blocks whose layout (type and tuple shapes) is shared
# with others are rebuilt by one small function per layout at the start of a chunk (unpack_*) and
# written back at its end (pack_*); a block alone in its layout comes in as the chunk's arguments.
# Why: as arguments numba unboxes every nested tuple of every block in the chunk's C wrapper and
# types and lowers each one apart, and that, beside LLVM's work on them, grew the compile time with
# the blocks (the power split's 24 blocks are 8 meshes, 9 inertias, 4 shafts of 5 types).  Inside
# the loop nothing changes: P is loop-invariant, S, y, z are values, so the run time is the same.
def _kind(value, what):
    if isinstance(value, bool):
        return "b"
    if isinstance(value, int):
        if abs(value) >= 2 ** 53:
            raise NotCompilable(f"{what}: the integer {value} is too large for the compiled engine's float64 store")
        return "i"
    if isinstance(value, float):
        return "f"
    raise NotCompilable(f"{what}: a {type(value).__name__} ({value!r}); the compiled engine stores numbers only")


def _shape(value, what, arrays=(), path=()):
    """The nested tuple structure of value with its leaves' kinds ('f', 'i', 'b'), and 'a' for the
    tuples of floats at the paths `arrays` (Kernel.arrays: data of a length of its own), which the
    loop takes as arrays: not in W, and not in the shape by their length."""
    if path in arrays:
        if not (isinstance(value, tuple) and np.asarray(value).dtype.kind in "fi"):
            raise NotCompilable(f"{what}: P{list(path)} is declared an array of numbers, got {type(value).__name__}")
        return "a"
    if isinstance(value, tuple):
        return tuple(_shape(v, what, arrays, path + (i,)) for i, v in enumerate(value))
    return _kind(value, what)


def _count(shape):
    if shape == "a":
        return 0
    return sum(_count(s) for s in shape) if isinstance(shape, tuple) else 1


def _has_arrays(shape):
    return shape == "a" or (isinstance(shape, tuple) and any(_has_arrays(s) for s in shape))


def _flat(value, shape):
    """The float leaves of value (of shape) that live in W: its arrays do not."""
    if shape == "a":
        return []
    if isinstance(shape, tuple):
        return [x for v, s in zip(value, shape) for x in _flat(v, s)]
    return [float(value)]


def _loop_value(value, shape):
    """value as the loop takes it: its array leaves as float64 arrays."""
    if shape == "a":
        return np.asarray(value, dtype=np.float64)
    if isinstance(shape, tuple):
        return tuple(_loop_value(v, s) for v, s in zip(value, shape))
    return value


def _unflat(shape, values, i=0):
    """(value, next index): the Python value of shape from the float leaves values[i:]."""
    if isinstance(shape, tuple):
        out = []
        for s in shape:
            v, i = _unflat(s, values, i)
            out.append(v)
        return tuple(out), i
    x = float(values[i])
    return (x if shape == "f" else int(x) if shape == "i" else x != 0.0), i + 1


def _tuple(items):
    return "(" + ", ".join(items) + ("," if len(items) == 1 else "") + ")"


def _rebuild(shape, at):
    """Source of the tuple of shape whose leaves are W[o + at], W[o + at + 1], ..."""
    pos = [at]

    def go(s):
        if isinstance(s, tuple):
            return _tuple([go(x) for x in s])
        k = pos[0]
        pos[0] += 1
        leaf = f"W[o + {k}]"
        return leaf if s == "f" else f"int({leaf})" if s == "i" else f"({leaf} != 0.0)"
    return go(shape)


def _stores(shape, value, at):
    """Statements that write the leaves of value (of shape) to W[o + at], ..."""
    out = []

    def go(s, expr):
        if isinstance(s, tuple):
            for j, x in enumerate(s):
                go(x, f"{expr}[{j}]")
            return
        k = at + len(out)
        out.append(f"W[o + {k}] = {expr}" if s != "b" else f"W[o + {k}] = 1.0 if {expr} else 0.0")
    go(shape, value)
    return out


class Layout:
    """Where one block's numbers sit in its part of W, and their shapes (one per type and shapes)."""

    def __init__(self, type_, kernel, P, S, n_u, real_outputs, flanges):
        self.type = type_
        self.P, self.S = P, S
        self.nP, self.nS, self.nu = _count(P), _count(S), n_u
        self.oS = self.nP
        self.ou = self.oS + self.nS
        self.size = self.ou + self.nu
        self.real_outputs, self.flanges = real_outputs, flanges
        self.key = (type_, P, S, n_u)
        self.has_arrays = _has_arrays(P)
        self.has_start = kernel.start is not keep_start
        self.has_update = kernel.update is not keep_update


# -- the plan: everything the generated code needs, as indices -------------------------------------
class Plan:
    def __init__(self, system):
        why = compilable(system)
        if why:
            raise NotCompilable(why)
        system.validate()
        self.system = system
        self.names = list(system.blocks)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.types = [system.blocks[n].type for n in self.names]
        self.specs = [SPECS[t] for t in self.types]
        self.kernels = [s.kernel for s in self.specs]
        self.P = [k.prepare(s.checked(system.blocks[n].params)) for n, s, k in zip(self.names, self.specs, self.kernels)]
        self.S0 = [k.initial(P) for k, P in zip(self.kernels, self.P)]
        self.inputs = [[v.name for v in s.inputs] for s in self.specs]
        self.outputs = [[v.name for v in s.outputs] for s in self.specs]
        self.u0 = [tuple(float(v.start) for v in s.inputs) for s in self.specs]
        deps = {}
        for n, s in zip(self.names, self.specs):
            every = {v.name for v in s.inputs}
            deps[n] = {v.name: (every if v.depends is None else set(v.depends)) for v in s.outputs}
        self.program = [(self.index[c.src], self.outputs[self.index[c.src]].index(c.output),
                         self.index[c.dst], self.inputs[self.index[c.dst]].index(c.input))
                        for stage in order(system.connections, deps) for c in stage]
        # the flange-angle carry of the FMU wrapper: (phi index, w index) per block
        self.flanges = [s.flanges for s in self.specs]
        self.real_outputs = [[j for j, v in enumerate(s.outputs) if v.type == "Real"] for s in self.specs]
        self._lay_out()
        # what the loop observes (systems.engines.observation), as statements of the generated loop:
        # the record row, the bonds' energies, the every-step mean squares, the finite check
        units = [SPECS[system.blocks[r.split('.', 1)[0]].type].var(r.split('.', 1)[1]).unit for r in system.record]
        self.observation = obs = Observation.of(system, Clock.of(system), units)
        self.record = []
        for ref in obs.record:
            block, port = ref.split(".", 1)
            b = self.index[block]
            if port in self.outputs[b]:
                self.record.append((b, "y", self.outputs[b].index(port)))
            elif port in self.inputs[b]:
                self.record.append((b, "u", self.inputs[b].index(port)))
            else:
                raise NotCompilable(f"record {ref!r}: the compiled engine records outputs and inputs only")
        self.units = list(obs.units)
        self.bonds = list(obs.bonds)
        self.bond_taps = []
        for bond in self.bonds:
            e, nd = self.index[bond.element], self.index[bond.node]
            self.bond_taps.append((e, self.outputs[e].index(bond.torque), nd, self.outputs[nd].index(bond.speed),
                                   self.outputs[nd].index(bond.angle)))
        # recorded signals whose mean square over every step is kept per output interval (the
        # rattle index from all the step's samples beside the one from the recorded ones)
        self.every_step = list(obs.every_step)

    def _lay_out(self):
        """Each block's Layout (shared by the blocks of one type whose tuples have the same shapes)
        and its base in W."""
        self.layouts, self.layout, self.base = {}, [], []
        at = 0
        for b, (name, t, k, P, S, u) in enumerate(zip(self.names, self.types, self.kernels, self.P, self.S0, self.u0)):
            what = f"block {name!r} ({t})"
            lay = Layout(t, k, _shape(P, what, tuple(k.arrays)), _shape(S, what), len(u), self.real_outputs[b],
                         self.flanges[b])
            lay = self.layouts.setdefault(lay.key, lay)
            self.layout.append(lay)
            self.base.append(at)
            at += lay.size
        self.size = at
        # a layout of one block only comes in as the chunk's arguments P, S (numba unboxes them in
        # C); the blocks of a shared layout from W, by one function compiled for all of them
        count = {}
        for lay in self.layout:
            count[lay.key] = count.get(lay.key, 0) + 1
        # a layout with arrays always comes in as arguments: numba unboxes arrays of any length as one type
        self.shared = {key for key, c in count.items() if c > 1 and not self.layouts[key].has_arrays}
        self.alone = [b for b, lay in enumerate(self.layout) if lay.key not in self.shared]
        self.P_loop = [_loop_value(P, lay.P) for P, lay in zip(self.P, self.layout)]

    def step_order(self):
        """One step's statements at t_n in the FMU co-simulation's order, for every loop written from
        this plan (this engine's numba loop, the native system FMU's C): ("transfer", src, j, dst, i)
        per connection, stage by stage, and ("evaluate", b) where block b's output is read after its
        inputs changed, then for every block still changed at the end (the bonds read those
        outputs as the master does)."""
        dirty = set(range(len(self.names)))
        for src, j, dst, i in self.program:
            if src in dirty:
                yield ("evaluate", src)
                dirty.discard(src)
            yield ("transfer", src, j, dst, i)
            dirty.add(dst)
        for b in sorted(dirty):
            yield ("evaluate", b)

    def check_memory_types(self):
        """Before the loop is compiled (and cached): every block's memory keeps its types, and no
        kernel returns an array (see memory_type_error), once per layout.  A loop checked once for
        these argument types leaves a mark beside the cache (its folder is named by the kernels'
        sources), and is not checked again: the check loads every kernel from numba's cache for
        its types, a third of a run's start-up, where the loop itself carries their code."""
        from components.jit import cache_dir, numba_module

        numba = numba_module()
        blocks = [(name, k, lay, P, S, u) for name, k, lay, P, S, u
                  in zip(self.names, self.kernels, self.layout, self.P_loop, self.S0, self.u0)]
        types = repr([(lay.key, numba.typeof(P), numba.typeof(S), numba.typeof(u)) for _, _, lay, P, S, u in blocks])
        mark = cache_dir() / "systems" / "checked" / hashlib.sha256((self.source() + types).encode()).hexdigest()[:24]
        if mark.exists():
            return
        done = set()
        for name, k, lay, P, S, u in blocks:
            if lay.key not in done:
                done.add(lay.key)
                why = memory_type_error(name, k, lay.has_start, lay.has_update, P, S, u)
                if why:
                    raise NotCompilable(why)
        mark.parent.mkdir(parents=True, exist_ok=True)
        mark.write_text("checked\n")

    def source(self) -> str:
        """The loop's Python source (generated once per plan)."""
        if getattr(self, "_source", None) is None:
            self._source = _source(self)
        return self._source

    def alone_args(self, S):
        return [x for b in self.alone for x in (self.P_loop[b], S[b])]

    def at_u(self, b, i):
        return self.base[b] + self.layout[b].ou + i

    def W0(self):
        """The loop's store at the start: parameters, initial memory, start inputs, zero outputs
        (every output is written before it is read)."""
        W = np.zeros(max(self.size, 1))
        for b, lay in enumerate(self.layout):
            o = self.base[b]
            W[o:o + lay.nP] = _flat(self.P[b], lay.P)
            W[o + lay.oS:o + lay.oS + lay.nS] = _flat(self.S0[b], lay.S)
            W[o + lay.ou:o + lay.ou + lay.nu] = self.u0[b]
        return W

    def memory(self, W, b):
        """Block b's memory S and inputs u in W, as the kernels' tuples."""
        lay, o = self.layout[b], self.base[b]
        S, _ = _unflat(lay.S, W[o + lay.oS:o + lay.oS + lay.nS].tolist())
        return S, tuple(W[o + lay.ou:o + lay.ou + lay.nu].tolist())


def memory_type_error(name, kernel, has_start, has_update, P, S, u):
    """None if the block's start() and update() return its memory S in the types initial() gave
    it, else why not.  W keeps the memory between chunks in those types (numba would unify an
    int that turned float inside the loop, and the next chunk would truncate it).  The kernels are
    compiled for the loop's own argument types here (from the disk cache: loaded), so a check
    before the loop's compile means that no loop reaches the cache unchecked."""
    from components.jit import inner, numba_module, returns_counted

    numba = numba_module()

    f64 = numba.float64
    tP, tS, tu = numba.typeof(P), numba.typeof(S), numba.typeof(u)
    calls = [(kernel.start, (tP, tS, f64, tu))] if has_start else []
    returned = _returns(inner(kernel.evaluate), (tP, tS, f64, tu))
    if returns_counted(returned):  # the kernels run without reference counting (components.jit.INNER)
        return (f"block {name!r}: {kernel.evaluate.__module__}.evaluate returns {returned}, which holds an array "
                f"or a string; a kernel returns numbers and tuples of numbers (components.kernel)")
    if has_update:
        ty, tz = returned
        calls.append((kernel.update, (tP, tS, f64, f64, tu, ty, tz)))
    for f, args in calls:
        got = _returns(inner(f), args)
        if got != tS:
            return (f"block {name!r}: {f.__module__}.{f.__name__} returns its memory as {got}, initial() "
                    f"gave {tS}; the compiled engine keeps the memory's types from initial()")
    return None


def _returns(dispatcher, args):
    """The return type of a numba dispatcher for argument types args (compiled or loaded for them)."""
    dispatcher.compile(args)
    return dispatcher.overloads[args].signature.return_type


# -- code generation -----------------------------------------------------------------------------
def _source(plan: Plan) -> str:
    nb = len(plan.names)
    L = []
    emit = L.append
    emit("import math")
    emit("import numba")
    emit("from components.catalog import SPECS")
    emit("from components.interfaces import bond_energy")
    emit("from components.jit import inner, INNER")
    for t in sorted(set(plan.types)):
        lay = plan.layout[plan.types.index(t)]
        emit(f"ev_{t} = inner(SPECS[{t!r}].kernel.evaluate)")
        emit(f"up_{t} = inner(SPECS[{t!r}].kernel.update)")
        emit(f"st_{t} = inner(SPECS[{t!r}].kernel.start)")
        # small functions per type keep the branches out of the loop's body: numba's SSA pass and
        # LLVM's work on the loop-carried tuples grow with the body's blocks times its variables
        emit("")
        emit("@numba.njit(cache=True, **INNER)")
        emit(f"def finite_{t}(y, bad, b):")  # bad: the step's first block with a non-finite output
        finite = " and ".join(f"math.isfinite(y[{j}])" for j in lay.real_outputs) or "True"
        emit(f"    return b if (bad < 0 and not ({finite})) else bad")
        if lay.has_start:
            emit("")
            emit("@numba.njit(cache=True, **INNER)")
            emit(f"def first_{t}(first, P, S, t, u):")
            emit(f"    return st_{t}(P, S, t, u) if first else S")
    base = plan.base
    names = {}
    for key, lay in plan.layouts.items():
        name = names[key] = f"{lay.type}_{sum(1 for k in names if k[0] == lay.type)}"
        if key not in plan.shared:
            continue
        emit("")
        emit("@numba.njit(cache=True, **INNER)")
        emit(f"def unpack_{name}(W, o):")  # once per layout, not per block: numba unboxes no tuples
        emit(f"    return {_rebuild(lay.P, 0)}, {_rebuild(lay.S, lay.oS)}")
        if lay.nS:
            emit("")
            emit("@numba.njit(cache=True, **INNER)")
            emit(f"def pack_{name}(W, o, S):")
            for x in _stores(lay.S, "S", lay.oS):
                emit("    " + x)
            emit("    return 0")
    fn = [names[lay.key] for lay in plan.layout]
    # the inputs live in the loop as values v{b}_{i} (read from W at the chunk's start, written back
    # at its end), and the record row and the bonds' energies are written by small functions over
    # tuples: numba types and lowers every array access apart, slowly (docs/engines.md)
    nbond = len(plan.bond_taps)
    # load_n: n floats from W (the inputs of a block with n of them) or from prev (the bonds'
    # element torques, node speeds and node angles of the step before, [tau..., w..., phi...],
    # values the loop carries as tuples tau, w, phi); store: the other way, and a record row
    for n in sorted({len(u) for u in plan.inputs if u} | ({nbond} if nbond else set())):
        emit("")
        emit("@numba.njit(cache=True, **INNER)")
        emit(f"def load_{n}(W, o):")
        emit(f"    return {_tuple([f'W[o + {i}]' for i in range(n)])}")
    emit("")
    emit("@numba.njit(cache=True, **INNER)")
    emit("def store(W, o, u):")
    emit("    for i in range(len(u)):")
    emit("        W[o + i] = u[i]")
    emit("    return 0")
    emit("")
    if nbond:
        emit("energy = inner(bond_energy)")
        emit("")
        emit("@numba.njit(cache=True, **INNER)")
        # every bond's energies over the step that ended at t_n: the element's torque and the node's
        # speed and angle at t_{n-1}, the node's angle now
        emit("def bond_step(bonds, h, tau, w, phi, phi_now):")
        emit("    for k in range(len(tau)):")
        emit("        delivered, received = energy(tau[k], w[k], phi[k], phi_now[k], h)")
        emit("        bonds[k, 0] += delivered")
        emit("        bonds[k, 1] += received")
        emit("    return 0")
        emit("")
    # called from Python: with its wrapper; nogil, so that the writer thread (systems.engines.rows)
    # turns the rows before into text on the other core while this chunk runs
    emit("@numba.njit(cache=True, nogil=True)")
    # W: every block's parameters, memory and inputs (the layout above); P and S of the blocks
    # alone in their layout also come as arguments, and their memory goes back as the result
    args = "".join(f", P{b}, S{b}" for b in plan.alone)
    emit(f"def chunk(n0, n1, n_steps, h, every, rec, msq, acc, bonds, prev, W{args}):")
    ind = "    "
    I2 = ind * 2
    # o: a zero numba cannot see as a constant, for the block numbers passed to finite_*: numba
    # compiles a function once per value of a literal argument
    emit(ind + "o = n0 - n0")
    for b in range(nb):
        if b not in plan.alone:
            emit(ind + f"P{b}, S{b} = unpack_{fn[b]}(W, o + {base[b]})")

    def v(b, i):
        return f"v{b}_{i}"
    for b in range(nb):
        n = len(plan.inputs[b])
        if n:
            emit(ind + f"{', '.join(v(b, i) for i in range(n))}{',' if n == 1 else ''} = "
                 f"load_{n}(W, o + {plan.at_u(b, 0)})")
    if nbond:
        loads = ", ".join(f"load_{nbond}(prev, o + {c * nbond})" for c in range(3))
        emit(ind + f"tau, w, phi = {loads}")
    emit(ind + "has = n0 > 0")
    emit(ind + "bad = o - 1")  # -1: no block failed; not a literal either
    emit(ind + "n = n0")
    emit(ind + "while n < n1:")
    emit(I2 + "t = n * h")
    # the time the blocks' FMUs hold, t_{n-1} + h, and 0 at the start: (-h) + h is +0.0 exactly,
    # and a branch would be two more blocks in the loop's body
    emit(I2 + "tev = (n - 1) * h + h")
    emit(I2 + "first = n == 0")
    started = set()

    def utuple(b):
        return _tuple([v(b, i) for i in range(len(plan.inputs[b]))])

    def evaluate(b):
        t = plan.types[b]
        # u{b}: the inputs of the block's last evaluation are those update() takes at the end of the step
        emit(I2 + f"u{b} = {utuple(b)}")
        if b not in started and plan.layout[b].has_start:  # start() before the block's first evaluation
            emit(I2 + f"S{b} = first_{t}(first, P{b}, S{b}, tev, u{b})")
            started.add(b)
        emit(I2 + f"y{b}, z{b} = ev_{t}(P{b}, S{b}, tev, u{b})")
        if plan.real_outputs[b]:
            emit(I2 + f"bad = finite_{t}(y{b}, bad, o + {b})")

    for what, *at in plan.step_order():
        if what == "evaluate":
            evaluate(*at)
        else:
            src, j, dst, i = at
            emit(I2 + f"{v(dst, i)} = y{src}[{j}]")
    # the step's first non-finite output: the step is left once, after the transfers
    emit(I2 + "if bad >= 0:")
    emit(I2 + ind + "break")
    if plan.bond_taps:
        taps = plan.bond_taps
        emit(I2 + "phi_now = " + _tuple([f"y{nd}[{jp}]" for e, jt, nd, jw, jp in taps]))
        emit(I2 + "if has:")
        emit(I2 + ind + "bond_step(bonds, h, tau, w, phi, phi_now)")
        emit(I2 + "tau = " + _tuple([f"y{e}[{jt}]" for e, jt, nd, jw, jp in taps]))
        emit(I2 + "w = " + _tuple([f"y{nd}[{jw}]" for e, jt, nd, jw, jp in taps]))
        emit(I2 + "phi = phi_now")
        emit(I2 + "has = True")

    def value(col, row=False):
        b, kind, j = plan.record[col]
        if kind == "u":
            return v(b, j)
        # the row is a tuple of one type: an Integer or Boolean output goes in as the float the
        # array's element assignment would have made of it
        real = plan.specs[b].outputs[j].type == "Real"
        return f"y{b}[{j}]" if real or not row else f"float(y{b}[{j}])"
    for k, col in enumerate(plan.every_step):
        emit(I2 + f"acc[{k}] += {value(col)} * {value(col)}")
    emit(I2 + "if n % every == 0:")
    emit(I2 + ind + "row = (n - n0) // every")
    if plan.record:
        emit(I2 + ind + "store(rec[row], o, " + _tuple([value(c, row=True) for c in range(len(plan.record))]) + ")")
    for k in range(len(plan.every_step)):
        # row k holds the mean over the steps of (t_{k-1}, t_k]; row 0 the first step alone
        emit(I2 + ind + f"msq[row, {k}] = acc[{k}] / (1 if n == 0 else every)")
        emit(I2 + ind + f"acc[{k}] = 0.0")
    emit(I2 + "if n == n_steps:")
    emit(I2 + ind + "n += 1")
    emit(I2 + ind + "break")
    for b in range(nb):
        lay = plan.layout[b]
        if lay.has_update:
            emit(I2 + f"S{b} = up_{plan.types[b]}(P{b}, S{b}, t, h, u{b}, y{b}, z{b})")
        for ip, iw in lay.flanges:  # the FMU wrapper's flange-angle carry to the end of the step
            emit(I2 + f"{v(b, ip)} += {v(b, iw)} * h")
    emit(I2 + "n += 1")
    if nbond:
        for c, name in enumerate(("tau", "w", "phi")):
            emit(ind + f"store(prev, o + {c * nbond}, {name})")
    for b in range(nb):  # the inputs and the memory back into W, for the next chunk
        if plan.inputs[b]:
            emit(ind + f"store(W, o + {plan.at_u(b, 0)}, {utuple(b)})")
        if plan.layout[b].nS and b not in plan.alone:
            emit(ind + f"pack_{fn[b]}(W, o + {base[b]}, S{b})")
    emit(ind + "return (1 if bad >= 0 else 0), n, bad, " + _tuple([f"S{b}" for b in plan.alone]))
    return "\n".join(L) + "\n"


def load(plan: Plan):
    """The compiled chunk function of this plan (generated once per system structure), and the
    path of the lock its first call (the compile, or the load from numba's cache) is taken under."""
    from components.jit import cache_dir

    src = plan.source()
    key = hashlib.sha256(src.encode()).hexdigest()[:16]
    folder = cache_dir() / "systems"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"loop_{key}.py"
    if not path.exists():
        tmp = path.with_suffix(f".{time.time_ns()}.tmp")
        tmp.write_text(src)
        tmp.replace(path)  # atomic: two processes may generate the same loop at once
    name = f"backlash_loop_{key}"
    module = sys.modules.get(name)
    if module is None:
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return module.chunk, path.with_suffix(".lock")


@contextlib.contextmanager
def first_call(lock_path):
    """One process at a time makes a loop's machine code: the study's workers, the fit's, the
    suite's start on the same systems together, and each compiled the same loop (5-15 s of CPU
    apiece); under the lock the first compiles into numba's cache and the others load it."""
    try:
        f = open(lock_path, "a")
    except OSError:  # a read-only cache folder: no lock, as before
        yield
        return
    with f:
        try:
            import fcntl

            fcntl.flock(f, fcntl.LOCK_EX)
        except (ImportError, OSError):
            pass
        yield


# -- the run -------------------------------------------------------------------------------------
def run_compiled(system, csv_path=None, progress=False, stop=None, chunk_steps=50_000) -> Results:
    clock = Clock.of(system, stop)
    h, every, n_steps = clock.h, clock.every, clock.n_steps
    plan = Plan(system)
    t0 = time.perf_counter()
    plan.check_memory_types()  # before the loop is compiled, so that no unchecked loop is cached
    chunk, lock = load(plan)
    nrec, nbond = len(plan.record), len(plan.bond_taps)
    bonds = np.zeros((max(nbond, 1), 2))
    prev = np.zeros(max(3 * nbond, 1))  # [tau..., w..., phi...] of the step before, for the bonds
    nms = len(plan.every_step)
    with first_call(lock):  # compile/load
        chunk(0, 0, n_steps, h, every, np.empty((1, nrec)), np.empty((1, nms)), np.zeros(max(nms, 1)), bonds, prev,
              plan.W0(), *plan.alone_args(plan.S0))
    compile_s = time.perf_counter() - t0
    sink = Sink(plan.observation.record, plan.observation.units, clock, csv_path, progress, system.name,
                [plan.observation.record[c] for c in plan.every_step])
    timing = {"compile_s": compile_s, "loop_cpu_s": 0.0}
    c0, w0 = time.process_time(), time.perf_counter()
    try:
        with deferred_interrupts() as interrupted:
            _loop(plan, chunk, clock, clock.chunk(chunk_steps), bonds, prev, sink, interrupted, timing)
    except KeyboardInterrupt:
        raise sink.interrupted(_meta(plan, bonds, h, timing)) from None
    except StepFailed as e:
        raise sink.failed(system, e, _meta(plan, bonds, h, timing)) from None
    finally:
        sink.close()
        # loop_cpu_s: the compiled loop's own CPU; run_cpu_s: the process's (the rows' writer included)
        timing.update(run_s=time.perf_counter() - w0, run_cpu_s=time.process_time() - c0)
    return sink.results(_meta(plan, bonds, h, timing))


def _loop(plan, chunk, clock, chunk_steps, bonds, prev, sink, interrupted, timing):
    h, every, n_steps = clock.h, clock.every, clock.n_steps
    W = plan.W0()
    S = list(plan.S0)  # of the blocks passed as arguments (Plan.alone); the others' memory is in W
    nms = len(plan.every_step)
    acc = np.zeros(max(nms, 1))
    n = 0
    while n <= n_steps:
        n1 = min(n + chunk_steps, n_steps + 1)
        rows = (n1 - 1 - n) // every + 1
        rec, msq = np.empty((rows, len(plan.record))), np.empty((rows, nms))
        try:
            c0 = time.thread_time()  # this thread's: the rows' writer works beside it
            status, n_end, bad, S_alone = chunk(n, n1, n_steps, h, every, rec, msq, acc, bonds, prev, W,
                                                *plan.alone_args(S))
            timing["loop_cpu_s"] += time.thread_time() - c0
            for b, S_b in zip(plan.alone, S_alone):
                S[b] = S_b
        except Exception as e:  # a kernel that raised (numba keeps the type and text, not the block)
            raise StepFailed("(one of the blocks)", "-", n * h,
                             f"the compiled loop raised {type(e).__name__}: {e} between t = {n * h:.9g} s and "
                             f"{min(n1, n_steps) * h:.9g} s; the rows before are kept, and the fmu engine names "
                             f"the block") from e
        # rows of [n, n_end): n_end is the chunk's end, or the step that failed (not recorded)
        kept = (n_end - 1 - n) // every + 1 if n_end > n else 0
        sink.add(rec[:kept], n, msq[:kept])
        if status:
            t = n_end * h
            S_bad, u = plan.memory(W, bad)
            y, _ = plan.kernels[bad].evaluate(plan.P[bad], S[bad] if bad in plan.alone else S_bad, t, u)
            outs = plan.outputs[bad]
            which = [outs[j] for j in plan.real_outputs[bad] if not math.isfinite(y[j])] or [outs[0]]
            raise StepFailed(plan.names[bad], "/".join(which), t, f"output {which[0]} = {y[outs.index(which[0])]}")
        sink.advanced(n, n_end)
        n = n_end
        if interrupted["signal"] is not None:
            raise KeyboardInterrupt


def _meta(plan, bonds, h, timing):
    for bond, (d, r) in zip(plan.bonds, bonds):
        bond.delivered, bond.received = float(d), float(r)
    return {"bonds": [b.as_dict() for b in plan.bonds], "step": h, "engine": ENGINE, **timing}
