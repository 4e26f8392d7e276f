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

    def append_block(self, t, rows):
        """Many rows at once (an array, one row per time), written and flushed together."""
        self._f.write("".join(",".join(map(repr, [tk] + r)) + "\r\n" for tk, r in zip(t.tolist(), rows.tolist())))
        self._n += len(rows)
        self._f.flush()

    def close(self):
        if not self._f.closed:
            self._f.flush()
            self._f.close()


class ArrayWriter:
    """The recorded rows streamed to a .npy file (float64, time in column 0) as the run goes, so a
    long run holds one chunk in memory; np.load(path, mmap_mode="r") maps it back unread.  The
    header's row count has a fixed width, so a run that stops early rewrites it in place."""

    def __init__(self, path, n_cols):
        self.path = Path(path)
        self._f = open(self.path, "wb")
        self._cols, self._written = n_cols + 1, 0
        self._header()

    def _header(self):
        text = "{'descr': '<f8', 'fortran_order': False, 'shape': (%20d, %d), }" % (self._written, self._cols)
        text += " " * (63 - (len(text) + 10) % 64) + "\n"  # magic (8) + length (2) + text: a multiple of 64
        self._f.write(b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text.encode("latin1"))

    def append_block(self, t, rows):
        block = np.empty((len(rows), self._cols))
        block[:, 0], block[:, 1:] = t, rows
        self._f.write(block.tobytes())
        self._written += len(rows)
        end = self._f.tell()
        self._f.seek(0)
        self._header()
        self._f.seek(end)
        self._f.flush()

    def close(self):
        if not self._f.closed:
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
