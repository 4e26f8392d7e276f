"""Run a System in libcosim (the Open Simulation Platform engine, through libcosimpy).

    results = run_libcosim(system, fmu_dir)

libcosim's fixed-step algorithm steps every FMU, then transfers every
connection: a Jacobi master.  Our force elements carry their flange angles
to the end of each step (components.fmi.slave), so the torques libcosim
reads after doStep belong to t + h.  The result equals our master in the
Jacobi order (run_cosim(..., order="jacobi")) and differs from its default
Gauss-Seidel order by what the two orders differ in (tests/test_libcosim.py
states both).

Times in libcosim are integer nanoseconds: the step must be a whole number
of them.  Connections and initial values go through libcosim's function of each variable's
kind (Real, Integer, Boolean, String), read from the FMUs' modelDescription; a Boolean is
recorded as 0.0 or 1.0.
"""
from __future__ import annotations

import numpy as np

from ..analysis.results import Results
from ..exchange.modeldescription import read

NS = 1_000_000_000


def _ns(seconds):
    n = round(seconds * NS)
    if abs(n - seconds * NS) > 1e-6 * max(1, n):
        raise ValueError(f"{seconds!r} s is not a whole number of nanoseconds, as libcosim needs")
    return n


def run_libcosim(system, fmu_dir, stop=None, ssp=None) -> Results:
    """ssp: an SSP archive of the system (systems.exchange.ssp.export_ssp): libcosim then builds the
    execution from the archive (its FMUs, connections and parameter bindings) instead of from
    the System; the System still says what to record and for how long."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    system.validate(fmu_dir)
    log_output_level(CosimLogLevel.WARNING)
    stop = system.stop if stop is None else stop
    h = _ns(system.step)
    every = max(1, round((system.output_interval or system.step) / system.step))
    n_steps = round(stop / system.step)
    index, vrs = {}, {}
    if ssp is not None:
        ex = CosimExecution.from_ssp_file(str(ssp), step_size=h)
        for name in system.blocks:
            index[name] = ex.slave_index_from_instance_name(name)
            vrs[name] = {v.name.decode() if isinstance(v.name, bytes) else v.name: v.reference
                         for v in ex.slave_variables(index[name])}
        return _observe(ex, system, fmu_dir, index, vrs, n_steps, every)
    ex = CosimExecution.from_step_size(h)
    for name in system.blocks:
        path = str(system.fmu_path(name, fmu_dir))
        index[name] = ex.add_local_slave(CosimLocalSlave(fmu_path=path, instance_name=name))
        if index[name] < 0:
            raise RuntimeError(f"libcosim could not load {path}")
        vrs[name] = {v.name.decode() if isinstance(v.name, bytes) else v.name: v.reference
                     for v in ex.slave_variables(index[name])}
    kinds = {name: {n: v.kind for n, v in read(system.fmu_path(name, fmu_dir)).variables.items()}
             for name in system.blocks}
    for name, b in system.blocks.items():
        for var, v in b.fmu_parameters().items():
            kind = kinds[name][var]
            if kind == "String":
                ok = ex.string_initial_value(index[name], vrs[name][var], str(v))
            elif kind == "Boolean":
                ok = ex.boolean_initial_value(index[name], vrs[name][var], bool(v))
            elif kind == "Integer":
                ok = ex.integer_initial_value(index[name], vrs[name][var], int(v))
            else:
                ok = ex.real_initial_value(index[name], vrs[name][var], float(v))
            if not ok:
                raise RuntimeError(f"libcosim refused the initial value {name}.{var} = {v!r}")
    connect = {"Real": ex.connect_real_variables, "Integer": _connect_integers(ex),
               "Boolean": ex.connect_boolean_variables}
    for c in system.fmu_connections():
        rc = connect[kinds[c.src][c.output]](index[c.src], vrs[c.src][c.output], index[c.dst], vrs[c.dst][c.input])
        if rc is False or (isinstance(rc, int) and rc < 0):
            raise RuntimeError(f"libcosim refused the connection {c}")
    return _observe(ex, system, fmu_dir, index, vrs, n_steps, every)


def _connect_integers(ex):
    """libcosimpy 0.0.6's connect_integer_variables calls a name it never defined (it stores the
    C function as __connect_int_variables): call that C function, cosim_execution_connect_integer_variables."""
    c_function = getattr(ex, "_CosimExecution__connect_int_variables", None)
    if c_function is None:
        return ex.connect_integer_variables
    return lambda *args: c_function(ex._CosimExecution__ptr, *args)


def _observe(ex, system, fmu_dir, index, vrs, n_steps, every):
    from libcosimpy.CosimObserver import CosimObserver

    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    names = list(system.record)
    from libcosimpy.CosimEnums import CosimVariableType

    def kind(block, var):  # Integer outputs (a mesh's side, its contact counts) are read as integers
        for v in ex.slave_variables(index[block]):
            if (v.name.decode() if isinstance(v.name, bytes) else v.name) == var:
                for k in ("INTEGER", "BOOLEAN"):
                    t = getattr(CosimVariableType, k)
                    if v.type == t.value or v.type == t:
                        return k
        return "REAL"

    refs = []
    for r in names:
        block, port = r.split(".", 1)
        var = system.blocks[block].variable(port)
        refs.append((index[block], vrs[block][var], kind(block, var)))
    units = {r: system.ports(r.split(".")[0], fmu_dir)[r.split(".")[1]].unit for r in names}
    last = {"REAL": observer.last_real_values, "INTEGER": observer.last_integer_values,
            "BOOLEAN": observer.last_boolean_values}

    def sample():
        return [float(last[k](i, [vr])[0]) for i, vr, k in refs]

    times, rows = [], []
    ex.step(1)  # libcosim initializes on the first step; the sample after it is t = h
    done = 1
    while done <= n_steps:
        if done % every == 0:
            times.append(done * system.step)
            rows.append(sample())
        if done == n_steps:
            break
        ex.step(1)
        done += 1
    arr = np.array(rows)
    return Results(times, {n: arr[:, i] for i, n in enumerate(names)}, units, meta={"engine": "libcosim"})
