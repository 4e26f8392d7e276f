"""Where a compiled engine's recorded rows go, chunk by chunk: a CSV file and, beside it, a .npy
streamed as the run goes (the Results then map the .npy back and read it in blocks, so a long run
never holds its rows in memory); without a file, memory.  A second table of the same rows' times,
the every-step mean squares the compiled engine keeps (RI_every_step), goes the same way into
<name>.every_step_ms.npy.

The files are written by a thread of their own, a few blocks behind the engine: the CSV's text
costs about as much CPU as the compiled loop, and the loop releases the GIL (nogil), so the two
run on two cores and the run waits on the slower of them, not on their sum.  close() waits for
the writer; an error of the writer (a full disk) is raised by the next add() or by close()."""
from __future__ import annotations

import queue
import threading
from pathlib import Path

import numpy as np

from systems.results import ArrayWriter, Results, ResultWriter, RowFile

EVERY_STEP_SUFFIX = ".every_step_ms.npy"
QUEUED = 4  # blocks handed to the writer and not yet written: what the thread costs in memory


class _Table:
    """Rows of named columns at times t: a .npy streamed as they come (path) or memory."""

    def __init__(self, names, units, path=None):
        self.names, self.units = list(names), list(units)
        self.npy = ArrayWriter(path, len(self.names)) if path else None
        self.times, self.rows = [], []

    def add(self, t, rec):
        if self.npy:
            self.npy.append_block(t, rec)
        else:
            self.times.append(t)
            self.rows.append(rec.copy())

    def close(self):
        if self.npy:
            self.npy.close()

    def results(self, meta) -> Results:
        units = dict(zip(self.names, self.units))
        if self.npy:
            arr = np.load(self.npy.path, mmap_mode="r")
            where = {nm: i + 1 for i, nm in enumerate(self.names)}
            return Results(arr[:, 0], {nm: arr[:, c] for nm, c in where.items()}, units, meta,
                           rows=(RowFile(self.npy.path), 0, where))
        t = np.concatenate(self.times) if self.times else np.zeros(0)
        cols = np.concatenate(self.rows) if self.rows else np.zeros((0, len(self.names)))
        return Results(t, {nm: cols[:, i] for i, nm in enumerate(self.names)}, units, meta)


class _Writer:
    """write(t, rec, every_step) of each block, in order, on a thread of its own."""

    def __init__(self, write):
        self._write, self._error, self._closed = write, None, False
        self._queue = queue.Queue(maxsize=QUEUED)
        self._done = threading.Event()  # not Thread.join: a join cut by Ctrl-C marks the thread ended (3.11)
        self._thread = threading.Thread(target=self._drain, name="results-writer", daemon=True)
        self._thread.start()

    def _drain(self):
        try:
            while (item := self._queue.get()) is not None:
                if self._error is None:
                    try:
                        self._write(*item)
                    except BaseException as e:  # noqa: BLE001 - handed to the engine's thread
                        self._error = e
        finally:
            self._done.set()

    def put(self, *item):
        if self._closed:
            raise RuntimeError("rows added after the run's files were closed")
        self._raise()
        self._queue.put(item)

    def close(self):
        """Waits until every block handed in is written, also through a Ctrl-C (the rows the
        engine recorded are the run's to keep; the files are closed after the thread ends), then
        raises the Ctrl-C, or the writer's own error."""
        interrupted = None
        if not self._closed:
            self._closed = True
            for wait in (lambda: self._queue.put(None), self._done.wait):
                while True:
                    try:
                        wait()
                        break
                    except KeyboardInterrupt as e:  # a few blocks at most: milliseconds
                        interrupted = e
        self._raise()
        if interrupted is not None:
            raise interrupted

    def _raise(self):
        if self._error is not None:
            e, self._error = self._error, None
            raise e


class Rows:
    def __init__(self, names, units, csv_path=None, every_step=()):
        """every_step: the names of the mean squares the engine hands in beside the rows."""
        self.names, self.units = list(names), list(units)
        self.csv = ResultWriter(csv_path, self.names, self.units) if csv_path else None
        path = Path(csv_path) if csv_path else None  # x.csv -> x.npy, x.every_step_ms.npy (x may hold dots)
        self.table = _Table(self.names, self.units, path.with_suffix(".npy") if path else None)
        self.every_step = (_Table(every_step, [""] * len(every_step),
                                  path.with_suffix(EVERY_STEP_SUFFIX) if path else None)
                           if every_step else None)
        self.writer = _Writer(self._write) if csv_path else None
        self.last_t = None

    def add(self, rec, n0, every, h, every_step=None):
        """rec: the rows recorded from point n0 on, one every `every` points; every_step: the
        mean squares of the steps since each row's predecessor, a row each."""
        if not len(rec):
            return
        t = (n0 + every * np.arange(len(rec))) * h
        self.last_t = float(t[-1])
        es = None if self.every_step is None else every_step[:len(rec)]
        if self.writer is not None:  # copies: the engine may reuse its arrays for the next chunk
            self.writer.put(t, np.array(rec), None if es is None else np.array(es))
        else:
            self._write(t, rec, es)

    def _write(self, t, rec, every_step):
        if self.csv:
            self.csv.append_block(t, rec)
        self.table.add(t, rec)
        if self.every_step is not None:
            self.every_step.add(t, every_step)

    def close(self):
        try:
            if self.writer is not None:
                self.writer.close()
        finally:
            if self.csv:
                self.csv.close()
            self.table.close()
            if self.every_step is not None:
                self.every_step.close()

    def results(self, meta) -> Results:
        meta = dict(meta)
        if self.every_step is not None:
            ms = self.every_step.results({})
            # name -> per recorded row, the mean square over the steps since the row before
            meta["every_step"], meta["every_step_ms"] = ms, ms.data
        return self.table.results(meta)
