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
so a second process compiles nothing.  It runs in chunks: between two chunks Python writes the
CSV rows, moves the progress bar and lets Ctrl-C through, keeping every row recorded so far.
"""
from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import math
import signal
import sys
import threading
import time

import numpy as np

from components.catalog import SPECS
from components.kernel import keep_start

from ..analysis.results import Results
from .rows import Rows
from ..model.scheduling import order
from .bonds import find_bonds
from .master import StepFailed

ENGINE = "compiled"


class NotCompilable(ValueError):
    """A system the compiled engine cannot run (a block that is not one of ours)."""


class RunInterrupted(KeyboardInterrupt):
    def __init__(self, results, csv_path=None):
        super().__init__("interrupted")
        self.results, self.csv_path = results, csv_path


def compilable(system) -> str | None:
    """None if every block is ours, else the reason in one line."""
    foreign = [n for n, b in system.blocks.items() if b.fmu is not None]
    if foreign:
        return (f"the compiled engine runs the library's own blocks only; {', '.join(foreign)} "
                f"{'is' if len(foreign) == 1 else 'are'} another tool's FMU")
    return None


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
        self.input_offsets = [sum(len(x) for x in self.u0[:b]) for b in range(len(self.u0))]
        deps = {}
        for n, s in zip(self.names, self.specs):
            every = {v.name for v in s.inputs}
            deps[n] = {v.name: (every if v.depends is None else set(v.depends)) for v in s.outputs}
        self.program = [(self.index[c.src], self.outputs[self.index[c.src]].index(c.output),
                         self.index[c.dst], self.inputs[self.index[c.dst]].index(c.input))
                        for stage in order(system.connections, deps) for c in stage]
        # the flange-angle carry of the FMU wrapper: (phi index, w index) per block
        self.flanges = [[(names.index(n), names.index("w" + n[3:])) for n in names
                         if n.startswith("phi") and ("w" + n[3:]) in names] for names in self.inputs]
        self.record = []
        for ref in system.record:
            block, port = ref.split(".", 1)
            b = self.index[block]
            if port in self.outputs[b]:
                self.record.append((b, "y", self.outputs[b].index(port)))
            elif port in self.inputs[b]:
                self.record.append((b, "u", self.inputs[b].index(port)))
            else:
                raise NotCompilable(f"record {ref!r}: the compiled engine records outputs and inputs only")
        self.units = [SPECS[system.blocks[r.split('.', 1)[0]].type].var(r.split('.', 1)[1]).unit
                      for r in system.record]
        self.bonds = find_bonds(system)
        self.bond_taps = []
        for bond in self.bonds:
            e, nd = self.index[bond.element], self.index[bond.node]
            self.bond_taps.append((e, self.outputs[e].index(bond.torque), nd, self.outputs[nd].index(bond.speed),
                                   self.outputs[nd].index(bond.angle)))
        self.real_outputs = [[j for j, v in enumerate(s.outputs) if v.type == "Real"] for s in self.specs]
        # recorded signals whose mean square over every step is kept per output interval (the
        # rattle index from all the step's samples beside the one from the recorded ones)
        self.every_step = [system.record.index(name) for name in system.info.get("every_step", ())
                           if name in system.record]
        self.msq = []  # the run's per-chunk blocks of those mean squares

    def anchors(self):
        """(Y, Z): one evaluation of every block by its compiled kernel, at its initial memory and
        start inputs; the generated loop takes them as its outputs' initial values (types only:
        every one is overwritten before it is read)."""
        from components.jit import compiled

        YZ = [compiled(k.evaluate)(P, S, 0.0, u) for k, P, S, u in zip(self.kernels, self.P, self.S0, self.u0)]
        return [y for y, _ in YZ], [z for _, z in YZ]

    def u_array(self):
        """Every block's inputs at their start values, one float array (the loop's u)."""
        return np.array([v for u in self.u0 for v in u] or [0.0], dtype=np.float64)


# -- code generation -----------------------------------------------------------------------------
def _source(plan: Plan) -> str:
    nb = len(plan.names)
    L = []
    emit = L.append
    types = sorted(set(plan.types))
    emit("import math")
    emit("import numba")
    emit("from components.catalog import SPECS")
    emit("from components.jit import compiled")
    for t in types:
        emit(f"ev_{t} = compiled(SPECS[{t!r}].kernel.evaluate)")
        emit(f"up_{t} = compiled(SPECS[{t!r}].kernel.update)")
        emit(f"st_{t} = compiled(SPECS[{t!r}].kernel.start)")
        outs = plan.real_outputs[plan.types.index(t)]
        emit("")
        emit("@numba.njit(cache=True)")
        emit(f"def finite_{t}(y):")  # one small function per type keeps the loop's body short to type
        emit("    return " + (" and ".join(f"math.isfinite(y[{j}])" for j in outs) or "True"))
    args = ", ".join([f"P{b}" for b in range(nb)] + [f"S{b}" for b in range(nb)]
                     + [f"Y{b}" for b in range(nb)] + [f"Z{b}" for b in range(nb)])
    off = plan.input_offsets
    emit("")
    emit("@numba.njit(cache=True)")
    # the inputs live in one float array u (block b's at off[b]...): array elements, unlike
    # locals, cost numba's SSA pass nothing, and that pass is most of the compile time
    emit(f"def chunk(n0, n1, n_steps, h, every, rec, msq, acc, bonds, prev, u, {args}):")
    ind = "    "

    def utuple(b):
        return _tuple([f"u[{off[b] + i}]" for i in range(len(plan.inputs[b]))])

    def ev(b, tvar="tev"):
        return f"y{b}, z{b} = ev_{plan.types[b]}(P{b}, S{b}, {tvar}, {utuple(b)})"
    # the outputs' type anchors come in as arguments (Y, Z: one evaluation made from Python by the
    # same compiled kernel, so of the same types): an evaluate call here would be one more inlined
    # copy of every block's kernel
    for b in range(nb):
        emit(ind + f"y{b}, z{b} = Y{b}, Z{b}")
    nbond = len(plan.bond_taps)
    for k in range(nbond):
        emit(ind + f"pt{k}, pw{k}, pp{k}, has{k} = prev[{k}, 0], prev[{k}, 1], prev[{k}, 2], n0 > 0")
    emit(ind + "bad = -1")
    emit(ind + "n = n0")
    emit(ind + "while n < n1:")
    I2 = ind * 2
    emit(I2 + "t = n * h")
    emit(I2 + "tev = 0.0 if n == 0 else (n - 1) * h + h")
    started = set()

    def evaluate(b, I):
        if b not in started and plan.kernels[b].start is not keep_start:  # identity starts cost nothing
            emit(I + "if n == 0:")
            emit(I + ind + f"S{b} = st_{plan.types[b]}(P{b}, S{b}, tev, {utuple(b)})")
            started.add(b)
        emit(I + ev(b))
        if plan.real_outputs[b]:
            # the step's first non-finite output is remembered and the step left once, after the
            # transfers: one exit from the loop instead of one per evaluation keeps the number of
            # merge points (and LLVM's work on the loop-carried tuples) linear in the blocks
            emit(I + f"if bad < 0 and not finite_{plan.types[b]}(y{b}):")
            emit(I + ind + f"bad = {b}")

    dirty = set(range(nb))
    for src, j, dst, i in plan.program:
        if src in dirty:
            evaluate(src, I2)
            dirty.discard(src)
        emit(I2 + f"u[{off[dst] + i}] = y{src}[{j}]")
        dirty.add(dst)
    # bonds: the element's torque and the node's speed and angle as the master read them
    for b in sorted(dirty):
        evaluate(b, I2)
    dirty.clear()
    emit(I2 + "if bad >= 0:")
    emit(I2 + ind + "break")
    for k, (e, jt, nd, jw, jp) in enumerate(plan.bond_taps):
        emit(I2 + f"if has{k}:")
        emit(I2 + ind + f"bonds[{k}, 0] += pt{k} * pw{k} * h")
        emit(I2 + ind + f"bonds[{k}, 1] += pt{k} * (y{nd}[{jp}] - pp{k})")
        emit(I2 + f"pt{k}, pw{k}, pp{k}, has{k} = y{e}[{jt}], y{nd}[{jw}], y{nd}[{jp}], True")
    def value(col):
        b, kind, j = plan.record[col]
        return f"y{b}[{j}]" if kind == "y" else f"u[{off[b] + j}]"
    for k, col in enumerate(plan.every_step):
        emit(I2 + f"acc[{k}] += {value(col)} * {value(col)}")
    emit(I2 + "if n % every == 0:")
    emit(I2 + ind + "row = (n - n0) // every")
    for col in range(len(plan.record)):
        emit(I2 + ind + f"rec[row, {col}] = {value(col)}")
    for k in range(len(plan.every_step)):
        # row k holds the mean over the steps of (t_{k-1}, t_k]; row 0 the first step alone
        emit(I2 + ind + f"msq[row, {k}] = acc[{k}] / (1 if n == 0 else every)")
        emit(I2 + ind + f"acc[{k}] = 0.0")
    emit(I2 + "if n == n_steps:")
    emit(I2 + ind + "n += 1")
    emit(I2 + ind + "break")
    for b in range(nb):
        emit(I2 + f"S{b} = up_{plan.types[b]}(P{b}, S{b}, t, h, {utuple(b)}, y{b}, z{b})")
        for ip, iw in plan.flanges[b]:
            emit(I2 + f"u[{off[b] + ip}] += u[{off[b] + iw}] * h")
    emit(I2 + "n += 1")
    for k in range(nbond):
        emit(ind + f"prev[{k}, 0], prev[{k}, 1], prev[{k}, 2] = pt{k}, pw{k}, pp{k}")
    emit(ind + "return (1 if bad >= 0 else 0), n, bad, -1, " + _tuple([f"S{b}" for b in range(nb)]))
    return "\n".join(L) + "\n"


def _tuple(items):
    return "(" + ", ".join(items) + ("," if len(items) == 1 else "") + ")"


def load(plan: Plan):
    """The compiled chunk function of this plan (generated once per system structure)."""
    from components.jit import cache_dir

    src = _source(plan)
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
    return module.chunk


# -- the run -------------------------------------------------------------------------------------
@contextlib.contextmanager
def _deferred_interrupts():
    """SIGINT and SIGTERM set a flag that the run checks between chunks, so a chunk's rows are
    kept whole (in memory and in the CSV alike) and the run stops at a clean point."""
    flag = {"signal": None}
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return

    def handler(signum, frame):
        flag["signal"] = signum

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield flag
    finally:
        for s, h in old.items():
            signal.signal(s, h)



def run_compiled(system, csv_path=None, progress=False, stop=None, chunk_steps=50_000) -> Results:
    stop = system.stop if stop is None else stop
    h = system.step
    every = max(1, int(round((system.output_interval or h) / h)))
    n_steps = int(round(stop / h))
    plan = Plan(system)
    t0 = time.perf_counter()
    chunk = load(plan)
    nrec, nbond = len(plan.record), len(plan.bond_taps)
    bonds = np.zeros((max(nbond, 1), 2))
    prev = np.zeros((max(nbond, 1), 3))
    Y, Z = plan.anchors()
    nms = len(plan.every_step)
    chunk(0, 0, n_steps, h, every, np.empty((1, nrec)), np.empty((1, nms)), np.zeros(max(nms, 1)), bonds, prev,
          plan.u_array(), *plan.P, *plan.S0, *Y, *Z)  # compile/load
    compile_s = time.perf_counter() - t0
    chunk_steps = max(every, chunk_steps - chunk_steps % every)  # chunks start on output times
    sink = Rows(system.record, plan.units, csv_path)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, unit="step", desc=system.name, mininterval=0.5)
    try:
        with _deferred_interrupts() as interrupted:
            _loop(plan, chunk, n_steps, h, every, chunk_steps, bonds, prev, sink, bar, interrupted, Y + Z)
    except KeyboardInterrupt:
        sink.close()
        raise RunInterrupted(sink.results(_meta(plan, bonds, h, compile_s)), csv_path) from None
    except StepFailed as e:
        from .cosim import RunFailed

        sink.close()
        where = (f"; results up to t = {sink.last_t:.6g} s are in {csv_path}"
                     if (csv_path and sink.last_t is not None) else "")
        raise RunFailed(f"run of {system.name!r} stopped: {e}{where}", sink.results(_meta(plan, bonds, h, compile_s)),
                        csv_path, e) from None
    finally:
        if bar is not None:
            bar.close()
        sink.close()
    return sink.results(_meta(plan, bonds, h, compile_s))


def _loop(plan, chunk, n_steps, h, every, chunk_steps, bonds, prev, sink, bar, interrupted, anchors):
    S, u = list(plan.S0), plan.u_array()
    nms = len(plan.every_step)
    acc = np.zeros(max(nms, 1))
    n = 0
    while n <= n_steps:
        n1 = min(n + chunk_steps, n_steps + 1)
        rows = (n1 - 1 - n) // every + 1
        rec, msq = np.empty((rows, len(plan.record))), np.empty((rows, nms))
        try:
            status, n_end, bad, _, S_t = chunk(n, n1, n_steps, h, every, rec, msq, acc, bonds, prev, u, *plan.P, *S,
                                               *anchors)
        except Exception as e:  # a kernel that raised (numba keeps the type and text, not the block)
            raise StepFailed("(one of the blocks)", "-", n * h,
                             f"the compiled loop raised {type(e).__name__}: {e} between t = {n * h:.9g} s and "
                             f"{min(n1, n_steps) * h:.9g} s; the rows before are kept, and the fmu engine names "
                             f"the block") from e
        S = list(S_t)
        # rows of [n, n_end): n_end is the chunk's end, or the step that failed (not recorded)
        kept = (n_end - 1 - n) // every + 1 if n_end > n else 0
        sink.add(rec[:kept], n, every, h)
        plan.msq.append(msq[:kept].copy())
        if status:
            t = n_end * h
            o = plan.input_offsets[bad]
            y, _ = plan.kernels[bad].evaluate(plan.P[bad], S[bad], t, tuple(u[o:o + len(plan.inputs[bad])].tolist()))
            outs = plan.outputs[bad]
            which = [outs[j] for j in plan.real_outputs[bad] if not math.isfinite(y[j])] or [outs[0]]
            raise StepFailed(plan.names[bad], "/".join(which), t, f"output {which[0]} = {y[outs.index(which[0])]}")
        if bar is not None:
            bar.update(min(n_end, n_steps) - min(n, n_steps))
        n = n_end
        if interrupted["signal"] is not None:
            raise KeyboardInterrupt


def _meta(plan, bonds, h, compile_s):
    for bond, (d, r) in zip(plan.bonds, bonds):
        bond.delivered, bond.received = float(d), float(r)
    meta = {"bonds": [b.as_dict() for b in plan.bonds], "step": h, "engine": ENGINE, "compile_s": compile_s}
    if plan.every_step:
        msq = np.concatenate(plan.msq) if plan.msq else np.zeros((0, len(plan.every_step)))
        # name -> per recorded row, the mean square over the steps since the row before
        meta["every_step_ms"] = {plan.system.record[c]: msq[:, k] for k, c in enumerate(plan.every_step)}
    return meta
