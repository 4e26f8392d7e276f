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
import signal
import sys
from dataclasses import dataclass, field
from pathlib import Path

from systems.studies.points import Point, expand
from systems.studies.spec import Study
from systems.studies.store import Store, metric_columns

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
    rows: list = field(default_factory=list)


def default_out(study: Study) -> Path:
    return REPO / "runs" / "studies" / study.name


def _payload(p: Point, artefacts=None) -> dict:
    out = {"key": p.key, "system": p.system, "base_dir": p.base_dir, "engine": p.engine}
    if artefacts:
        out["artefacts"] = artefacts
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
           "line": p.line, "branch": p.branch, "pos": p.pos, **outcome,
           "finished_at": _dt.datetime.now().isoformat(timespec="seconds")}
    if p.line is not None:
        rec["end_state"] = end_state
    return rec


def run_study(study: Study, out=None, workers=None, scheduler=None, fmu_dir=None, retry_failed=False,
              progress=True) -> StudyResult:
    import os

    out = Path(out) if out else default_out(study)
    fmu_dir = Path(fmu_dir) if fmu_dir else REPO / "fmus"
    points = expand(study)
    by_key = {p.key: p for p in points}
    store = Store(out)
    store.write_study(study.text)
    done = {k: r for k, r in store.finished().items() if k in by_key}
    tasks, not_run, states = plan(points, done, retry_failed)
    todo = sum(len(t) for t in tasks)
    if any(p.engine != "compiled" for t in tasks for p in t):
        from systems.engines.run import ensure_fmus
        from systems.model import System

        for engine_point in {p.engine: p for t in tasks for p in t}.values():
            if engine_point.engine != "compiled":
                ensure_fmus(fmu_dir, System.from_dict(engine_point.system))
    print(f"study {study.name}: {len(points)} points, {len(done)} finished before, {todo} to run -> {out}",
          file=sys.stderr)
    result = StudyResult(out, None, None, reused=len(done))
    timeout = study.run.get("timeout")
    carry = study.continuation is not None
    if tasks:
        from tqdm import tqdm

        pool = None
        bar = tqdm(total=len(points), initial=len(points) - todo - len(not_run), unit="point", desc=study.name,
                   file=sys.stderr, disable=not progress, mininterval=0.5)
        try:
            with _signals() as caught:
                from systems.studies.pool import DaskPool, LocalPool

                pool = (DaskPool(scheduler, timeout) if scheduler is not None
                        else LocalPool(min(workers or os.cpu_count() or 1, len(tasks)), timeout))
                result.interrupted = _drive(study, pool, tasks, states, carry, fmu_dir, store, done, not_run,
                                            bar, caught, result)
        finally:
            bar.close()
            if pool is not None:
                pool.close(kill=result.interrupted)
    _table(study, points, done, not_run, store, result)
    return result


def _drive(study, pool, tasks, states, carry, fmu_dir, store, done, not_run, bar, caught, result) -> bool:
    """Hand out tasks and store each finished point; True if stopped by a signal."""
    queue = list(range(len(tasks)))
    reported = {}
    stopping = False
    while queue or pool.busy():
        if caught["n"] >= 2:
            return True
        if caught["n"] and not stopping:
            stopping = True
            pool.stop()  # workers end their lines after the running point
        while queue and not caught["n"] and pool.idle():
            t = queue.pop(0)
            reported[t] = 0
            pool.submit({"id": t, "points": [_payload(p, study.artefacts) for p in tasks[t]], "state": states.get(t), "carry": carry,
                         "fmu_dir": str(fmu_dir)})
        if caught["n"] and not pool.busy():
            return True
        for ev in pool.poll(0.2):
            t = ev[1]["id"]
            points = tasks[t]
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
                r = reported[t]
                if r and not caught["n"]:
                    prev = done.get(points[r - 1].key, {})
                    for q in points[r:]:
                        not_run[q.key] = (f"not run: point {points[r - 1].index} before it on its continuation "
                                          f"line {prev.get('status', 'did not finish')}")
                continue
            store.write(rec)
            done[rec["key"]] = rec
            reported[t] = i + 1
            result.ran += 1
            bar.update(1)
            if rec["status"] != "ok":
                bar.write(f"point {rec['index']} {rec['status']}: {rec['error'].splitlines()[0] if rec['error'] else ''}")
    return bool(caught["n"])


def _columns(study, records):
    swept = study.swept()
    given = []
    for r in records:
        given += [k for k in r.get("given", {}) if k not in given]
    cont = ["line", "branch", "pos"] if study.continuation else []
    metrics = metric_columns(records, study.keep)
    tail = ["status", "failure", "error", "warnings", "wall_s", "engine", "version", "git", "python", "numba", "host",
            "finished_at", "key"]
    return ["point"] + cont + swept + given + [c for c, _, _ in metrics] + tail, metrics


def _row(rec, metrics):
    row = {"point": rec["index"], "line": rec.get("line"), "branch": rec.get("branch"), "pos": rec.get("pos"),
           **rec.get("values", {}), **rec.get("given", {}),
           "status": rec["status"], "failure": rec.get("failure", ""), "error": rec.get("error", ""), "warnings": "; ".join(rec.get("warnings", [])),
           "wall_s": rec.get("wall_s"), "engine": rec.get("engine")}
    for k in ("version", "git", "python", "numba", "host", "finished_at", "key"):
        row[k] = rec.get(k)
    m = rec.get("metrics", {})
    for col, name, j in metrics:
        v = m.get(name)
        if j is not None:
            v = v[j] if isinstance(v, (list, tuple)) and j < len(v) else None
        row[col] = v if isinstance(v, (int, float, bool, str)) or v is None else str(v)
    return row


def _table(study, points, done, not_run, store, result):
    records = []
    for p in points:
        rec = done.get(p.key)
        if rec is None and p.key in not_run:
            rec = _record(study, p, {"status": "failed", "failure": "not run", "error": not_run[p.key],
                                     "engine": p.engine, "metrics": {},
                                     "warnings": [], "wall_s": None})
        if rec is not None:
            records.append(rec)
    columns, metrics = _columns(study, records)
    unknown = [name for name in (study.keep or []) if not any(name in r.get("metrics", {}) for r in records)
               and any(r["status"] == "ok" for r in records)]
    if unknown:
        known = sorted({k for r in records for k in r.get("metrics", {})})
        print(f"warning: metric(s) {', '.join(unknown)} not among the metrics: {', '.join(known)}", file=sys.stderr)
    rows = [_row(r, metrics) for r in records]
    revisions = sorted({str(r.get("git")) for r in records if r.get("git")})
    if len(revisions) > 1:
        print(f"warning: the table mixes points computed at {len(revisions)} code revisions: {', '.join(revisions)} "
              "(column git)", file=sys.stderr)
    meta = {"study": study.name, "study_file": study.text, "swept": study.swept(),
            "continuation": study.continuation, "points": len(points)}
    result.table, result.csv = store.write_table(rows, columns, meta)
    result.rows = rows
    result.counts = {s: sum(1 for r in rows if r["status"] == s) for s in ("ok", "failed", "timeout")}
