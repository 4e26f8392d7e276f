"""Runs FMI calling-sequence cases against the project's FMUs, each case in a forked child (a crash
or a hang ends that child only), and prints one JSON line: [{case, rc, calls, messages}, ...].

    python tests/robustness/fmu_cases.py FMU_DIR CASE [CASE ...]

A case is a name in CASES: a list of FMI calls made with fmpy on one instance; each call's outcome
("ok", "error", or the exception class) is recorded, and the messages the FMU logged.
"""
from __future__ import annotations

import ctypes
import json
import os
import signal
import sys
import tempfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CoSimulation
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy.fmi1 import FMICallException
from fmpy.logging import addLoggerProxy

NAN, INF = float("nan"), float("inf")
MESSAGES: list[str] = []


@fmi2CallbackLoggerTYPE
def _logger(env, instance, status, category, message):
    MESSAGES.append(message.decode(errors="replace"))


_calloc = fmi2CallbackAllocateMemoryTYPE(ctypes.CDLL(None).calloc)
ctypes.CDLL(None).calloc.restype = ctypes.c_void_p
_free = fmi2CallbackFreeMemoryTYPE(ctypes.CDLL(None).free)


def callbacks():
    cb = fmi2CallbackFunctions()
    cb.logger, cb.allocateMemory, cb.freeMemory = _logger, _calloc, _free
    addLoggerProxy(ctypes.byref(cb))  # formats the variadic message before it reaches _logger
    return cb


class Host:
    """One instance of FMU_DIR/<block>.fmu and the outcome of every call made on it."""

    def __init__(self, fmu_dir, block, guid=None, resources=None):
        self.md = read_model_description(os.path.join(fmu_dir, f"{block}.fmu"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(os.path.join(fmu_dir, f"{block}.fmu"))
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=block, instanceName="x")
        self.calls = []
        self.cb = callbacks()
        uri = resources if resources is not None else "file://" + os.path.join(self.dir, "resources")
        self.slave.component = self.slave.fmi2Instantiate(b"x", fmi2CoSimulation, (guid or self.md.guid).encode(),
                                                          uri.encode(), ctypes.byref(self.cb), 0, 1)
        self.calls.append(["instantiate", "ok" if self.slave.component else "null"])

    def __call__(self, function, *args):
        try:
            if args and isinstance(args[0], list) and args[0] and isinstance(args[0][0], str):
                args = ([self.vr[n] for n in args[0]],) + args[1:]  # variable names: their value references
            r = getattr(self.slave, function)(*args)
            self.calls.append([function, "ok", r if isinstance(r, (list, int, float, type(None))) else str(r)])
        except FMICallException as e:
            self.calls.append([function, {1: "warning", 2: "discard", 3: "error", 4: "fatal"}.get(e.status, e.status)])
        return self

    def init(self, **params):
        self("setupExperiment", None, 0.0)("enterInitializationMode")
        for k, v in params.items():
            kind = {str: "setString", int: "setInteger"}.get(type(v), "setReal")
            self(kind, [k], [v])
        return self("exitInitializationMode")


def _vr(h, *names):
    return [h.vr[n] for n in names]


def after_init(block="Inertia", **params):
    return lambda d: Host(d, block).init(**params)


CASES = {
    # the calling sequence (FMI 2.0 section 4.2.4)
    "exit_without_enter": lambda d: Host(d, "Inertia")("exitInitializationMode")("getReal", _vr0(d)),
    "enter_twice": lambda d: Host(d, "Inertia")("enterInitializationMode")("enterInitializationMode"),
    "step_before_init": lambda d: Host(d, "Inertia")("doStep", 0.0, 1e-5),
    "outputs_before_init": lambda d: _named(Host(d, "Inertia"), "getReal", ["phi"]),
    "step_after_terminate": lambda d: after_init()(d)("doStep", 0.0, 1e-5)("terminate")("doStep", 1e-5, 1e-5),
    "terminate_twice": lambda d: after_init()(d)("terminate")("terminate"),
    "setup_after_init": lambda d: after_init()(d)("setupExperiment", None, 1.0),
    # value references
    "get_unknown_vr": lambda d: after_init()(d)("getReal", [99999]),
    "set_unknown_vr": lambda d: after_init()(d)("setReal", [99999], [1.0]),
    "get_integer_of_real": lambda d: after_init()(d)("getInteger", ["J"]),
    "set_output": lambda d: after_init()(d)("setReal", ["phi"], [1.0]),
    # fixed parameters after initialization
    "set_J_after_init": lambda d: _then_get(after_init()(d)("setReal", ["J"], [2.0])),
    "set_k_table_after_init": lambda d: _then_get(after_init("GearMesh", k_model=4, k_table="1e8, 2e8")(d)(
        "setString", ["k_table"], ["1e8, 3e8"]), "tau_a"),
    "set_k_model_after_init": lambda d: _then_get(after_init("GearMesh")(d)("setInteger", ["k_model"], [1]), "tau_a"),
    "set_J_in_init_mode": lambda d: Host(d, "Inertia").init(J=2.0)("getReal", ["J"]),
    # step sizes
    "step_zero": lambda d: _then_get(after_init()(d)("doStep", 0.0, 0.0)),
    "step_negative": lambda d: _then_get(after_init()(d)("doStep", 0.0, -1e-5)),
    "step_nan": lambda d: _then_get(after_init()(d)("doStep", 0.0, NAN)),
    "step_inf": lambda d: _then_get(after_init()(d)("doStep", 0.0, INF)),
    "time_nan": lambda d: _then_get(after_init()(d)("doStep", NAN, 1e-5)),
    # non-finite inputs: refused, then no stale outputs and no step
    "nan_input": lambda d: _then_get(after_init("SpringDamper", c=1e3)(d)("getReal", ["tau_a"])(
        "setReal", ["phi_a"], [NAN]), "tau_a")("doStep", 0.0, 1e-5),
    "inf_input": lambda d: _then_get(after_init("GearMesh")(d)("setReal", ["w_a"], [-INF]), "tau_a"),
    "reset_after_error": lambda d: after_init()(d)("setReal", ["J"], [2.0])("reset")(
        "setupExperiment", None, 0.0)("enterInitializationMode")("exitInitializationMode")("getReal", ["phi", "J"]),
    # bad parameters with a named cause
    "tip_below_base": lambda d: Host(d, "GearMesh").init(rb_a=0.05, ra_a=0.04, k_back=1),
    "k_table_underscore": lambda d: Host(d, "GearMesh").init(k_model=4, k_table="1e8, 1_0e8"),
    # instantiation
    "wrong_guid": lambda d: Host(d, "Inertia", guid="{00000000-0000-0000-0000-000000000000}"),
    "uri_bad_hex": lambda d: Host(d, "Inertia", resources="file:///tmp/a%zzb/resources"),
    "uri_nul": lambda d: Host(d, "Inertia", resources="file:///tmp/a%00b/resources"),
    "uri_trailing_percent": lambda d: Host(d, "Inertia", resources="file:///tmp/resources%"),
    "uri_other_scheme": lambda d: Host(d, "Inertia", resources="http://localhost/resources"),
    "uri_encoded_ok": lambda d: _encoded(d),
    "uri_too_long": lambda d: Host(d, "Inertia", resources="file:///tmp/" + "a/" * 2100 + "resources"),
    "uri_non_utf8": lambda d: _non_utf8(d),
    # a host that breaks the lifetime rules: refused, not a crash (docs/native.md, docs/portability.md)
    "free_twice": lambda d: _free_component(after_init()(d), 2),
    "call_after_free": lambda d: _free_component(after_init()(d), 1)("doStep", 0.0, 1e-5)("getReal", ["phi"]),
}


def _free_component(h, times):
    """fmi2FreeInstance `times` times on one component, straight through the function pointer."""
    for _ in range(times):
        h.slave.fmi2FreeInstance(h.slave.component)
        h.calls.append(["fmi2FreeInstance", "ok"])
    return h


def _vr0(d):
    return [0]


def _named(h, function, names):
    return h(function, [h.vr[n] for n in names])


def _then_get(h, name="phi"):
    """After a refused call: a getReal must not answer with fmi2OK."""
    return h("getReal", [h.vr[name]])


def _encoded(d):
    """A resources folder whose name needs %-encoding (a space and a %): decoded right, it runs."""
    from urllib.parse import quote

    odd = os.path.join(extract(os.path.join(d, "Inertia.fmu")), "a b%c")
    os.rename(os.path.join(os.path.dirname(odd), "resources"), odd)
    return Host(d, "Inertia", resources="file://" + quote(odd)).init()("doStep", 0.0, 1e-5)("getReal", ["phi"])


def _non_utf8(d):
    """A resources folder whose name is not UTF-8 (a Latin-1 e-acute, byte 0xE9): POSIX paths are
    bytes, so the FMU must find its files by these bytes and run."""
    from urllib.parse import quote_from_bytes

    base = os.fsencode(extract(os.path.join(d, "Inertia.fmu")))
    odd = base + b"/caf\xe9"
    os.rename(base + b"/resources", odd)
    return Host(d, "Inertia", resources="file://" + quote_from_bytes(odd)).init()("doStep", 0.0, 1e-5)(
        "getReal", ["phi"])


def run_case(fmu_dir, name, out):
    signal.alarm(60)  # a hang ends the child
    MESSAGES.clear()
    h = CASES[name](fmu_dir)
    with open(out, "w") as f:
        json.dump({"calls": h.calls, "messages": list(MESSAGES)}, f)


def main(fmu_dir, names):
    results = []
    tmp = tempfile.mkdtemp(prefix="fmucases_")
    for i, name in enumerate(names):
        out = os.path.join(tmp, f"{i}.json")
        pid = os.fork()
        if pid == 0:
            code = 0
            try:
                run_case(fmu_dir, name, out)
            except BaseException as e:  # the case's own failure, reported as such
                with open(out, "w") as f:
                    json.dump({"calls": [], "messages": list(MESSAGES), "exception": f"{type(e).__name__}: {e}"}, f)
            finally:
                sys.stdout.flush()
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        r = json.load(open(out)) if os.path.exists(out) else {"calls": [], "messages": []}
        r.update(case=name, rc=os.waitstatus_to_exitcode(status))
        results.append(r)
    print(json.dumps(results))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
