"""One FMI 2.0 co-simulation FMU loaded with fmpy, addressed by variable name.

This is the host side: the master, the tests and the scripts load every
FMU through it, ours or another tool's.  It captures the FMU's log messages
(so an error status arrives with its explanation) and raises FmuError with
the instance, the FMI function, the status and the messages.
"""
from __future__ import annotations

import itertools
import shutil
from ctypes import byref
from pathlib import Path

from fmpy import extract
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.fmi1 import calloc, free

from systems.engines.master import FmuError  # noqa: F401 - defined there, raised here
from systems.model.modeldescription import read

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]

# fmpy's varargs logger proxy keeps ONE Python logger for the whole process (the last one
# registered), so every instance shares this dispatcher and is told apart by the
# componentEnvironment pointer it hands to the FMU: an integer key into _INSTANCES.
_INSTANCES: dict = {}
_next_key = itertools.count(1)
UNCLAIMED: list = []  # messages from an FMU that did not pass our componentEnvironment back


def _dispatch(env, instance, status, category, message):
    text = message.decode("utf-8", "replace") if message else ""
    label = STATUS[status] if 0 <= status < 6 else str(status)
    target = _INSTANCES.get(env or 0)
    if target is None:
        UNCLAIMED.append((instance.decode("utf-8", "replace") if instance else "?", label, text))
    else:
        target.messages.append((label, text))


_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)


def instantiate(system, fmu_dir, make=None) -> dict:
    """An Fmu per block of the system (make(path, name): another host, e.g. FMI 3.0's), or none
    (the ones made are freed) if one fails.  Each block's FMU is system.fmu_path's: a system
    file's relative fmu path beside the file."""
    make = make or Fmu
    fmus = {}
    try:
        for name in system.blocks:
            fmus[name] = make(system.fmu_path(name, fmu_dir), name)
    except Exception:
        for f in fmus.values():
            f.free()
        raise
    return fmus


class Host:
    """What the FMI 2.0 and 3.0 hosts share: calls that raise FmuError with the instance's log,
    variables by name, the bulk reader and writer of a kind."""

    def _call(self, function, *args):
        try:
            return getattr(self.slave, function)(*args)
        except FMICallException as e:
            raise FmuError(self.name, function, STATUS[e.status] if 0 <= e.status < 6 else e.status,
                           self.messages) from None

    def vr(self, name):
        try:
            return self.variables[name].value_reference
        except KeyError:
            raise KeyError(f"{self.name}: no variable {name!r}; has {', '.join(self.variables)}") from None

    def getter(self, kind):
        """The bulk reader of one kind of variable (Real, Integer, Boolean)."""
        return {"Real": self.get_reals, "Integer": self.get_ints, "Boolean": self.get_bools}[kind]

    def setter(self, kind):
        return {"Real": self.set_reals, "Integer": self.set_ints, "Boolean": self.set_bools}[kind]

    def free(self):
        """Terminate (its error, if any, ignored: the instance goes anyway) and free, once."""
        if self._freed:
            return
        self._freed = True
        try:
            self.slave.terminate()
        except Exception:
            pass
        try:
            self.slave.freeInstance()
        finally:
            self._forget()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()


class Fmu(Host):
    def __init__(self, path, instance_name=None, unzip_dir=None):
        self.path = Path(path)
        self.description = read(self.path)
        if self.description.model_identifier is None:
            raise ValueError(f"{self.path} is not a co-simulation FMU")
        self.name = instance_name or self.description.model_name
        self._own_dir = unzip_dir is None
        self.unzip_dir = extract(str(self.path)) if unzip_dir is None else unzip_dir
        self._key = None
        try:
            self._load()
        except BaseException:  # a failed instantiation (or Ctrl-C during it) leaves no unpacked folder
            _INSTANCES.pop(self._key, None)
            if self._own_dir:
                shutil.rmtree(self.unzip_dir, ignore_errors=True)
            raise

    def _load(self):
        self.variables = self.description.variables
        self.messages: list[tuple[str, str]] = []  # (status, message)
        self._key = next(_next_key)
        _INSTANCES[self._key] = self
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = _LOGGER
        self._callbacks.componentEnvironment = self._key
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(self._callbacks))
        self.slave = FMU2Slave(guid=self.description.guid, unzipDirectory=self.unzip_dir,
                               modelIdentifier=self.description.model_identifier, instanceName=self.name)
        try:
            self.slave.instantiate(callbacks=self._callbacks, loggingOn=True)
        except Exception as e:  # fmpy's plain Exception for a NULL instance: say what the FMU logged
            if "instantiate" not in str(e):
                raise
            raise FmuError(self.name, "fmi2Instantiate", "error (no instance)", self.messages) from None
        self._freed = False

    # -- variables -----------------------------------------------------------------------
    def set(self, **values):
        """Each value through the FMI setter of its variable's kind (Real, Integer, Boolean, String)."""
        by_kind = {"String": {}, "Real": {}, "Integer": {}, "Boolean": {}}
        for name, value in values.items():
            v = self.variables.get(name)
            if v is None:
                raise KeyError(f"{self.name}: no variable {name!r}; has {', '.join(self.variables)}")
            by_kind[v.kind][v.value_reference] = value
        for kind, cast in (("String", str), ("Real", float), ("Integer", int), ("Boolean", bool)):
            if by_kind[kind]:
                self._call(f"set{kind}", list(by_kind[kind]), [cast(x) for x in by_kind[kind].values()])

    def get(self, *names):
        out = []
        for name in names:
            v = self.variables[name]
            out.append(self._call(f"get{v.kind}", [v.value_reference])[0])
        return out[0] if len(out) == 1 else out

    def get_reals(self, vrs):
        return self._call("getReal", vrs)

    def get_ints(self, vrs):
        return self._call("getInteger", vrs)

    def get_bools(self, vrs):
        return self._call("getBoolean", vrs)

    def set_reals(self, vrs, values):
        self._call("setReal", vrs, values)

    def set_ints(self, vrs, values):
        self._call("setInteger", vrs, values)

    def set_bools(self, vrs, values):
        self._call("setBoolean", vrs, values)

    # -- life cycle ----------------------------------------------------------------------
    def initialize(self, start_time=0.0, stop_time=None, **params):
        self._call("setupExperiment", None, start_time, stop_time)
        self._call("enterInitializationMode")
        if params:
            self.set(**params)
        self._call("exitInitializationMode")

    def do_step(self, t, h):
        self._call("doStep", t, h)

    def _forget(self):
        _INSTANCES.pop(self._key, None)
        if self._own_dir:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
