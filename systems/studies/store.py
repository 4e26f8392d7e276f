"""A study's folder: one JSON file per finished point, and the table assembled from them.

    <out>/study.toml              the study file as it was run
    <out>/points/<key>.json       one finished point (ok, failed or timeout), written to a temporary
                                  name, synced and renamed: a point file is whole or absent, whenever
                                  the study is killed
    <out>/results.parquet, .csv   the table, a row per point in the study's order (rewritten, also
                                  atomically, whenever the study stops)

A point file is named by its key (systems.studies.points), so running the same study again
finds what is done; a point whose definition changed has another key and runs again.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

STATUS = ("ok", "failed", "timeout")


def _atomic_write(path: Path, data: bytes):
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class Store:
    def __init__(self, out):
        self.out = Path(out)
        self.dir = self.out / "points"
        self.dir.mkdir(parents=True, exist_ok=True)

    def path(self, key) -> Path:
        return self.dir / f"{key}.json"

    def write(self, record: dict):
        _atomic_write(self.path(record["key"]), json.dumps(record, indent=1).encode())

    def finished(self) -> dict:
        """key -> record of every point file in the folder (unreadable leftovers are ignored)."""
        out = {}
        for p in self.dir.glob("*.json"):
            try:
                rec = json.loads(p.read_text())
            except (OSError, ValueError):
                continue
            if rec.get("status") in STATUS:
                out[rec["key"]] = rec
        return out

    def finished_index(self):
        """(key, index, status) of every point file in the folder, read one at a time."""
        for p in self.dir.glob("*.json"):
            try:
                rec = json.loads(p.read_text())
            except (OSError, ValueError):
                continue
            if isinstance(rec, dict) and rec.get("status") in STATUS and isinstance(rec.get("key"), str):
                yield rec["key"], rec.get("index"), rec["status"]

    def read(self, key) -> dict | None:
        try:
            return json.loads(self.path(key).read_text())
        except (OSError, ValueError):
            return None

    def write_study(self, text: str):
        _atomic_write(self.out / "study.toml", text.encode())

    def write_table(self, rows, schema, metadata: dict, chunk=4096) -> tuple:
        """results.parquet and results.csv from an iterable of rows (dicts), CHUNK rows at a time,
        each written to a temporary name and renamed once whole."""
        import pyarrow as pa
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq

        schema = schema.with_metadata({k: json.dumps(v) for k, v in metadata.items()})
        parquet, csv = self.out / "results.parquet", self.out / "results.csv"
        tmp_p, tmp_c = parquet.with_name(".results.parquet.tmp"), csv.with_name(".results.csv.tmp")
        with pq.ParquetWriter(tmp_p, schema) as pw, pacsv.CSVWriter(tmp_c, schema) as cw:
            buf, wrote = [], False
            for row in rows:
                buf.append(row)
                if len(buf) >= chunk:
                    batch = pa.RecordBatch.from_pylist(buf, schema=schema)
                    pw.write_batch(batch)
                    cw.write_batch(batch)
                    buf, wrote = [], True
            if buf or not wrote:
                batch = pa.RecordBatch.from_pylist(buf, schema=schema)
                pw.write_batch(batch)
                cw.write_batch(batch)
        os.replace(tmp_p, parquet)
        os.replace(tmp_c, csv)
        return parquet, csv


def scalar(v) -> bool:
    return isinstance(v, (int, float, bool))


class MetricColumns:
    """(column, metric, index) of the metrics kept, gathered record by record (a study's table is
    never held whole): `keep` in order (a list-valued metric as name_0, name_1, ... up to its
    longest), or every scalar metric in order of appearance."""

    def __init__(self, keep):
        self.keep = keep
        self.names = list(keep) if keep is not None else []
        self.width = {}

    def add(self, record):
        for k, v in record.get("metrics", {}).items():
            if self.keep is None and scalar(v) and k not in self.names:
                self.names.append(k)
            if isinstance(v, (list, tuple)):
                self.width[k] = max(self.width.get(k, 0), len(v))

    def columns(self) -> list:
        out = []
        for name in self.names:
            w = self.width.get(name, 0)
            out += [(name, name, None)] if w == 0 else [(f"{name}_{j}", name, j) for j in range(w)]
        return out


def metric_columns(records, keep) -> list:
    """MetricColumns of these records."""
    cols = MetricColumns(keep)
    for r in records:
        cols.add(r)
    return cols.columns()
