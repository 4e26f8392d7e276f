"""Results: time series with units, written as CSV while the run goes on.

The file is a plain CSV that any tool reads: a header row of
"block.variable [unit]" names, then one row per output time.  Rows are
flushed as they come, so a run that stops on an error leaves everything up
to that time on disk, readable by Results.read.
"""
from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

_HEADER = re.compile(r"^(?P<name>.*?) \[(?P<unit>[^\]]*)\]$")


class ResultWriter:
    def __init__(self, path, names, units, flush_every=200):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = open(self.path, "w", newline="")
        self._w = csv.writer(self._f)
        self._w.writerow(["time [s]"] + [f"{n} [{u}]" for n, u in zip(names, units)])
        self._n = 0
        self._every = flush_every

    def append(self, t, row):
        self._w.writerow([repr(float(t))] + [repr(float(x)) for x in row])
        self._n += 1
        if self._n % self._every == 0:
            self._f.flush()

    def close(self):
        if not self._f.closed:
            self._f.flush()
            self._f.close()


class Results:
    """time: array; data: name -> array; units: name -> unit."""

    def __init__(self, time, data, units, meta=None):
        self.time = np.asarray(time, dtype=float)
        self.data = {k: np.asarray(v, dtype=float) for k, v in data.items()}
        self.units = dict(units)
        self.meta = dict(meta or {})

    def __getitem__(self, name):
        if name in ("time", "t"):
            return self.time
        return self.data[name]

    def __contains__(self, name):
        return name in self.data

    @property
    def names(self):
        return list(self.data)

    def after(self, t0) -> "Results":
        """The part of the run from t0 on (to leave out a start-up transient)."""
        keep = self.time >= t0
        return Results(self.time[keep], {k: v[keep] for k, v in self.data.items()}, self.units, self.meta)

    def write(self, path) -> Path:
        w = ResultWriter(path, self.names, [self.units.get(n, "") for n in self.names])
        for i, t in enumerate(self.time):
            w.append(t, [self.data[n][i] for n in self.names])
        w.close()
        return Path(path)

    @classmethod
    def read(cls, path) -> "Results":
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        header, body = rows[0], [r for r in rows[1:] if r]
        names, units = [], {}
        for h in header:
            m = _HEADER.match(h)
            name, unit = (m["name"], m["unit"]) if m else (h, "")
            names.append(name)
            units[name] = unit
        arr = np.array([[float(x) for x in r] for r in body]) if body else np.zeros((0, len(names)))
        data = {n: arr[:, i] for i, n in enumerate(names)}
        time = data.pop(names[0])
        units.pop(names[0], None)
        return cls(time, data, units)
