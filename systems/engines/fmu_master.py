"""The compiled FMU master: our Gauss-Seidel master's communication loop in C (native/fmu_master.c).

    results = run_fmu_compiled(system, fmu_dir, csv_path=None, progress=False)

The co-simulation path for systems that hold another tool's FMU, or for running our FMUs as
FMUs, without a Python call per FMI call.  The FMUs are loaded, instantiated and initialized by
the host exactly as for run_cosim (systems.engines.fmu over fmpy); then the value references,
the value buffers and the FMUs' own fmi2GetReal / fmi2SetReal / fmi2GetInteger / fmi2DoStep
function pointers go to the C loop once, and Python runs only between chunks (CSV rows, the
progress bar, Ctrl-C).  The calls, their order and their arguments are the Python master's, so
the results are the same bit for bit (tests/engines/test_fmu_master.py); the Python master stays the
readable reference engine.

The loop is compiled with the system's C compiler on first use, into the kernels' cache folder
under a name that is the hash of its source.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
from pathlib import Path

import numpy as np

from systems.engines.bonds import BondEnergies, with_unknown
from systems.engines.fmu import STATUS, FmuError, instantiate
from systems.engines.master import Master, StepFailed
from systems.engines.observers import Samples
from systems.engines.observation import Observation
from systems.engines.protocol import Clock, Sink, deferred_interrupts

ENGINE = "fmu-compiled"
SOURCE = Path(__file__).resolve().parent / "native" / "fmu_master.c"
E_GET, E_SET, E_STEP, E_NONFINITE, E_GETINT, E_RECORD_NONFINITE, E_SETINT, E_GETBOOL, E_SETBOOL = range(1, 10)
KIND = {"Real": 0, "Integer": 1, "Boolean": 2}  # the loop's K_REAL, K_INTEGER, K_BOOLEAN

_P = ctypes.POINTER
_I, _D, _U, _V = ctypes.c_int, ctypes.c_double, ctypes.c_uint, ctypes.c_void_p


class _Plan(ctypes.Structure):
    _fields_ = ([("n_fmus", _I)] + [(n, _P(_V)) for n in ("comp", "get_real", "set_real", "get_int", "do_step")]
                + [("n_entries", _I)] + [(n, _P(_I)) for n in ("e_src", "e_n", "e_vr", "e_val", "e_tgt", "e_ntgt")]
                + [(n, _P(_I)) for n in ("t_dst", "t_n", "t_vr", "t_pos")]
                + [("vr_pool", _P(_U)), ("pos_pool", _P(_I)), ("val", _P(_D)), ("scratch", _P(_D))]
                + [("n_groups", _I)] + [(n, _P(_I)) for n in ("g_fmu", "g_int", "g_n", "g_vr", "g_col")]
                + [("col_pool", _P(_I)), ("n_cols", _I), ("iscratch", _P(_I)), ("rowbuf", _P(_D))]
                + [("n_bonds", _I)] + [(n, _P(_I)) for n in ("b_tau", "b_w", "b_phi")]
                + [("b_prev", _P(_D)), ("b_has", _P(_I)), ("b_acc", _P(_D))]
                + [("e_kind", _P(_I))] + [(n, _P(_V)) for n in ("get_bool", "set_int", "set_bool")])


def library():
    """The compiled loop, built once per source version."""
    from components.jit import cache_dir

    src = SOURCE.read_bytes()
    folder = cache_dir().parent / "native"
    folder.mkdir(parents=True, exist_ok=True)
    so = folder / f"fmu_master_{hashlib.sha256(src).hexdigest()[:16]}.so"
    if not so.exists():
        tmp = so.with_suffix(f".{os.getpid()}.tmp")
        cmd = [os.environ.get("CC", "cc"), "-shared", "-fPIC", "-O2", "-ffp-contract=off", str(SOURCE), "-o",
               str(tmp), "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"compiling the FMU master failed:\n{' '.join(cmd)}\n{proc.stderr}")
        tmp.replace(so)
    lib = ctypes.CDLL(str(so))
    lib.run_chunk.restype = ctypes.c_long
    lib.run_chunk.argtypes = [_P(_Plan), ctypes.c_long, ctypes.c_long, ctypes.c_long, _D, ctypes.c_long, _P(_D),
                              _P(_I)]
    return lib


class _Arrays:
    """The plan as flat C arrays (kept alive here for as long as the loop runs)."""

    def __init__(self, master, samples, bonds):
        fmus = list(master.fmus.values())
        self.fmus = fmus
        index = {id(f): i for i, f in enumerate(fmus)}
        fn = lambda f, name: ctypes.cast(f.slave._functions[name], _V).value  # noqa: E731
        vr_pool, pos_pool, col_pool = [], [], []
        e = {k: [] for k in ("src", "n", "vr", "val", "tgt", "ntgt", "kind")}
        tg = {k: [] for k in ("dst", "n", "vr", "pos")}
        n_val = 0
        self.entries = master.plan
        for src, vrs, names, targets, kind in master.plan:
            e["kind"].append(KIND[kind])
            e["src"].append(index[id(src)]), e["n"].append(len(vrs)), e["vr"].append(len(vr_pool))
            e["val"].append(n_val), e["tgt"].append(len(tg["dst"])), e["ntgt"].append(len(targets))
            vr_pool += vrs
            n_val += len(vrs)
            for dst, dvrs, positions in targets:
                tg["dst"].append(index[id(dst)]), tg["n"].append(len(dvrs)), tg["vr"].append(len(vr_pool))
                tg["pos"].append(len(pos_pool))
                vr_pool += dvrs
                pos_pool += positions
        self.e_val = e["val"]
        g = {k: [] for k in ("fmu", "int", "n", "vr", "col")}
        for fmu, kind, vrs, columns in samples.groups:
            g["fmu"].append(index[id(fmu)]), g["int"].append(KIND[kind]), g["n"].append(len(vrs))
            g["vr"].append(len(vr_pool)), g["col"].append(len(col_pool))
            vr_pool += vrs
            col_pool += columns
        self.all_bonds = bonds.bonds
        self.bond_list, b_tau, b_w, b_phi = [], [], [], []
        for bond, tau_at, w_at, fmu, phi_vr, phi_at in bonds.taps:
            if tau_at is None or w_at is None or phi_vr is None:
                continue  # the Python observer skips these too
            if phi_at is None:
                raise NotImplementedError(f"bond {bond.element}.{bond.torque}: the node's angle is not transferred")
            self.bond_list.append(bond)
            b_tau.append(self.e_val[tau_at[0]] + tau_at[1])
            b_w.append(self.e_val[w_at[0]] + w_at[1])
            b_phi.append(self.e_val[phi_at[0]] + phi_at[1])
        arr = lambda ctype, xs: (ctype * max(1, len(xs)))(*xs)  # noqa: E731
        # scratch holds what one setReal gives a destination (an output may feed several of its
        # inputs, so a target can be wider than its entry); rowbuf/iscratch one record group
        widest = max([len(dvrs) for _, _, _, targets, _ in master.plan for _, dvrs, _ in targets]
                     + [len(v) for _, v, _, _, _ in master.plan] + g["n"] + [1])
        self.keep = dict(
            comp=arr(_V, [f.slave.component for f in fmus]),
            get_real=arr(_V, [fn(f, "fmi2GetReal") for f in fmus]),
            set_real=arr(_V, [fn(f, "fmi2SetReal") for f in fmus]),
            get_int=arr(_V, [fn(f, "fmi2GetInteger") for f in fmus]),
            do_step=arr(_V, [fn(f, "fmi2DoStep") for f in fmus]),
            get_bool=arr(_V, [fn(f, "fmi2GetBoolean") for f in fmus]),
            set_int=arr(_V, [fn(f, "fmi2SetInteger") for f in fmus]),
            set_bool=arr(_V, [fn(f, "fmi2SetBoolean") for f in fmus]),
            **{f"e_{k}": arr(_I, v) for k, v in e.items()}, **{f"t_{k}": arr(_I, v) for k, v in tg.items()},
            vr_pool=arr(_U, vr_pool), pos_pool=arr(_I, pos_pool), val=arr(_D, [0.0] * n_val),
            scratch=arr(_D, [0.0] * widest), **{f"g_{k}": arr(_I, v) for k, v in g.items()},
            col_pool=arr(_I, col_pool), iscratch=arr(_I, [0] * widest), rowbuf=arr(_D, [0.0] * widest),
            b_tau=arr(_I, b_tau), b_w=arr(_I, b_w), b_phi=arr(_I, b_phi),
            b_prev=arr(_D, [0.0] * (3 * len(b_tau))), b_has=arr(_I, [0] * len(b_tau)),
            b_acc=arr(_D, [0.0] * (2 * len(b_tau))))
        k = self.keep
        self.plan = _Plan(len(fmus), k["comp"], k["get_real"], k["set_real"], k["get_int"], k["do_step"],
                          len(master.plan), k["e_src"], k["e_n"], k["e_vr"], k["e_val"], k["e_tgt"], k["e_ntgt"],
                          k["t_dst"], k["t_n"], k["t_vr"], k["t_pos"], k["vr_pool"], k["pos_pool"], k["val"],
                          k["scratch"], len(g["fmu"]), k["g_fmu"], k["g_int"], k["g_n"], k["g_vr"], k["g_col"],
                          k["col_pool"], len(samples.names), k["iscratch"], k["rowbuf"], len(b_tau), k["b_tau"],
                          k["b_w"], k["b_phi"], k["b_prev"], k["b_has"], k["b_acc"], k["e_kind"], k["get_bool"],
                          k["set_int"], k["set_bool"])

    def bond_energies(self):
        acc = self.keep["b_acc"]
        for i, bond in enumerate(self.bond_list):
            bond.delivered, bond.received = acc[2 * i], acc[2 * i + 1]

    def failure(self, err, t, samples):
        what, f, code, where = err
        fmu = self.fmus[f]
        functions = {E_GET: "getReal", E_SET: "setReal", E_STEP: "doStep", E_GETINT: "getInteger",
                     E_SETINT: "setInteger", E_GETBOOL: "getBoolean", E_SETBOOL: "setBoolean"}
        if what in functions:
            function = functions[what]
            detail = str(FmuError(fmu.name, function, STATUS[code] if 0 <= code < 6 else code, fmu.messages))
            if what == E_STEP:
                return StepFailed(fmu.name, "doStep", t, detail)
            if what in (E_SET, E_SETINT, E_SETBOOL):
                return StepFailed(fmu.name, function, t, detail)
            if where >= 0 and what in (E_GET, E_GETINT, E_GETBOOL):  # a record group's is -1 - group
                return StepFailed(fmu.name, "/".join(self.entries[where][2]), t, detail)
            return StepFailed(fmu.name, "recorded values", t, detail)
        if what == E_NONFINITE:
            src, vrs, names, _ = self.entries[where]
            i = code - self.e_val[where]
            return StepFailed(src.name, names[i], t, f"output is {self.keep['val'][code]}")
        block, port = samples.names[code].split(".", 1)
        return StepFailed(block, port, t, "output is not finite")


def run_fmu_compiled(system, fmu_dir, csv_path=None, progress=False, stop=None, chunk_steps=20_000):
    # SIGINT/SIGTERM wait for the end of a chunk, and a second one cannot cut the FMUs' cleanup short
    with deferred_interrupts() as interrupted:
        return _run(system, fmu_dir, csv_path, progress, stop, chunk_steps, interrupted)


def _run(system, fmu_dir, csv_path, progress, stop, chunk_steps, interrupted):
    clock = Clock.of(system, stop)
    h, every, n_steps = clock.h, clock.every, clock.n_steps
    chunk_steps = clock.chunk(chunk_steps)
    system.validate(fmu_dir)
    units = [system.ports(r.split(".", 1)[0], fmu_dir)[r.split(".", 1)[1]].unit for r in system.record]
    lib = library()
    fmus = instantiate(system, fmu_dir)
    sink = None
    try:
        master = Master(fmus, system.fmu_connections())
        master.initialize(0.0, clock.stop, {name: b.fmu_parameters() for name, b in system.blocks.items()})
        obs = Observation.of(system, clock, units)
        samples = Samples(obs, system, master.fmus)
        plan = _Arrays(master, samples, BondEnergies(obs.bonds, system, master, h))  # the observer's own bond taps
        sink = Sink(obs.record, obs.units, clock, csv_path, progress, system.name)
        err = (_I * 4)()
        try:
            n = 0
            while n <= n_steps:
                n1 = min(n + chunk_steps, n_steps + 1)
                rec = np.empty(((n1 - 1 - n) // every + 1, len(obs.record)))
                n_end = lib.run_chunk(ctypes.byref(plan.plan), n, n1, n_steps, h, every,
                                      rec.ctypes.data_as(_P(_D)), err)
                # rows of [n, n_end); a failed doStep at n_end comes after row n_end was recorded,
                # as in the Python master, whose observers read before the FMUs step
                last = n_end if (n_end < n1 and err[0] == E_STEP) else n_end - 1
                sink.add(rec[:(last - n) // every + 1 if last >= n else 0], n)
                if n_end < n1:
                    raise plan.failure(tuple(err), n_end * h, samples)
                sink.advanced(n, n_end)
                n = n_end
                if interrupted["signal"] is not None:
                    raise KeyboardInterrupt
        except KeyboardInterrupt:
            plan.bond_energies()
            raise sink.interrupted(_meta(plan, h)) from None
        except StepFailed as e:
            plan.bond_energies()
            raise sink.failed(system, e, _meta(plan, h)) from None
    finally:
        if sink is not None:
            sink.close()
        for f in fmus.values():
            f.free()
    plan.bond_energies()
    return sink.results(with_unknown(_meta(plan, h), system))


def _meta(plan, h):
    return {"bonds": [b.as_dict() for b in plan.all_bonds], "step": h, "engine": ENGINE}
