"""Observers of a co-simulation run (libcosim's word): they read, the algorithm steps.

The engine loop calls `observe(n, t)` on each observer, in the order given, at every
communication point t = n h once the inputs at t are set and before doStep, and `close()` when
the run ends, also after a failure.  The recorded variables are read from the FMUs once per
output time (Samples) and shared by the observers that use them: the finite-value check and the
rows handed to the run's sink (systems.engines.protocol.Sink: the CSV, the .npy, the results).
"""
from __future__ import annotations

import math

import numpy as np

from systems.engines.master import FmuError, StepFailed


class Observer:
    def observe(self, n, t):
        pass

    def close(self):
        pass


class Reader:
    """Named outputs ("block.port") read from the FMUs: one getReal, getInteger or getBoolean
    call per block and kind, the values in the names' order."""

    def __init__(self, system, fmus, names):
        self.names = list(names)
        groups = {}  # (block, kind) -> ([vr], [column])
        for i, ref in enumerate(self.names):
            block, port = ref.split(".", 1)
            var = system.blocks[block].variable(port)
            kind = fmus[block].variables[var].kind
            if kind == "String":
                raise ValueError(f"record {ref!r}: a String variable cannot be recorded")
            vrs, columns = groups.setdefault((block, kind), ([], []))
            vrs.append(fmus[block].vr(var))
            columns.append(i)
        self.groups = [(fmus[block], kind, vrs, columns) for (block, kind), (vrs, columns) in groups.items()]
        self.read_order = [i for *_, columns in self.groups for i in columns]

    def read(self, t):
        row = [0.0] * len(self.names)
        for fmu, kind, vrs, columns in self.groups:
            try:
                values = fmu.getter(kind)(vrs)
            except FmuError as e:
                raise StepFailed(fmu.name, ", ".join(self.names[i].split(".", 1)[1] for i in columns), t,
                                 str(e)) from None
            for i, v in zip(columns, values):
                row[i] = v
        return row


class Samples:
    """The observation's recorded signals (systems.engines.observation) read from the FMUs every
    `every`-th point (a Reader of them)."""

    def __init__(self, obs, system, fmus):
        self.names, self.units, self.every = list(obs.record), list(obs.units), obs.every
        self.reader = Reader(system, fmus, self.names)
        self.groups, self.read_order = self.reader.groups, self.reader.read_order
        self._n, self._row = None, None

    def at(self, n, t):
        """The recorded values at point n, or None if n is no output time."""
        if n % self.every:
            return None
        if n != self._n:
            self._row, self._n = self.reader.read(t), n
        return self._row


class FiniteCheck(Observer):
    """Stops the run at the first recorded value that is inf or nan, naming block and port."""

    def __init__(self, samples: Samples):
        self.samples = samples

    def observe(self, n, t):
        row = self.samples.at(n, t)
        if row is None:
            return
        for i in self.samples.read_order:
            if not math.isfinite(row[i]):
                block, port = self.samples.names[i].split(".", 1)
                raise StepFailed(block, port, t, f"output is {row[i]}")


class Recording(Observer):
    """The recorded values handed to the run's sink (systems.engines.protocol.Sink) a block of rows
    at a time, as every engine's rows are: the CSV, the .npy beside it, or memory."""

    BLOCK = 1000  # rows per block: a failed run's file holds every row up to the last block

    def __init__(self, samples: Samples, sink):
        self.samples, self.sink = samples, sink
        self.rows, self.n0 = [], None

    def observe(self, n, t):
        row = self.samples.at(n, t)
        if row is None:
            return
        if self.n0 is None:
            self.n0 = n
        self.rows.append(row)
        if len(self.rows) >= self.BLOCK:
            self.close()

    def close(self):
        if self.rows:
            self.sink.add(np.array(self.rows, dtype=float).reshape(len(self.rows), len(self.samples.names)), self.n0)
        self.rows, self.n0 = [], None


class Ticks(Observer):
    """The progress bar moved every 1000 points."""

    def __init__(self, sink):
        self.sink = sink

    def observe(self, n, t):
        if n and n % 1000 == 0:
            self.sink.advanced(n - 1000, n)
