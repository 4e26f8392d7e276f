"""Running a study: its points -> tasks -> a pool -> point files -> one table.

    from systems.studies import load, run_study
    result = run_study(load("studies/example.toml"), workers=2)      # or scheduler="tcp://host:8786"
    result.table                                                     # runs/studies/<name>/results.parquet

Resuming is running again: the points whose files exist are kept (a failed or timed-out point
too, unless retry_failed), the rest run; a continuation line goes on from the end state stored
with its last finished point.  SIGINT or SIGTERM stops handing out points, waits for the
running ones (a second signal abandons them), writes the table of what finished and returns
with interrupted=True (the `study` command then exits 130 and says how to resume).
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import itertools
import signal
import sys
from dataclasses import dataclass, field
from pathlib import Path

from systems.studies.points import Maker, Point, check_names, expand
from systems.studies.spec import Study
from systems.studies.store import MetricColumns, Store, metric_columns

REPO = Path(__file__).resolve().parents[2]


@dataclass
class StudyResult:
    out: Path
    table: Path | None
    csv: Path | None
    counts: dict = field(default_factory=dict)   # status -> points in the table
    reused: int = 0                              # points found finished
    ran: int = 0                                 # points finished by this call
    interrupted: bool = False

    @property
    def rows(self) -> list:
        """The table's rows as dicts, read from results.parquet when asked (a large study's table
        is never held in memory otherwise)."""
        if self.table is None:
            return []
        import pyarrow.parquet as pq

        return pq.read_table(self.table).to_pylist()


def default_out(study: Study) -> Path:
    return REPO / "runs" / "studies" / study.name


def _payload(p: Point, artefacts=None, replicates=None) -> dict:
    out = {"key": p.key, "system": p.system, "base_dir": p.base_dir, "engine": p.engine}
    if artefacts:
        out["artefacts"] = artefacts
    if replicates:
        out["replicates"] = replicates
    return out


def plan(points: list, done: dict, retry_failed=False) -> tuple:
    """(tasks as lists of points, {key: reason} of points that cannot run now, {task index: state})."""
    tasks, not_run, states = [], {}, {}

    def kept(rec):
        return rec is not None and (rec["status"] == "ok" or not retry_failed)

    lines = {}
    for p in points:
        if p.line is None:
            if not kept(done.get(p.key)):
                tasks.append([p])
        else:
            lines.setdefault(p.line, []).append(p)
    for line in lines.values():
        state = None
        for j, p in enumerate(line):
            rec = done.get(p.key)
            if kept(rec) and rec["status"] == "ok":
                state = rec.get("end_state")
                continue
            if kept(rec):  # a failed point stays failed: nothing to start the rest of the line from
                for q in line[j + 1:]:
                    not_run[q.key] = f"not run: point {p.index} before it on its continuation line {rec['status']}"
                break
            states[len(tasks)] = state
            tasks.append(line[j:])
            break
    return tasks, not_run, states


@contextlib.contextmanager
def _signals():
    """SIGINT/SIGTERM/SIGHUP counted, not raised: the study's loop decides what to stop."""
    caught = {"n": 0}

    def handler(signum, frame):
        caught["n"] += 1
        name = signal.Signals(signum).name
        msg = ("stopping: no more points are handed out; waiting for the running ones "
               "(send it again to abandon them)" if caught["n"] == 1 else "abandoning the running points")
        print(f"\n{name}: {msg}", file=sys.stderr, flush=True)

    from systems.engines.protocol import on_interrupts

    with on_interrupts(handler):
        yield caught


def _record(study, p: Point, outcome: dict, end_state=None) -> dict:
    rec = {"key": p.key, "study": study.name, "index": p.index, "values": p.values, "given": p.given,
           "line": p.line, "branch": p.branch, "pos": p.pos,
           # where the point's run started (topologies.with_start), unless the run says it was carried
           "started_from": (p.system.get("info") or {}).get("start", "rest"), **outcome,
           "finished_at": _dt.datetime.now().isoformat(timespec="seconds")}
    if p.line is not None:
        rec["end_state"] = end_state
    return rec


def run_study(study: Study, out=None, workers=None, scheduler=None, fmu_dir=None, retry_failed=False,
              progress=True) -> StudyResult:
    """Run the points of `study` that have no point file yet (or failed ones, with retry_failed),
    then write the table of every finished point.  Independent points are made as they are
    handed out (points.iter_points) and the table is written in chunks from the point files, so
    a 10^6-point grid starts at once and the coordinator's memory is a few bytes per point."""
    import os

    out = Path(out) if out else default_out(study)
    fmu_dir = Path(fmu_dir) if fmu_dir else REPO / "fmus"
    check_names(study)
    store = Store(out)
    store.write_study(study.text)
    book = (_Lines if study.continuation is not None else _Grid)(study, store, retry_failed)
    print(f"study {study.name}: {book.n} points, {book.reused} finished before, {book.todo} to run -> {out}",
          file=sys.stderr)
    result = StudyResult(out, None, None, reused=book.reused)
    timeout = study.run.get("timeout")
    tasks = book.tasks(fmu_dir)
    first = next(tasks, None)
    if first is not None:
        from tqdm import tqdm

        pool = None
        bar = tqdm(total=book.n, initial=book.n - book.todo - book.not_run_count(), unit="point", desc=study.name,
                   file=sys.stderr, disable=not progress, mininterval=0.5)
        try:
            with _signals() as caught:
                from systems.studies.pool import DaskPool, LocalPool

                pool = (DaskPool(scheduler, timeout) if scheduler is not None
                        else LocalPool(min(workers or os.cpu_count() or 1, book.todo), timeout))
                result.interrupted = _drive(study, pool, itertools.chain([first], tasks), book, fmu_dir, store,
                                            bar, caught, result)
        finally:
            bar.close()
            if pool is not None:
                pool.close(kill=result.interrupted)
    _table(study, book, store, result)
    return result


class _Grid:
    """The book of a study of independent points: each point's key (10 bytes) and status (one
    byte) by index, nothing else, so memory does not grow with what the points hold."""

    STATUS = {None: 0, "ok": 1, "failed": 2, "timeout": 3}

    def __init__(self, study, store, retry_failed):
        import numpy as np

        self.study, self.store, self.retry = study, store, retry_failed
        self.n = study.count()
        self.make = Maker(study)
        self.keys = np.zeros((self.n, 10), dtype=np.uint8)  # not "S10": numpy strips its trailing NUL bytes
        self.status = np.zeros(self.n, dtype=np.int8)
        # a point file counts only if the point its index names has its key: a file of another
        # study, or of this one before its file changed, is left alone
        for key, index, status in store.finished_index():
            if isinstance(index, int) and 0 <= index < self.n and self.status[index] == 0 \
                    and self.make.independent(index).key == key:
                self.keys[index], self.status[index] = memoryview(bytes.fromhex(key)), self.STATUS[status]
        self.kept = (self.status == 1) | ((self.status > 1) & (not retry_failed))
        self.reused = int(self.kept.sum())
        self.todo = self.n - self.reused
        self.engines = set()
        self.not_run = {}

    def not_run_count(self):
        return 0

    def tasks(self, fmu_dir):
        """(task points, carried state) of every point still to run, made as they are taken."""
        for i, values in enumerate(self.study.iter_combinations()):
            if self.kept[i]:
                continue
            p = self.make.independent(i, values)
            self.keys[i] = memoryview(bytes.fromhex(p.key))
            _ensure(self.engines, p, fmu_dir)
            yield [p], None

    def finished(self, rec):
        self.status[rec["index"]] = self.STATUS[rec["status"]]

    def status_of(self, key):
        return None

    def records(self):
        """The finished points' records in the table's order, read from their files."""
        import numpy as np

        for i in np.nonzero(self.status)[0]:
            rec = self.store.read(self.keys[i].tobytes().hex())
            if rec is not None:
                yield rec


class _Lines:
    """The book of a continuation study: its lines are formed from every point at once (a line
    is run in its parameter's order), and a line goes on from the end state stored with the
    last finished point, so the records are kept in memory."""

    def __init__(self, study, store, retry_failed):
        self.study, self.store = study, store
        self.points = expand(study)
        by_key = {p.key: p for p in self.points}
        self.done = {k: r for k, r in store.finished().items() if k in by_key}
        self.plan, self.not_run, self.states = plan(self.points, self.done, retry_failed)
        self.n, self.reused = len(self.points), len(self.done)
        self.todo = sum(len(t) for t in self.plan)
        self.engines = set()

    def not_run_count(self):
        return len(self.not_run)

    def tasks(self, fmu_dir):
        for t, points in enumerate(self.plan):
            for p in points:
                _ensure(self.engines, p, fmu_dir)
            yield points, self.states.get(t)

    def finished(self, rec):
        self.done[rec["key"]] = rec

    def status_of(self, key):
        return self.done.get(key, {}).get("status", "did not finish")

    def records(self):
        for p in self.points:
            rec = self.done.get(p.key)
            if rec is None and p.key in self.not_run:
                rec = _record(self.study, p, {"status": "failed", "failure": "not run", "error": self.not_run[p.key],
                                              "engine": p.engine, "metrics": {}, "warnings": [], "wall_s": None})
            if rec is not None:
                yield rec


def _ensure(engines, p, fmu_dir):
    """The FMUs an engine other than the compiled one needs, built once per engine."""
    if p.engine != "compiled" and p.engine not in engines:
        from systems.engines.run import ensure_fmus
        from systems.model import System

        ensure_fmus(fmu_dir, System.from_dict(p.system))
        engines.add(p.engine)


def _drive(study, pool, tasks, book, fmu_dir, store, bar, caught, result) -> bool:
    """Hand out tasks as the pool takes them and store each finished point; True if stopped by a
    signal.  Only the tasks in flight are held."""
    inflight, reported = {}, {}
    next_id = 0
    stopping = False
    pending = next(tasks, None)
    while pending is not None or pool.busy():
        if caught["n"] >= 2:
            return True
        if caught["n"] and not stopping:
            stopping = True
            pool.stop()  # workers end their lines after the running point
        while pending is not None and not caught["n"] and pool.idle():
            points, state = pending
            t, next_id = next_id, next_id + 1
            inflight[t], reported[t] = points, 0
            pool.submit({"id": t, "points": [_payload(p, study.artefacts, study.replicates) for p in points], "state": state,
                         "carry": study.continuation is not None, "fmu_dir": str(fmu_dir)})
            pending = next(tasks, None)
        if caught["n"] and not pool.busy():
            return True
        for ev in pool.poll(0.2):
            t = ev[1]["id"]
            points = inflight[t]
            if ev[0] == "point":
                _, _, i, outcome, end = ev
                rec = _record(study, points[i], outcome, end)
            elif ev[0] == "lost":
                _, _, i, status, message = ev
                p = points[i]
                rec = _record(study, p, {"status": status, "failure": "run failed", "error": message,
                                         "engine": p.engine, "metrics": {},
                                         "warnings": [], "wall_s": study.run.get("timeout") if status == "timeout"
                                         else None})
            else:  # done: a continuation line that broke leaves the rest of it unrun
                r = reported.pop(t)
                del inflight[t]
                if r < len(points) and r and not caught["n"]:
                    for q in points[r:]:
                        book.not_run[q.key] = (f"not run: point {points[r - 1].index} before it on its continuation "
                                               f"line {book.status_of(points[r - 1].key)}")
                continue
            store.write(rec)
            book.finished(rec)
            reported[t] = i + 1
            result.ran += 1
            bar.update(1)
            if rec["status"] != "ok":
                bar.write(f"point {rec['index']} {rec['status']}: {rec['error'].splitlines()[0] if rec['error'] else ''}")
    return bool(caught["n"])


class _Shape:
    """The table's columns and their arrow types, gathered over the records in one pass that
    holds only the column set: the names kept (study.keep, or every scalar metric in order of
    appearance, a list-valued one as name_0, name_1, ...), the given units' columns, and per
    column the kinds of value seen."""

    TAIL = ["status", "failure", "error", "warnings", "wall_s", "engine", "started_from", "version", "git", "python", "numba", "host",
            "finished_at", "key"]

    def __init__(self, study):
        self.study = study
        self.metric_columns = MetricColumns(study.keep)
        self.given, self.kinds = [], {}
        self.seen_metrics, self.any_ok, self.revisions = set(), False, set()
        self.counts = {"ok": 0, "failed": 0, "timeout": 0}

    def add(self, rec):
        self.metric_columns.add(rec)
        self.seen_metrics.update(rec.get("metrics", {}))
        self.given += [k for k in rec.get("given", {}) if k not in self.given]
        self.any_ok |= rec["status"] == "ok"
        self.counts[rec["status"]] = self.counts.get(rec["status"], 0) + 1
        if rec.get("git"):
            self.revisions.add(str(rec["git"]))
        for col, v in _row(rec, metric_columns([rec], self.study.keep)).items():
            if v is not None:
                self.kinds.setdefault(col, set()).add(_kind(v))

    def metrics(self):
        return self.metric_columns.columns()

    def columns(self):
        cont = ["line", "branch", "pos"] if self.study.continuation else []
        return ["point"] + cont + self.study.swept() + self.given + [c for c, _, _ in self.metrics()] + self.TAIL

    def schema(self):
        import pyarrow as pa

        types = {"bool": pa.bool_(), "int": pa.int64(), "float": pa.float64()}
        fields = []
        for c in self.columns():
            kinds = self.kinds.get(c, set())
            kind = ("float" if not kinds else next(iter(kinds)) if len(kinds) == 1
                    else "float" if kinds <= {"int", "float"} else "str")
            fields.append(pa.field(c, types.get(kind, pa.string())))
        return pa.schema(fields)


def _kind(v):
    return ("bool" if isinstance(v, bool) else "int" if isinstance(v, int) else "float" if isinstance(v, float)
            else "str")


def _row(rec, metrics):
    row = {"point": rec["index"], "line": rec.get("line"), "branch": rec.get("branch"), "pos": rec.get("pos"),
           **rec.get("values", {}), **rec.get("given", {}),
           "status": rec["status"], "failure": rec.get("failure", ""), "error": rec.get("error", ""), "warnings": "; ".join(rec.get("warnings", [])),
           "wall_s": rec.get("wall_s"), "engine": rec.get("engine"), "started_from": rec.get("started_from")}
    for k in ("version", "git", "python", "numba", "host", "finished_at", "key"):
        row[k] = rec.get(k)
    m = rec.get("metrics", {})
    for col, name, j in metrics:
        v = m.get(name)
        if j is not None:
            v = v[j] if isinstance(v, (list, tuple)) and j < len(v) else None
        row[col] = v if isinstance(v, (int, float, bool, str)) or v is None else str(v)
    return row


def _table(study, book, store, result):
    """Two passes over the finished points' records: the first finds the columns and their
    types, the second writes the rows in chunks (store.write_table)."""
    shape = _Shape(study)
    for rec in book.records():
        shape.add(rec)
    unknown = [name for name in (study.keep or []) if name not in shape.seen_metrics]
    if unknown and shape.any_ok:
        print(f"warning: metric(s) {', '.join(unknown)} not among the metrics: {', '.join(sorted(shape.seen_metrics))}",
              file=sys.stderr)
    if len(shape.revisions) > 1:
        print(f"warning: the table mixes points computed at {len(shape.revisions)} code revisions: "
              f"{', '.join(sorted(shape.revisions))} (column git)", file=sys.stderr)
    metrics, columns = shape.metrics(), shape.columns()
    meta = {"study": study.name, "study_file": study.text, "swept": study.swept(),
            "continuation": study.continuation, "points": book.n}
    rows = ({c: r.get(c) for c in columns} for r in (_row(rec, metrics) for rec in book.records()))
    result.table, result.csv = store.write_table(rows, shape.schema(), meta)
    result.counts = shape.counts
