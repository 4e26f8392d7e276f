"""Where a compiled engine's recorded rows go, chunk by chunk: a CSV file and, beside it, a .npy
streamed as the run goes (the Results then map the .npy back, so a long run never holds its
rows in memory); without a file, memory."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from systems.results import ArrayWriter, Results, ResultWriter


class Rows:
    def __init__(self, names, units, csv_path=None):
        self.names, self.units = list(names), list(units)
        self.times, self.rows = [], []
        self.csv = ResultWriter(csv_path, self.names, self.units) if csv_path else None
        self.npy = ArrayWriter(Path(csv_path).with_suffix(".npy"), len(self.names)) if csv_path else None
        self.last_t = None

    def add(self, rec, n0, every, h):
        """rec: the rows recorded from point n0 on, one every `every` points."""
        if not len(rec):
            return
        t = (n0 + every * np.arange(len(rec))) * h
        self.last_t = float(t[-1])
        if self.csv:
            self.csv.append_block(t, rec)
            self.npy.append_block(t, rec)
        else:
            self.times.append(t)
            self.rows.append(rec.copy())

    def close(self):
        if self.csv:
            self.csv.close()
            self.npy.close()

    def results(self, meta) -> Results:
        if self.npy:
            arr = np.load(self.npy.path, mmap_mode="r")
            t, cols = arr[:, 0], arr[:, 1:]
        else:
            t = np.concatenate(self.times) if self.times else np.zeros(0)
            cols = np.concatenate(self.rows) if self.rows else np.zeros((0, len(self.names)))
        return Results(t, {nm: cols[:, i] for i, nm in enumerate(self.names)}, dict(zip(self.names, self.units)),
                       meta=meta)
