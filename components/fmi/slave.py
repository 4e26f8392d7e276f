"""The one generic PythonFMU wrapper: a BlockSpec becomes an Fmi2Slave.

Each FMU's script is two lines (see build.py): a subclass naming its spec.
The wrapper owns no physics.  It stores parameters and inputs, builds the
physics object at exitInitializationMode (where a bad parameter becomes
fmi2Error plus a log message naming block, parameter, value and range),
evaluates outputs lazily after inputs change (so force elements are direct
feedthrough: set phi/w, get tau at the same communication point), and
hands doStep to the physics.

modelDescription.xml is completed from the declarations: units with SI base
exponents, min/max, descriptions, a default experiment and the
InitialUnknowns that PythonFMU leaves out.
"""
from __future__ import annotations

import math
import traceback
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from ..ports import INPUT, PARAMETER, BlockSpec
from ..units import BASE_ORDER, DISPLAY, UNITS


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
        self._u = [v.start for v in spec.inputs]
        self._y = None
        self._t = 0.0
        self._block = None
        self._failed = False
        self._out_index = {}
        for v in spec.variables:
            self._register(v)
        names = [v.name for v in spec.inputs]
        # value reference -> (0 parameter | 1 input | 2 output, name or index), for the Real calls
        kinds = {v.name: v for v in spec.variables}
        self._real_at = {}
        for vr, var in self.vars.items():
            decl = kinds[var.name]
            if decl.type != "Real":
                continue
            if decl.kind == PARAMETER:
                self._real_at[vr] = (0, decl.name)
            elif decl.kind == INPUT:
                self._real_at[vr] = (1, names.index(decl.name))
            else:
                self._real_at[vr] = (2, self._out_index[decl.name])
        # (phi index, w index) of each flange whose angle and speed come in as inputs
        self._flanges = [(names.index(n), names.index("w" + n[3:])) for n in names
                         if n.startswith("phi") and ("w" + n[3:]) in names]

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
        self._y = None

    def _set_input(self, i, value):
        self._u[i] = value
        self._y = None

    def _output(self, j):
        if self._y is None:
            if self._block is None:
                self._block = self.spec.build(**self._params)
            u = tuple(self._u)
            y = self._block.outputs(self._t, u)
            for name, value in zip(self._out_index, y):
                if not math.isfinite(value):
                    why = self._block.explain(self._t, u)
                    msg = (f"{self.spec.name} '{self.instance_name}': output {name} = {value} at t = {self._t:.9g} s "
                           + (f"({why})" if why else
                              f"(inputs {dict(zip((v.name for v in self.spec.inputs), self._u))})"))
                    self.log(msg, Fmi2Status.error)
                    raise FloatingPointError(msg)
            self._y = y
        return self._y[j]

    def get_real(self, vrs):
        """PythonFMU's get_real without a getter call per variable: outputs from one evaluation."""
        at, out = self._real_at, []
        for vr in vrs:
            try:
                kind, key = at[vr]
            except KeyError:
                raise TypeError(f"{self.spec.name}: no Real variable with value reference {vr}") from None
            if kind == 2:
                y = self._y
                if y is None:
                    self._output(0)
                    y = self._y
                out.append(y[key])
            elif kind == 1:
                out.append(float(self._u[key]))
            else:
                out.append(float(self._params[key]))
        return out

    def set_real(self, vrs, values):
        at = self._real_at
        for vr, value in zip(vrs, values):
            try:
                kind, key = at[vr]
            except KeyError:
                raise TypeError(f"{self.spec.name}: no Real variable with value reference {vr}") from None
            if kind == 1:
                self._u[key] = value
                self._y = None
            elif kind == 0:
                self._set_param(key, value)
            else:
                raise TypeError(f"{self.spec.name}: value reference {vr} is an output; outputs cannot be set")

    # -- FMI calls -------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t = start_time

    def exit_initialization_mode(self):
        try:
            self._block = self.spec.build(**self._params)
        except Exception as e:  # a bad parameter: the message says which and why
            self._failed = True
            self.log(f"{self.spec.name} '{self.instance_name}': {e}", Fmi2Status.error)
            raise
        self._y = None

    def do_step(self, current_time, step_size):
        if self._failed or self._block is None:
            self.log(f"{self.spec.name} '{self.instance_name}': doStep called without a successful initialization",
                     Fmi2Status.error)
            return False
        try:
            # at the FMU's own clock, where the outputs were just evaluated: the host's current_time is
            # the same instant but may differ in the last bit ((n-1) h + h against n h), which would
            # evaluate the block again for nothing (no kernel's update depends on t)
            self._block.step(self._t, step_size, tuple(self._u))
        except Exception as e:
            self.log(f"{self.spec.name} '{self.instance_name}': doStep at t = {current_time:.9g} s failed: {e}\n"
                     + traceback.format_exc(), Fmi2Status.error)
            return False
        self._t = current_time + step_size
        # Carry the flange angles to the end of the step, phi += w h, so that outputs read right
        # after doStep are those of t + h.  A Gauss-Seidel master sets the true phi, w before it
        # reads (and overwrites this); a Jacobi master (libcosim, fmpy's SSP runner) reads right
        # after doStep and would otherwise get torques one step late: a lag that makes a stiff
        # undamped coupling grow by (omega h)^2 / 2 per step.
        u = self._u
        for i, j in self._flanges:
            u[i] += u[j] * step_size
        self._y = None
        return True

    # -- modelDescription -----------------------------------------------------------
    def to_xml(self, model_options=dict()) -> Element:
        root = super().to_xml(model_options)
        spec = self.spec
        units_used = sorted({v.unit for v in spec.variables if v.type == "Real"})
        unit_defs = Element("UnitDefinitions")
        for u in units_used:
            base = {k: str(e) for k, e in sorted(UNITS[u].items(), key=lambda kv: BASE_ORDER.index(kv[0]))}
            unit = SubElement(unit_defs, "Unit", {"name": u})
            SubElement(unit, "BaseUnit", base)
            if u in DISPLAY:  # values stay SI; tools show them in this unit
                SubElement(unit, "DisplayUnit", {"name": DISPLAY[u][0], "factor": repr(DISPLAY[u][1])})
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
        initial = SubElement(structure, "InitialUnknowns")
        for v in spec.outputs:
            SubElement(initial, "Unknown", {"index": str(index_of[v.name])})
        return root
