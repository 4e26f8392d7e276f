"""Observers of a co-simulation run (libcosim's word): they read, the algorithm steps.

The engine loop calls `observe(n, t)` on each observer, in the order given, at every
communication point t = n h once the inputs at t are set and before doStep, and `close()` when
the run ends, also after a failure.  The recorded variables are read from the FMUs once per
output time (Samples) and shared by the observers that use them: the finite-value check, the
arrays of the results and the CSV file.
"""
from __future__ import annotations

import math

from ..analysis.results import Results, ResultWriter
from .fmu import FmuError
from .master import StepFailed


class Observer:
    def observe(self, n, t):
        pass

    def close(self):
        pass


class Samples:
    """The system's `record` list read from the FMUs every `every`-th point, one getReal,
    getInteger or getBoolean call per block and kind."""

    def __init__(self, system, fmus, every, units):
        self.names, self.units, self.every = list(system.record), list(units), every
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
        self._n, self._row = None, None

    def at(self, n, t):
        """The recorded values at point n, or None if n is no output time."""
        if n % self.every:
            return None
        if n != self._n:
            self._row, self._n = self._read(t), n
        return self._row

    def _read(self, t):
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


class Series(Observer):
    """The recorded values in memory, for the Results of the run."""

    def __init__(self, samples: Samples):
        self.samples, self.times, self.rows = samples, [], []

    def observe(self, n, t):
        row = self.samples.at(n, t)
        if row is not None:
            self.times.append(t)
            self.rows.append(row)

    def results(self, meta=None) -> Results:
        names = self.samples.names
        return Results(self.times, {nm: [r[i] for r in self.rows] for i, nm in enumerate(names)},
                       dict(zip(names, self.samples.units)), meta=meta)


class CsvFile(Observer):
    """The recorded values written to a CSV as the run goes, so a failed run leaves them on disk."""

    def __init__(self, path, samples: Samples):
        self.samples = samples
        self.writer = ResultWriter(path, samples.names, samples.units)

    def observe(self, n, t):
        row = self.samples.at(n, t)
        if row is not None:
            self.writer.append(t, row)

    def close(self):
        self.writer.close()


class Progress(Observer):
    """A tqdm bar over the steps of the run."""

    def __init__(self, n_steps, desc):
        from tqdm import tqdm

        self.bar = tqdm(total=n_steps, unit="step", desc=desc, mininterval=0.5)

    def observe(self, n, t):
        if n and n % 1000 == 0:
            self.bar.update(1000)

    def close(self):
        self.bar.close()
