"""The one generic PythonFMU wrapper: a BlockSpec becomes an Fmi2Slave.

Each FMU's script is two lines (see build.py): a subclass naming its spec.
The wrapper owns no physics.  It stores parameters and inputs, builds the
physics object at exitInitializationMode (where a bad parameter becomes
fmi2Error plus a log message naming block, parameter, value and range),
evaluates outputs lazily after inputs change (so force elements are direct
feedthrough: set phi/w, get tau at the same communication point), and
hands doStep to the physics.

The Real inputs and the outputs live in memory shared with our FMU binary
(native/pyfmu.c), with flags saying which outputs are evaluated and whether
the instance is stepping: there fmi2SetReal of inputs and fmi2GetReal of
evaluated outputs need no Python call, and a node's doStep evaluates its
angle and speed for the read that follows it.  The Python methods below stay
the reference for every call; the binary answers alone only where they would
answer fmi2OK with the same numbers.

modelDescription.xml is completed from the declarations: units with SI base
exponents, min/max, descriptions, a default experiment and the
InitialUnknowns that PythonFMU leaves out.
"""
from __future__ import annotations

import hashlib
import json
import marshal
import math
import os
import struct
import traceback
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from ..errors import RunError
from ..kernel import keep_update
from ..ports import INPUT, OUTPUT, PARAMETER, BlockSpec
from ..units import BASE_ORDER, DISPLAY, UNITS


_NOWHERE = (None, None)

# The slave's real inputs and outputs live in one bytearray that the FMU's binary
# (native/pyfmu.c) reads and writes directly, so that in the stepping state fmi2SetReal of inputs
# and fmi2GetReal of outputs already evaluated make no Python call.  Its layout, which pyfmu.c
# repeats: SHARED_HEAD bytes of flags, then the inputs, then the outputs, native doubles.
# Y_ALL: every output is evaluated at the current time and inputs (the tuple self._y and the
# doubles agree); Y_STATE: the outputs that depend on no input (depends=()) are; STEPPING: the
# instance is in the stepping state (where the binary may answer by itself).
SHARED_HEAD = 8
STEPPING_FLAG, Y_ALL, Y_STATE = 0, 1, 2
# the kinds of Real value references the binary is told about (any other goes to get_real/set_real)
VR_INPUT, VR_STATE_OUTPUT, VR_OUTPUT = 1, 2, 3

# The FMI 2.0 co-simulation states (FMI 2.0 section 4.2.4, Fig. 8); ERROR is where every
# fmi2Error leaves the instance: from there only fmi2Reset and fmi2FreeInstance are allowed, so
# that no call after an error returns stale values with fmi2OK.
INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED, ERROR = (
    "instantiated", "initialization mode", "slave initialized", "terminated", "error")


def unit_definitions(units) -> Element:
    """<UnitDefinitions> of these units: SI base exponents, and the display unit tools show."""
    unit_defs = Element("UnitDefinitions")
    for u in sorted(units):
        base = {k: str(e) for k, e in sorted(UNITS[u].items(), key=lambda kv: BASE_ORDER.index(kv[0]))}
        unit = SubElement(unit_defs, "Unit", {"name": u})
        SubElement(unit, "BaseUnit", base)
        if u in DISPLAY:  # values stay SI; tools show them in this unit
            SubElement(unit, "DisplayUnit", {"name": DISPLAY[u][0], "factor": repr(DISPLAY[u][1])})
    return unit_defs


START_VALUES = "start_values.json"


def start_values(resources, spec) -> dict:
    """The parameter values a packager wrote into this copy of the FMU (resources/start_values.json,
    beside the same start values in its modelDescription): systems.exchange.ssp gives each SSP
    component such a copy, so that a tool which ignores the SSP's parameter bindings (fmpy's
    simulate_ssp) still runs the system's values.  Absent in the FMUs the build writes."""
    if not resources:
        return {}
    try:
        with open(os.path.join(resources, START_VALUES), "rb") as f:
            data = json.load(f)
    except FileNotFoundError:
        return {}
    known = {v.name for v in spec.parameters}
    return {k: v for k, v in data.items() if k in known}


class FmuCallError(RunError):
    """An FMI call refused with fmi2Error; its message is already in the host's log (the binary,
    native/pyfmu.c, sees _pyfmu_logged and adds no traceback)."""

    _pyfmu_logged = True


class BlockSlave(Fmi2Slave):
    spec: BlockSpec = None  # set by the generated subclass

    author = "backlash-fmu"
    license = "MIT"
    version = "0.1.0"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        spec = self.spec
        self.description = spec.description
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=spec.stop_time, step_size=spec.step_size)
        self._params = spec.defaults()
        self._params.update(start_values(self.resources, spec))
        n_in, n_out = len(spec.inputs), len(spec.outputs)
        self._mem = bytearray(SHARED_HEAD + 8 * (n_in + n_out))
        view = memoryview(self._mem)
        self._flags = view[:SHARED_HEAD]
        self._u = view[SHARED_HEAD:SHARED_HEAD + 8 * n_in].cast("d")  # the inputs, in spec order
        for i, v in enumerate(spec.inputs):
            self._u[i] = v.start
        self._inputs = struct.Struct(f"={n_in}d").unpack_from  # (mem, SHARED_HEAD) -> the inputs as a tuple
        self._put_outputs = struct.Struct(f"={n_out}d").pack_into
        self._y_at = SHARED_HEAD + 8 * n_in
        self._y = None  # the outputs as the block returned them, valid while self._flags[Y_ALL]
        self._t = 0.0
        self._block = None
        self._enter(INSTANTIATED)
        self._error = ""
        self._out_index = {}
        for v in spec.variables:
            self._register(v)
        names = [v.name for v in spec.inputs]
        # value reference -> (0 parameter | 1 input | 2 output, name or index), for the Real calls
        kinds = {v.name: v for v in spec.variables}
        self._decl = {vr: kinds[var.name] for vr, var in self.vars.items()}
        self._real_at = {}
        for vr, decl in self._decl.items():
            if decl.type != "Real":
                continue
            if decl.kind == PARAMETER:
                self._real_at[vr] = (0, decl.name)
            elif decl.kind == INPUT:
                self._real_at[vr] = (1, names.index(decl.name))
            else:
                self._real_at[vr] = (2, self._out_index[decl.name])
        # (phi index, w index) of each flange whose angle and speed come in as inputs
        self._flanges = spec.flanges
        # A node's angle and speed (and a block's outputs that are all states) are read by a
        # Gauss-Seidel master right after doStep, before any input is set: doStep evaluates them
        # then, so that the read needs no call into Python.
        real_out = [v for v in spec.outputs if v.type == "Real"]
        self._eager = bool(real_out) and (spec.node is not None or all(v.depends == () for v in real_out))
        # the places in the outputs of those whose changes are the block's events (ports.Var.event),
        # where an FMI 3.0 doStep allowed to return early stops (_pyfmu_step_to_event)
        self._events = tuple(self._out_index[v.name] for v in spec.outputs if v.event)

    def _pyfmu_shared(self):
        """For the binary, once per instance: (the shared bytearray, offset of the inputs, offset
        of the outputs, {value reference: (VR_* kind, index)} of the Real inputs and outputs,
        whether a doStep at outputs just evaluated may be done by the binary, the flanges).

        That doStep changes nothing but the clock and the flange angles when the block has no
        memory (its update is keep_update: Block.step then only reads the evaluation it has
        cached) and evaluates nothing for the next read (not eager): the binary carries
        phi += w h in the shared inputs itself and sets self._t = t + h before its next call
        into this slave, the same arithmetic as do_step."""
        table = {}
        for vr, (kind, key) in self._real_at.items():
            if kind == 1:
                table[vr] = (VR_INPUT, key)
            elif kind == 2:
                state = self.spec.outputs[key].depends == ()
                table[vr] = (VR_STATE_OUTPUT if state else VR_OUTPUT, key)
        defer = self.spec.kernel.update is keep_update and not self._eager
        return self._mem, SHARED_HEAD, self._y_at, table, defer, tuple(self._flanges)

    def _enter(self, state):
        self._state = state
        self._flags[STEPPING_FLAG] = state is STEPPING

    def _stale(self):
        """Inputs or parameters changed, or the block's memory moved: no output is known."""
        self._flags[Y_ALL] = self._flags[Y_STATE] = 0

    # -- the state machine -----------------------------------------------------------
    def _fail(self, call, msg):
        """fmi2Error: log the message (block, instance, call), enter the error state, raise."""
        if self._state != ERROR:
            self._error = f"{call}: {msg}"
        self._enter(ERROR)
        self._stale()
        text = f"{self.spec.name} '{self.instance_name}': {call}: {msg}"
        self.log(text, Fmi2Status.error)
        raise FmuCallError(text)

    def _require(self, call, *states):
        if self._state in states:
            return
        if self._state == ERROR:
            self._fail(call, f"not allowed after an error (the first: {self._error}); "
                             "only fmi2Reset or fmi2FreeInstance may follow")
        self._fail(call, f"not allowed in the state '{self._state}' (FMI 2.0 allows it in: {', '.join(states)})")

    def _variable(self, call, vr, type_):
        decl = self._decl.get(vr)
        if decl is None:
            self._fail(call, f"no variable with value reference {vr} (this FMU has {min(self._decl)}..{max(self._decl)})")
        if decl.type != type_:
            self._fail(call, f"value reference {vr} is {decl.name}, a {decl.type} variable, not {type_}")
        return decl

    def _may_set(self, call, decl, value):
        """The FMI 2.0 rules for setting a variable in the current state, and finite Reals only."""
        if decl.kind == OUTPUT:
            self._fail(call, f"{decl.name} is an output; outputs cannot be set (value {value!r} refused)")
        if self._state == STEPPING and decl.kind == PARAMETER:
            self._fail(call, f"parameter {decl.name} is fixed (variability 'fixed'): it cannot change after "
                             f"initialization; value {value!r} refused (set it before fmi2ExitInitializationMode)")
        if decl.kind == INPUT and decl.type == "Real" and not math.isfinite(value):
            # a parameter's range (finite included) is checked with the others at
            # fmi2ExitInitializationMode; an input would be committed by the next doStep
            self._fail(call, f"input {decl.name} = {value!r} is not finite; allowed: a finite number ({decl.unit})")

    # -- variables -----------------------------------------------------------------
    def _register(self, v):
        cls = {"Integer": Integer, "String": String}.get(v.type, Real)
        if v.kind == PARAMETER:
            name = v.name
            var = cls(name, start=v.start, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                      initial=Fmi2Initial.exact, description=v.description,
                      getter=lambda n=name: self._params[n], setter=lambda x, n=name: self._set_param(n, x))
        elif v.kind == INPUT:
            i = len([w for w in self.vars.values() if w.causality == Fmi2Causality.input])
            var = cls(v.name, start=v.start, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                      description=v.description, getter=lambda i=i: self._u[i], setter=lambda x, i=i: self._set_input(i, x))
        else:
            j = len(self._out_index)
            self._out_index[v.name] = j
            variability = Fmi2Variability.discrete if v.type == "Integer" else Fmi2Variability.continuous
            var = cls(v.name, causality=Fmi2Causality.output, variability=variability, initial=Fmi2Initial.calculated,
                      description=v.description, getter=lambda j=j: self._output(j))
        self.register_variable(var, nested=False)

    def _set_param(self, name, value):
        self._params[name] = value
        self._block = None  # rebuilt (and checked) at exitInitializationMode
        self._stale()

    def _set_input(self, i, value):
        self._u[i] = value
        self._stale()

    def _output(self, j=0, call="fmi2GetReal"):
        if not self._flags[Y_ALL]:
            if self._state == INSTANTIATED:
                self._fail(call, "outputs are known from fmi2EnterInitializationMode on")
            u = self._inputs(self._mem, SHARED_HEAD)
            try:
                if self._block is None:
                    self._block = self.spec.build(**self._params)
                y = self._block.outputs(self._t, u)
            except Exception as e:  # a bad parameter (in initialization mode) or a kernel that cannot evaluate
                self._fail(call, f"outputs at t = {self._t:.9g} s with inputs "
                                 f"{dict(zip((v.name for v in self.spec.inputs), self._u))}: {e}")
            total = sum(y)  # not finite if any output is not (and, rarely, if finite ones overflow)
            for name, value in zip(self._out_index, y) if total - total != 0.0 else ():
                if not math.isfinite(value):
                    why = self._block.explain(self._t, u)
                    self._fail(call, f"output {name} = {value} at t = {self._t:.9g} s "
                               + (f"({why})" if why else
                                  f"(inputs {dict(zip((v.name for v in self.spec.inputs), self._u))})"))
            self._keep(y)
        return self._y[j]

    def _keep(self, y):
        self._y = y
        self._put_outputs(self._mem, self._y_at, *y)
        self._flags[Y_ALL] = self._flags[Y_STATE] = 1

    # the binary's fmi2GetReal of outputs not yet evaluated: evaluate them (or fail as get_real)
    _pyfmu_fill = _output

    def get_real(self, vrs):
        """PythonFMU's get_real without a getter call per variable: outputs from one evaluation."""
        if self._state is not STEPPING:
            self._require("fmi2GetReal", INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED)
        at, out = self._real_at, []
        for vr in vrs:
            try:
                kind, key = at[vr]
            except KeyError:
                self._variable("fmi2GetReal", vr, "Real")
            if kind == 2:
                if not self._flags[Y_ALL]:
                    self._output(0)
                out.append(self._y[key])
            elif kind == 1:
                out.append(float(self._u[key]))
            else:
                out.append(float(self._params[key]))
        return out

    def set_real(self, vrs, values):
        if self._state is not STEPPING:
            self._require("fmi2SetReal", INSTANTIATED, INITIALIZATION, STEPPING)
        at, u = self._real_at, self._u
        for vr, value in zip(vrs, values):
            kind, key = at.get(vr, _NOWHERE)
            if kind == 1 and value - value == 0.0:  # a finite input (inf - inf and nan - nan are nan)
                u[key] = value
                continue
            # anything else is checked; a refusal leaves the instance in the error state, where the
            # values stored before it can no longer be read
            self._may_set("fmi2SetReal", self._variable("fmi2SetReal", vr, "Real"), value)
            self._set_param(key, value)
        self._stale()

    def _get(self, call, type_, vrs, convert):
        self._require(call, INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED)
        out = []
        for vr in vrs:
            decl = self._variable(call, vr, type_)
            if decl.kind == OUTPUT:
                out.append(convert(self._output(self._out_index[decl.name], call)))
            else:
                out.append(convert(self.vars[vr].getter()))
        return out

    def _set(self, call, type_, vrs, values, accept):
        self._require(call, INSTANTIATED, INITIALIZATION, STEPPING)
        pairs = list(zip(vrs, values))
        for vr, value in pairs:
            decl = self._variable(call, vr, type_)
            self._may_set(call, decl, value)
            why = accept(decl, value)
            if why:
                self._fail(call, f"parameter {decl.name} = {value!r} refused: {why}")
        for vr, value in pairs:
            self.vars[vr].setter(value)

    def get_integer(self, vrs):
        return self._get("fmi2GetInteger", "Integer", vrs, int)

    def get_string(self, vrs):
        return self._get("fmi2GetString", "String", vrs, str)

    def get_boolean(self, vrs):
        self._require("fmi2GetBoolean", INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED)
        for vr in vrs:
            self._variable("fmi2GetBoolean", vr, "Boolean")
        return []

    def set_integer(self, vrs, values):
        self._set("fmi2SetInteger", "Integer", vrs, values, lambda decl, v: None)

    def set_string(self, vrs, values):
        self._set("fmi2SetString", "String", vrs, values,
                  lambda decl, v: None if "\0" not in v else "a NUL character")

    def set_boolean(self, vrs, values):
        self._require("fmi2SetBoolean", INSTANTIATED, INITIALIZATION, STEPPING)
        for vr in vrs:
            self._variable("fmi2SetBoolean", vr, "Boolean")

    # -- FMI calls -------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._require("fmi2SetupExperiment", INSTANTIATED)
        for name, value in (("startTime", start_time), ("stopTime", stop_time), ("tolerance", tolerance)):
            if value is not None and not math.isfinite(value):
                self._fail("fmi2SetupExperiment", f"{name} = {value!r} is not finite")
        if stop_time is not None and stop_time < start_time:
            self._fail("fmi2SetupExperiment", f"stopTime = {stop_time!r} is before startTime = {start_time!r}")
        self._t = start_time

    def enter_initialization_mode(self):
        self._require("fmi2EnterInitializationMode", INSTANTIATED)
        self._enter(INITIALIZATION)

    def exit_initialization_mode(self):
        self._require("fmi2ExitInitializationMode", INITIALIZATION)
        try:
            self._block = self.spec.build(**self._params)
        except Exception as e:  # a bad parameter: the message says which and why
            self._enter(ERROR)
            self._error = f"fmi2ExitInitializationMode: {e}"
            self.log(f"{self.spec.name} '{self.instance_name}': {e}", Fmi2Status.error)
            raise FmuCallError(str(e)) from None
        self._stale()
        self._enter(STEPPING)

    def terminate(self):
        self._require("fmi2Terminate", STEPPING)
        self._enter(TERMINATED)

    def do_step(self, current_time, step_size):
        if self._state is not STEPPING:
            self._require("fmi2DoStep", STEPPING)
        if not (step_size > 0.0 and step_size - step_size == 0.0):  # also refuses nan
            self._fail("fmi2DoStep", f"communicationStepSize = {step_size!r} at t = {current_time!r} s; "
                                     "allowed: a finite number > 0 s")
        if current_time - current_time != 0.0:
            self._fail("fmi2DoStep", f"currentCommunicationPoint = {current_time!r} is not finite")
        mem = self._mem
        u = self._inputs(mem, SHARED_HEAD)
        try:
            # at the FMU's own clock, where the outputs were just evaluated: the host's current_time is
            # the same instant but may differ in the last bit ((n-1) h + h against n h), which would
            # evaluate the block again for nothing (no kernel's update depends on t)
            self._block.step(self._t, step_size, u)
        except Exception as e:
            self._fail("fmi2DoStep", f"the step at t = {current_time:.9g} s with inputs "
                                     f"{dict(zip((v.name for v in self.spec.inputs), self._u))} failed: {e}\n"
                                     + traceback.format_exc())
        self._t = current_time + step_size
        # Carry the flange angles to the end of the step, phi += w h, so that outputs read right
        # after doStep are those of t + h.  A Gauss-Seidel master sets the true phi, w before it
        # reads (and overwrites this); a Jacobi master (libcosim, fmpy's SSP runner) reads right
        # after doStep and would otherwise get torques one step late: a lag that makes a stiff
        # undamped coupling grow by (omega h)^2 / 2 per step.
        if self._flanges:
            v = self._u
            for i, j in self._flanges:
                v[i] += v[j] * step_size
        flags = self._flags
        if self._eager:
            # the outputs at the end of the step, kept if they are finite numbers; otherwise the
            # next fmi2GetReal evaluates again and reports why (the same function of the same
            # state: a failure belongs to the call that reads)
            if self._flanges:  # the inputs as carried
                u = self._inputs(mem, SHARED_HEAD)
            try:
                y = self._block.outputs(self._t, u)
                total = sum(y)  # not finite if any is
                if total - total == 0.0:  # _keep(y), written out: a call fewer per step of every node
                    self._y = y
                    self._put_outputs(mem, self._y_at, *y)
                    flags[Y_ALL] = flags[Y_STATE] = 1
                    return True
            except Exception:
                pass
        flags[Y_ALL] = flags[Y_STATE] = 0
        return True

    # -- FMU state (the binary's fmi2GetFMUstate / fmi2SetFMUstate, native/pyfmu.c) ------------
    # A state is bytes: a SHA-256 of the payload, then the payload in marshal's format (numbers,
    # strings, tuples, lists, dicts: what the block's memory and the slave's clock are made of).
    # The digest comes first so that a corrupt buffer is refused before marshal reads it.
    _STATE_TAG = "backlash-fmu state 1"

    def _pyfmu_get_state(self) -> bytes:
        if self._state == ERROR:
            self._fail("fmi2GetFMUstate", "not allowed after an error; only fmi2Reset or fmi2FreeInstance may follow")
        b = self._block
        memory = None if b is None else (b.S, b._started, b._key, b._y, b._z)
        payload = marshal.dumps((self._STATE_TAG, self.spec.name, self._state, self._t, dict(self._params),
                                 tuple(self._u), bytes(self._flags), self._y, memory))
        return hashlib.sha256(payload).digest() + payload

    def _pyfmu_set_state(self, data: bytes):
        digest, payload = bytes(data[:32]), bytes(data[32:])
        if len(data) < 32 or hashlib.sha256(payload).digest() != digest:
            self._fail("fmi2SetFMUstate", "not an FMU state of this FMU (a corrupt or truncated buffer)")
        tag, block, state, t, params, u, flags, y, memory = marshal.loads(payload)
        if tag != self._STATE_TAG or block != self.spec.name:
            self._fail("fmi2SetFMUstate", f"an FMU state of {block!r}, not of this {self.spec.name} FMU")
        self._params = dict(params)
        self._block = None
        if memory is not None:  # prepared again (deterministic: the same P), then the block's own memory
            self._block = self.spec.build(**self._params)
            b = self._block
            b.S, b._started, b._key, b._y, b._z = memory
        for i, x in enumerate(u):
            self._u[i] = x
        self._t = t
        self._y = y
        if y is not None:
            self._put_outputs(self._mem, self._y_at, *y)
        self._enter(next(x for x in (INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED) if x == state))
        self._flags[Y_ALL], self._flags[Y_STATE] = flags[Y_ALL], flags[Y_STATE]
        self._error = ""
        return True

    # -- FMI 3.0 (the binary's FMI 3.0 layer, native/pyfmu3.c, over the calls above) ---------------
    EVENT_TOL = 1e-9  # of the step: where a located event lies (runtime/bk_fmi3.c's EVENT_TOL)

    def _pyfmu_fmi3(self):
        """For the FMI 3.0 layer, once per instance: (the block's name, the value reference of `time`,
        the next after the block's variables as components.fmi.fmi3 numbers it, how many event
        outputs the block has)."""
        return self.spec.name, len(self.spec.variables), len(self._events)

    def _pyfmu_step_to_event(self, h):
        """The step an FMI 3.0 doStep allowed to return early takes: h, or the first s in (0, h) at
        which an event output differs from its value at the step's start, located by bisection to
        EVENT_TOL h on the far side of the change (so the next step starts in the new state).  The
        block's own kernel is asked, at t + s with the inputs carried there as do_step carries them
        (phi + w s), from the memory the step starts with: no second copy of a contact condition.
        The same search as the native build's (runtime/bk_fmi3.c bk3_step_to_event), number for
        number.  The step's own evaluation at (t, u) stays the block's, so do_step does no second
        one; a change that goes and comes back within one step is not seen.  Anything that cannot
        be evaluated leaves the step whole: do_step then says what is wrong."""
        block = self._block
        if self._state is not STEPPING or block is None or not self._events:
            return h
        t, u = self._t, self._inputs(self._mem, SHARED_HEAD)
        events, flanges = self._events, self._flanges
        evaluate, P = block._evaluate, block.P
        try:
            y = block.outputs(t, u)  # the step's own evaluation (and the kernel's start)
            first = [y[e] for e in events]
            S = block.S

            def changed(s):
                v = list(u)
                for i, j in flanges:
                    v[i] += v[j] * s
                y = evaluate(P, S, t + s, tuple(v))[0]
                return [y[e] for e in events] != first

            lo, hi = 0.0, h
            if changed(h):
                while hi - lo > self.EVENT_TOL * h:
                    mid = 0.5 * (lo + hi)
                    if changed(mid):
                        hi = mid
                    else:
                        lo = mid
            return hi
        except Exception:
            return h

    # -- modelDescription -----------------------------------------------------------
    def to_xml(self, model_options=dict()) -> Element:
        root = super().to_xml(model_options)
        spec = self.spec
        cs = root.find("CoSimulation")
        cs.set("canGetAndSetFMUstate", "true")  # _pyfmu_get_state / _pyfmu_set_state, through native/pyfmu.c
        cs.set("canSerializeFMUstate", "true")
        unit_defs = unit_definitions({v.unit for v in spec.variables if v.type == "Real"})
        # FMI 2.0 schema order: CoSimulation, UnitDefinitions, TypeDefinitions, LogCategories, ...
        root.insert(list(root).index(root.find("CoSimulation")) + 1, unit_defs)

        by_name = {v.name: v for v in spec.variables}
        index_of = {}
        for i, sv in enumerate(root.find("ModelVariables"), start=1):
            decl = by_name[sv.get("name")]
            index_of[decl.name] = i
            typed = sv[0]
            if decl.type == "Real":
                typed.set("unit", decl.unit)
                if decl.unit in DISPLAY:
                    typed.set("displayUnit", DISPLAY[decl.unit][0])
            for key in ("min", "max"):
                value = getattr(decl, key)
                if value is not None:
                    typed.set(key, repr(int(value)) if decl.type == "Integer" else repr(float(value)))
        structure = root.find("ModelStructure")
        input_names = [v.name for v in spec.inputs]
        for unknown in structure.iter("Unknown"):  # PythonFMU's Outputs: add the feedthrough dependencies
            decl = spec.outputs[[index_of[v.name] for v in spec.outputs].index(int(unknown.get("index")))]
            deps = input_names if decl.depends is None else decl.depends
            unknown.set("dependencies", " ".join(str(index_of[n]) for n in deps))
        # In initialization mode the knowns are the inputs and the initial="exact" variables (FMI 2.0,
        # 2.2.8): the parameters (an inertia's phi depends on phi_start) and, as at the communication
        # points, the inputs the output reacts to.  Declared, not left out: a tool that assumes "all
        # knowns" sees an algebraic loop through every inertia (OMSimulator did, issue 27).
        parameters = [index_of[v.name] for v in spec.parameters]
        initial = SubElement(structure, "InitialUnknowns")
        for v in spec.outputs:
            deps = input_names if v.depends is None else v.depends
            known = sorted(parameters + [index_of[n] for n in deps])
            SubElement(initial, "Unknown", {"index": str(index_of[v.name]),
                                            "dependencies": " ".join(map(str, known))})
        return root
