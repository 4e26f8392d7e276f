"""Results: time series with units, written as CSV while the run goes on, and as Parquet.

The CSV is a plain file that any tool reads: a header row of
"block.variable [unit]" names, then one row per output time.  Rows are
written a block at a time as they come (the engines' chunks, pyarrow's writer) and flushed, so a
run that stops on an error leaves everything up to that time on disk, readable by Results.read.  The Parquet file
(Results.write_parquet, pyarrow) holds the same float64 columns, each with its unit in
the field's metadata; it is a third of the CSV's size and reads back in a fraction of its time.
Results.read takes either, by the file's suffix.
"""
from __future__ import annotations

import bisect
import csv
import io
import re
from pathlib import Path

import numpy as np

from systems.memory import trim

_HEADER = re.compile(r"^(?P<name>.*?) \[(?P<unit>[^\]]*)\]$")


class ResultWriter:
    """The CSV of a run, written a block of rows at a time by pyarrow's CSV writer (columnar, in C:
    about seven times Python's per-row formatting).  Each float is written in its shortest form
    that reads back to the same double (as repr: 1e-05 reads 0.00001, 2.0 reads 2), so every digit is
    kept; Results.read gives back the very bits."""

    def __init__(self, path, names, units):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = open(self.path, "wb")
        head = io.StringIO()
        csv.writer(head, lineterminator="\n").writerow(["time [s]"] + [f"{n} [{u}]" for n, u in zip(names, units)])
        self._f.write(head.getvalue().encode())
        self._f.flush()
        self._n_cols = len(names) + 1

    def append_block(self, t, rows):
        """Rows at once (an array, one row per time), written and flushed together."""
        import pyarrow as pa
        import pyarrow.csv as pcsv

        rows = np.asarray(rows, dtype=np.float64).reshape(len(t), self._n_cols - 1)
        if not len(rows):
            return
        cols = [pa.array(np.asarray(t, dtype=np.float64))] + [pa.array(rows[:, j]) for j in range(rows.shape[1])]
        table = pa.Table.from_arrays(cols, names=[f"c{j}" for j in range(self._n_cols)])
        # numbers need no quotes (the writer would test every field for them), and one batch per
        # block instead of 1 024-row batches: together a fifth of the CSV's CPU
        pcsv.write_csv(table, self._f, pcsv.WriteOptions(include_header=False, quoting_style="none",
                                                         batch_size=max(len(rows), 1)))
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


class RowFile:
    """A .npy of rows (ArrayWriter's: float64, C order, time in column 0) read a block of rows at
    a time with plain file reads into one buffer, so a pass over a long run holds one block: the
    pages of a memory map would stay in the process's resident set once touched, and a new array
    per block fragments the heap."""

    def __init__(self, path):
        self.path = Path(path)
        with open(self.path, "rb") as f:
            fmt = np.lib.format
            header = fmt.read_array_header_1_0 if fmt.read_magic(f) == (1, 0) else fmt.read_array_header_2_0
            shape, fortran, dtype = header(f)
            self.offset = f.tell()
        if fortran or dtype != np.dtype("<f8") or len(shape) != 2:
            raise ValueError(f"{self.path}: not a C-ordered float64 table of rows")
        self.n_rows, self.n_cols = shape

    def blocks(self, i, j, size, overlap=0):
        """Rows [i, j) in blocks of `size` rows, each block (an array valid until the next) led
        by the up to `overlap` rows before it: (first row of the block proper, rows)."""
        buf = np.empty((overlap + size, self.n_cols))
        held = 0  # rows of the block before, kept at the buffer's start
        with open(self.path, "rb") as f:
            f.seek(self.offset + 8 * i * self.n_cols)
            for k in range(i, j, size):
                n = min(size, j - k)
                got = f.readinto(memoryview(buf[held:held + n]).cast("B")) // (8 * self.n_cols)
                if got < n:
                    raise ValueError(f"{self.path}: {j} rows expected, the file ends at row {k + got}")
                yield k, buf[:held + n]
                if overlap:
                    keep = min(overlap, held + n)
                    buf[:keep] = buf[held + n - keep:held + n]
                    held = keep


CHUNK_BYTES = 2 << 20  # a block of a file-backed run's rows read per pass (Results.chunks)


class Results:
    """time: array; data: name -> array; units: name -> unit.  A run written to a file (rows:
    (RowFile, first row, {name: column})) keeps its columns as views of a memory map, for
    random access, and is read in blocks for passes over it (chunks())."""

    def __init__(self, time, data, units, meta=None, rows=None):
        self.time = np.asarray(time, dtype=float)
        self.data = {k: np.asarray(v, dtype=float) for k, v in data.items()}
        self.units = dict(units)
        self.meta = dict(meta or {})
        self.rows = rows

    def __getitem__(self, name):
        if name in ("time", "t"):
            return self.time
        return self.data[name]

    def __contains__(self, name):
        return name in self.data

    def __len__(self):
        return len(self.time)

    @property
    def names(self):
        return list(self.data)

    def index(self, t0, side="left") -> int:
        """The first row at or after t0 (side="right": after t0).  The times increase; a binary
        search reads ~log2(n) of them, so a memory-mapped run is not paged in."""
        return (bisect.bisect_left if side == "left" else bisect.bisect_right)(_Seq(self.time), t0)

    def rows_between(self, i, j) -> "Results":
        """Rows [i, j) as Results: views, no copy."""
        rows = None if self.rows is None else (self.rows[0], self.rows[1] + i, self.rows[2])
        return Results(self.time[i:j], {k: v[i:j] for k, v in self.data.items()}, self.units, self.meta, rows)

    def after(self, t0) -> "Results":
        """The part of the run from t0 on (to leave out a start-up transient)."""
        return self.rows_between(self.index(t0), len(self.time))

    def between(self, t0, t1) -> "Results":
        """The rows with t0 <= t < t1."""
        return self.rows_between(self.index(t0), self.index(t1))

    def chunks(self, names, multiple=1, overlap=0):
        """(first row, time, [column of each name]) for consecutive blocks of rows: the whole run
        at once when it is in memory; blocks of about CHUNK_BYTES when it is a file, a multiple
        of `multiple` rows each but the last, as views of one buffer that the next block
        overwrites (copy what is kept).  overlap: each block also starts with the up to
        `overlap` rows before it (so that a crossing between two samples is seen in the block
        it ends in); the first row is that of the block proper, and min(first row, overlap) of
        the arrays' rows come before it."""
        n = len(self.time)
        if self.rows is None:
            yield 0, self.time, [self.data[k] for k in names]
            return
        rowfile, i0, where = self.rows
        size = max(multiple, (max(1, CHUNK_BYTES // (8 * rowfile.n_cols)) // multiple) * multiple)
        cols = [where[k] for k in names]
        for k, raw in rowfile.blocks(i0, i0 + n, size, overlap):
            yield k - i0, raw[:, 0], [raw[:, c] for c in cols]

    def write(self, path) -> Path:
        w = ResultWriter(path, self.names, [self.units.get(n, "") for n in self.names])
        rows = np.column_stack([self.data[n] for n in self.names]) if self.names else np.zeros((len(self.time), 0))
        w.append_block(self.time, rows)
        w.close()
        return Path(path)

    def write_parquet(self, path) -> Path:
        """The columns as float64, time first, each field's unit in its metadata (b"unit"); a
        row group per block of a file-backed run, so its writing holds one block."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        fields = [pa.field("time", pa.float64(), metadata={"unit": "s"})]
        fields += [pa.field(n, pa.float64(), metadata={"unit": self.units.get(n, "")}) for n in self.names]
        schema = pa.schema(fields)
        # byte stream split (each float's bytes stored by significance) makes zstd find the
        # slowly varying exponents: 28 % smaller and 25 % less CPU than zstd alone (any reader
        # since pyarrow 2.0 and the Parquet format 2.8 reads it)
        with pq.ParquetWriter(path, schema, compression="zstd", use_dictionary=False,
                              use_byte_stream_split=True) as w:
            for _, t, cols in self.chunks(self.names):
                w.write_table(pa.Table.from_arrays([pa.array(np.asarray(t, np.float64))]
                                                   + [pa.array(np.asarray(c, np.float64)) for c in cols],
                                                   schema=schema))
        del w  # the writer holds the file's metadata, a row group's worth per block, until it is freed
        # pyarrow's allocator keeps what the writer freed; what follows a long run's Parquet (the
        # metrics, the plots) then peaks that much higher: the 600 s run 274 -> 263 MB
        release = getattr(pa.default_memory_pool(), "release_unused", None)
        if release is not None:
            release()
        trim()  # and the C heap's: the writer's metadata and buffers, 21 MB after the 600 s run
        return Path(path)

    @classmethod
    def read(cls, path) -> "Results":
        """A results file: Parquet (.parquet) or the CSV with its unit header (else)."""
        path = Path(path)
        if path.suffix == ".parquet":
            return cls._read_parquet(path)
        with open(path, newline="") as f:
            header = next(csv.reader(f), None)
        if not header:
            raise ValueError(f"{path}: no header row")
        names, units = [], {}
        for h in header:
            m = _HEADER.match(h)
            name, unit = (m["name"], m["unit"]) if m else (h, "")
            names.append(name)
            units[name] = unit
        arr = _read_body(path, len(names))
        data = {n: arr[:, i] for i, n in enumerate(names)}
        time = data.pop(names[0])
        units.pop(names[0], None)
        return cls(time, data, units)

    @classmethod
    def _read_parquet(cls, path) -> "Results":
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        units = {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in table.schema}
        cols = {n: table.column(n).to_numpy() for n in table.column_names}
        time = cols.pop(table.column_names[0])
        units.pop(table.column_names[0], None)
        return cls(time, cols, units)


def _read_body(path, n_cols):
    """The CSV's numbers as one float64 array (pyarrow's parser: correctly rounded, like float())."""
    import pyarrow as pa
    import pyarrow.csv as pcsv

    names = [f"c{i}" for i in range(n_cols)]
    try:
        table = pcsv.read_csv(path, read_options=pcsv.ReadOptions(skip_rows=1, column_names=names),
                              convert_options=pcsv.ConvertOptions(column_types={n: pa.float64() for n in names}))
    except pa.ArrowInvalid as e:
        if "Empty CSV file" in str(e):
            return np.zeros((0, n_cols))
        raise ValueError(f"{path}: {e}") from None
    return np.column_stack([table.column(n).to_numpy() for n in names]) if table.num_rows else np.zeros((0, n_cols))


def steady(results, system):
    """The recorded part used for metrics: from t_settle on, or the second half of a shorter run."""
    end = float(results.time[-1]) if len(results.time) else 0.0
    return results.after(min(system.info.get("t_settle", 0.0), 0.5 * end))


class _Seq:
    """An array seen by bisect: one element read per probe."""

    def __init__(self, a):
        self.a = a

    def __len__(self):
        return len(self.a)

    def __getitem__(self, i):
        return float(self.a[i])
