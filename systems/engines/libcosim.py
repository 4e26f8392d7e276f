"""Run a System in libcosim (the Open Simulation Platform engine, through libcosimpy).

    results = run_libcosim(system, fmu_dir)

libcosim's fixed-step algorithm steps every FMU, then transfers every
connection: a Jacobi master.  Our force elements carry their flange angles
to the end of each step (components.fmi.slave), so the torques libcosim
reads after doStep belong to t + h.  The result equals our master in the
Jacobi order (run_cosim(..., order="jacobi")) and differs from its default
Gauss-Seidel order by what the two orders differ in (tests/engines/test_libcosim.py
states both).

Times in libcosim are integer nanoseconds: the step must be a whole number
of them.

libcosim runs in a child process (python -m systems.engines.libcosim), which streams its rows
into results.csv/.npy as they come: an error libcosim does not catch (a cosim::error at
initialization ends in std::terminate, SIGABRT) then ends the child, not the caller, and arrives
as a RunFailed naming it, with the rows before kept.  A step libcosim reports as failed, or a
recorded value that is not finite, stops the run (libcosim itself would go on with the FMUs'
last values).  SIGINT/SIGTERM go to the child, which stops at its current step and keeps its
rows.  Parameters are set by the type of the FMU's own variable (2 for a Real is 2.0), and
connections go through libcosim's function of each variable's kind (Real, Integer, Boolean); a
Boolean is recorded as 0.0 or 1.0.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from components.errors import RunError

from systems.results import Results
from systems.engines.observation import Observation
from systems.engines.protocol import INTERRUPTS, Clock, RunInterrupted, Sink, deferred_interrupts, stopped

NS = 1_000_000_000
ENGINE = "libcosim"
FLUSH = 1000  # rows per block written to the files


def _ns(seconds):
    n = round(seconds * NS)
    if abs(n - seconds * NS) > 1e-6 * max(1, n):
        raise ValueError(f"{seconds!r} s is not a whole number of nanoseconds, as libcosim needs")
    return n


def run_libcosim(system, fmu_dir, stop=None, ssp=None, csv_path=None) -> Results:
    """ssp: an SSP archive of the system (systems.exchange.ssp.export_ssp): libcosim then builds the
    execution from the archive (its FMUs, connections and parameter bindings) instead of from
    the System; the System still says what to record and for how long."""
    system.validate(fmu_dir)
    _ns(system.step)
    with tempfile.TemporaryDirectory(prefix="libcosim-") as tmp:
        tmp = Path(tmp)
        copy = system.copy()
        for name, b in copy.blocks.items():  # the child reads the system without its base folder
            if b.fmu is not None:
                b.fmu = str(Path(system.fmu_path(name, fmu_dir)).resolve())
        copy.to_toml(tmp / "system.toml")
        csv = Path(csv_path).resolve() if csv_path else tmp / "results.csv"
        spec = {"system": str(tmp / "system.toml"), "fmu_dir": str(Path(fmu_dir).resolve()),
                "stop": system.stop if stop is None else stop, "ssp": str(ssp) if ssp else None,
                "csv": str(csv), "error": str(tmp / "error.json")}
        (tmp / "spec.json").write_text(json.dumps(spec))
        with open(tmp / "stderr.txt", "w+") as err, deferred_interrupts() as interrupted:
            child = subprocess.Popen([sys.executable, "-m", "systems.engines.libcosim", str(tmp / "spec.json")],
                                     stdin=subprocess.DEVNULL, stderr=err, cwd=Path(__file__).resolve().parents[2])
            sent = None
            while True:
                try:
                    rc = child.wait(timeout=0.2)
                    break
                except subprocess.TimeoutExpired:
                    if interrupted["signal"] is not None and sent is None:
                        sent = interrupted["signal"]
                        child.send_signal(sent)  # the child stops at its step and keeps its rows
            err.seek(0)
            stderr = err.read()
        results = _read(system, csv, fmu_dir)
        error = json.loads((tmp / "error.json").read_text()) if (tmp / "error.json").exists() else None
    if rc == 0 and sent is None:
        return results
    if rc == 130 or sent is not None and rc in (130, -sent):
        raise RunInterrupted(results, csv_path)
    if error is not None:
        message = error["message"]
    else:  # the child died: libcosim's own last words
        how = f"was killed by {signal.Signals(-rc).name}" if rc < 0 else f"exited with {rc}"
        lines = [ln for ln in stderr.splitlines() if ln.strip()]
        told = [ln for ln in lines if "error" in ln.lower() or "what()" in ln] or lines
        message = f"libcosim {how}" + (f": {' | '.join(told[-3:])}" if told else "")
    raise stopped(system, message, results, csv_path)


def _read(system, csv, fmu_dir) -> Results:
    names = list(system.record)
    units = {r: system.ports(r.split(".")[0], fmu_dir)[r.split(".")[1]].unit for r in names}
    npy = Path(csv).with_suffix(".npy")
    try:  # a child that died before its first block leaves the .npy without a header
        arr = np.load(npy).reshape(-1, len(names) + 1)
    except (OSError, ValueError, EOFError):
        arr = np.zeros((0, len(names) + 1))
    return Results(arr[:, 0], {n: arr[:, i + 1] for i, n in enumerate(names)}, units, meta={"engine": ENGINE})


# -- the child ------------------------------------------------------------------------------------
class _Stop(RunError):
    """The child's own reason to stop, written to error.json for the parent's RunFailed."""


def _typed(kind, block, var, value):
    """A parameter as the FMU's variable takes it: Real 2 is 2.0, Integer 2.0 is 2, 2.5 refused."""
    from libcosimpy.CosimEnums import CosimVariableType as T

    kind = T(kind)
    if kind == T.STRING:
        return str(value)
    if isinstance(value, str) or (kind != T.BOOLEAN and isinstance(value, bool)):
        raise _Stop(f"parameter {block}.{var} = {value!r}: the FMU's variable is {kind.name.lower()}")
    if kind == T.REAL:
        return float(value)
    if kind == T.BOOLEAN:
        return bool(value)
    if not float(value).is_integer():
        raise _Stop(f"parameter {block}.{var} = {value!r}: the FMU's variable is an integer")
    return int(value)


def _execution(system, fmu_dir, ssp):
    from libcosimpy.CosimEnums import CosimVariableType as T
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    h = _ns(system.step)
    index, variables = {}, {}
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=h) if ssp else CosimExecution.from_step_size(h)
    for name in system.blocks:
        if ssp:
            index[name] = ex.slave_index_from_instance_name(name)
        else:
            path = str(system.fmu_path(name, fmu_dir))
            index[name] = ex.add_local_slave(CosimLocalSlave(fmu_path=path, instance_name=name))
            if index[name] < 0:
                raise _Stop(f"libcosim could not load {path}")
        variables[name] = {(v.name.decode() if isinstance(v.name, bytes) else v.name): v
                           for v in ex.slave_variables(index[name])}
    if ssp:
        return ex, index, variables
    setters = {T.REAL: ex.real_initial_value, T.INTEGER: ex.integer_initial_value,
               T.STRING: ex.string_initial_value, T.BOOLEAN: ex.boolean_initial_value}
    for name, b in system.blocks.items():
        for var, value in b.fmu_parameters().items():
            v = variables[name][var]
            if not setters[T(v.type)](index[name], v.reference, _typed(v.type, name, var, value)):
                raise _Stop(f"libcosim refused the initial value {name}.{var} = {value!r}")
    connect = {T.REAL: ex.connect_real_variables, T.INTEGER: _connect_integers(ex),
               T.BOOLEAN: ex.connect_boolean_variables}
    for c in system.fmu_connections():
        src = variables[c.src][c.output]
        rc = connect[T(src.type)](index[c.src], src.reference, index[c.dst], variables[c.dst][c.input].reference)
        if rc is False or (isinstance(rc, int) and rc < 0):
            raise _Stop(f"libcosim refused the connection {c}")
    return ex, index, variables


def _connect_integers(ex):
    """libcosimpy 0.0.6's connect_integer_variables calls a name it never defined (it stores the
    C function as __connect_int_variables): call that C function, cosim_execution_connect_integer_variables."""
    c_function = getattr(ex, "_CosimExecution__connect_int_variables", None)
    if c_function is None:
        return ex.connect_integer_variables
    return lambda *args: c_function(ex._CosimExecution__ptr, *args)


def _one_line(message):
    """libcosim's message without the FMU's traceback: its first line and the exception's."""
    lines = [ln.strip() for ln in message.strip().splitlines() if ln.strip()]
    if len(lines) <= 1:
        return lines[0] if lines else "no message"
    return f"{lines[0].split('Traceback')[0].strip()} {lines[-1]}"


def _simulate(system, fmu_dir, obs, clock, ssp, rows, interrupted):
    from libcosimpy.CosimEnums import CosimVariableType as T
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy._internal import get_last_error_message

    ex, index, variables = _execution(system, fmu_dir, ssp)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    refs = []
    for r in obs.record:
        block, port = r.split(".", 1)
        v = variables[block][system.blocks[block].variable(port)]
        refs.append((index[block], v.reference, T(v.type)))
    # Integer outputs (a mesh's side, its contact counts) are read as integers, Booleans as 0/1
    last = {T.REAL: observer.last_real_values, T.INTEGER: observer.last_integer_values,
            T.BOOLEAN: observer.last_boolean_values}

    def sample():
        return [float(last[kind](i, [vr])[0]) for i, vr, kind in refs]

    h, n_steps, every = clock.h, clock.n_steps, obs.every
    buf, n0 = [], None

    def flush():
        nonlocal buf, n0
        if buf:
            rows.add(np.array(buf), n0)
        buf, n0 = [], None

    try:
        done = 0
        while done < n_steps:  # libcosim initializes on the first step; the first sample is t = h
            if interrupted["signal"] is not None:
                return 130
            if not ex.step(1):
                raise _Stop(f"libcosim: the step from t = {done * h:.9g} s failed: "
                            f"{_one_line(get_last_error_message())}")
            done += 1
            if done % every == 0:
                row = sample()
                bad = [r for r, x in zip(obs.record, row) if not math.isfinite(x)] if obs.finite else []
                if bad:
                    raise _Stop(f"{bad[0]} = {row[obs.record.index(bad[0])]} at t = {done * h:.9g} s "
                                f"(not finite)")
                if n0 is None:
                    n0 = done
                buf.append(row)
                if len(buf) >= FLUSH:
                    flush()
    finally:
        flush()
    return 0


def _child(spec_path):
    from systems.model import System
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    spec = json.loads(Path(spec_path).read_text())
    flag = {"signal": None}

    def handler(signum, frame):
        flag["signal"] = signum

    for s in INTERRUPTS:
        signal.signal(s, handler)
    log_output_level(CosimLogLevel.WARNING)
    system = System.from_toml(spec["system"])
    units = [system.ports(r.split(".", 1)[0], spec["fmu_dir"])[r.split(".", 1)[1]].unit for r in system.record]
    clock = Clock.of(system, spec["stop"])
    obs = Observation.of(system, clock, units)
    rows = Sink(obs.record, obs.units, clock, spec["csv"])
    try:
        code = _simulate(system, spec["fmu_dir"], obs, clock, spec["ssp"], rows, flag)
    except _Stop as e:
        Path(spec["error"]).write_text(json.dumps({"message": str(e)}))
        code = 1
    finally:
        rows.close()
    return code


if __name__ == "__main__":
    os._exit(_child(sys.argv[1]) if len(sys.argv) == 2 else 2)
