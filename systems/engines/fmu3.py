"""One FMI 3.0 co-simulation FMU loaded with fmpy, with the FMI 2.0 host's interface
(systems.engines.fmu.Fmu): Float64 is Real, Int32 is Integer, so the master
(systems.engines.master) steps either kind alike.  early=True instantiates it with early return
allowed; do_step then returns the time the step reached (systems.engines.early)."""
from __future__ import annotations

import shutil
from pathlib import Path

from fmpy import extract
from fmpy.fmi3 import FMU3Slave, fmi3LogMessageCallback

from systems.engines.fmu import STATUS, FmuError, Host
from systems.model.modeldescription import read


class Fmu3(Host):
    def __init__(self, path, instance_name=None, early=False):
        self.path = Path(path)
        self.description = read(self.path)
        if self.description.model.fmiVersion != "3.0" or self.description.model_identifier is None:
            raise ValueError(f"{self.path} is not an FMI 3.0 co-simulation FMU")
        self.name = instance_name or self.description.model_name
        self.variables = self.description.variables
        self.early = bool(early and self.description.model.coSimulation.mightReturnEarlyFromDoStep)
        self.messages: list[tuple[str, str]] = []
        self.unzip_dir = extract(str(self.path))
        self._log = fmi3LogMessageCallback(self._message)  # kept: the FMU calls it
        self.slave = FMU3Slave(guid=self.description.guid, unzipDirectory=self.unzip_dir,
                               modelIdentifier=self.description.model_identifier, instanceName=self.name)
        try:
            self.slave.instantiate(loggingOn=True, earlyReturnAllowed=self.early, logMessage=self._message)
        except Exception:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
            raise FmuError(self.name, "fmi3InstantiateCoSimulation", "error (no instance)", self.messages) from None
        self._freed = False

    def _message(self, env, status, category, message):
        self.messages.append((STATUS[status] if 0 <= status < 6 else str(status),
                              message.decode("utf-8", "replace") if message else ""))

    CALLS = {"Real": ("getFloat64", "setFloat64", float), "Integer": ("getInt32", "setInt32", int),
             "Boolean": ("getBoolean", "setBoolean", bool), "String": ("getString", "setString", str)}

    def set(self, **values):
        for name, value in values.items():
            v = self.variables[name]
            _, setter, cast = self.CALLS[v.kind]
            self._call(setter, [v.value_reference], [cast(value)])

    def get(self, *names):
        out = [self._call(self.CALLS[self.variables[n].kind][0], [self.variables[n].value_reference])[0]
               for n in names]
        return out[0] if len(out) == 1 else out

    def get_reals(self, vrs):
        return self._call("getFloat64", vrs)

    def set_reals(self, vrs, values):
        self._call("setFloat64", vrs, values)

    def get_ints(self, vrs):
        return self._call("getInt32", vrs)

    def set_ints(self, vrs, values):
        self._call("setInt32", vrs, values)

    def get_bools(self, vrs):
        return self._call("getBoolean", vrs)

    def set_bools(self, vrs, values):
        self._call("setBoolean", vrs, values)

    def initialize(self, start_time=0.0, stop_time=None, **params):
        self._call("enterInitializationMode", None, start_time, stop_time)
        if params:
            self.set(**params)
        self._call("exitInitializationMode")

    def do_step(self, t, h):
        """The time the step reached: t + h, or an event's time where the FMU returned early."""
        _, _, early, last = self._call("doStep", t, h)
        return last if early else t + h

    def get_state(self):
        return self._call("getFMUState")

    def set_state(self, state):
        self._call("setFMUState", state)

    def free_state(self, state):
        self._call("freeFMUState", state)

    def _forget(self):
        shutil.rmtree(self.unzip_dir, ignore_errors=True)
