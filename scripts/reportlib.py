"""What the per-paper study reports (scripts/report_seed*.py) share: running a folder of study files
into copied tables, reading them back, picking rows, formatting numbers, verdicts, line plots and
markdown tables.  Each report keeps its figures' sections; this module has no paper in it.
"""
from __future__ import annotations

import csv
import json
import math
import shutil
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NAN = float("nan")


# ---------------------------------------------------------------- running and reading the tables

def run_studies(studies_dir: Path, data_dir: Path, workers: int, out_root: Path | None = None) -> None:
    """Run every study file of studies_dir (resumable), copy its results.csv into data_dir and keep
    the wall time of each study that computed all its points in data_dir/timing.json."""
    from systems.studies import load, run_study

    data_dir.mkdir(parents=True, exist_ok=True)
    timing = {}
    for path in sorted(studies_dir.glob("*.toml")):
        study = load(path)
        t0 = time.perf_counter()
        res = run_study(study, workers=workers, **({"out": out_root / study.name} if out_root else {}))
        wall = time.perf_counter() - t0
        shutil.copyfile(res.csv, data_dir / f"{path.stem}.csv")
        timing[path.stem] = {"wall_s": round(wall, 2), "points": len(res.rows), "workers": workers,
                             "ran": res.ran, "reused": res.reused, "counts": dict(res.counts)}
    old = data_dir / "timing.json"
    kept = json.loads(old.read_text()) if old.exists() else {}
    for stem, t in timing.items():
        # a rerun that found points done measures nothing: keep the timing of the run that computed them all
        if t["reused"] == 0:
            kept[stem] = t
    old.write_text(json.dumps(kept, indent=1) + "\n")


def _num(v):
    if v is None or v == "":
        return NAN
    try:
        return float(v)
    except ValueError:
        return v


def load_tables(data_dir: Path) -> dict:
    tables = {}
    for path in sorted(data_dir.glob("*.csv")):
        with open(path, newline="") as f:
            tables[path.stem] = [{k: _num(v) for k, v in row.items()} for row in csv.DictReader(f)
                                 if row.get("status") == "ok"]
    return tables


def rows_where(rows, **cond):
    return [r for r in rows if all(_close(r.get(k, NAN), v) for k, v in cond.items())]


def _close(a, b):
    return isinstance(a, float) and abs(a - b) <= 1e-9 * max(1.0, abs(b))


def val(rows, key, **cond):
    sel = rows_where(rows, **cond)
    return sel[0].get(key, NAN) if sel else NAN


def values(rows, key):
    return sorted({r[key] for r in rows if isinstance(r.get(key), float) and not math.isnan(r[key])})


def fmt(x, nd=3):
    if not isinstance(x, float) or math.isnan(x):
        return "-"
    return f"{x:.{nd}g}"


def nanmax(xs):
    xs = [x for x in xs if isinstance(x, float) and not math.isnan(x)]
    return max(xs) if xs else NAN


def nanmin(xs):
    xs = [x for x in xs if isinstance(x, float) and not math.isnan(x)]
    return min(xs) if xs else NAN


def mean(xs):
    xs = [x for x in xs if isinstance(x, float) and not math.isnan(x)]
    return sum(xs) / len(xs) if xs else NAN


def verdict(ok):
    return "**agrees**" if ok is True else "**disagrees**" if ok is False else "**not decided** (no data)"


def check(x, cond):
    return None if not isinstance(x, float) or math.isnan(x) else bool(cond(x))


# ---------------------------------------------------------------- plots and tables

def plot_lines(rows, x, y, group, path, xlabel, ylabel, title, logx=False, xscale=1.0, band=True, hline=None):
    fig, ax = plt.subplots(figsize=(7, 4))
    groups = values(rows, group) if group else [None]
    for g in groups:
        sel = sorted(rows_where(rows, **{group: g}) if group else rows, key=lambda r: r[x])
        xs = [r[x] * xscale for r in sel]
        ax.plot(xs, [r.get(y, NAN) for r in sel], "o-", ms=3, label=f"{group} {g:g}" if group else None)
        lo, hi = [r.get(y + "_ci95_0", NAN) for r in sel], [r.get(y + "_ci95_1", NAN) for r in sel]
        if band and not all(math.isnan(v) for v in lo):
            ax.fill_between(xs, lo, hi, alpha=0.15)
    if hline is not None:
        ax.axhline(hline[0], color="k", ls="--", lw=0.8, label=hline[1])
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    if group or hline:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def grid_table(rows, x, group, cell, xname, xscale=1.0, groups_label="gear"):
    """A markdown table: one row per x value, one column per group, cell(row) in each."""
    gs = values(rows, group)
    out = [f"| {xname} | " + " | ".join(f"{groups_label} {g:g}" for g in gs) + " |",
           "|---|" + "---|" * len(gs)]
    for xv in values(rows, x):
        cells = []
        for g in gs:
            sel = rows_where(rows, **{x: xv, group: g})
            cells.append(cell(sel[0]) if sel else "-")
        out.append(f"| {fmt(xv * xscale, 4)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def img(ctx, path):
    return f"![{path.stem}]({path.relative_to(ctx['out'].parent).as_posix()})"


def missing(ctx, *names):
    """The sentence for a section whose tables are absent (ctx["seed"]: "seed004", ...), or None."""
    gone = [n for n in names if not ctx["tables"].get(n)]
    if gone:
        seed = ctx.get("seed", "seed004")
        return ("No table for " + ", ".join(f"`studies/{seed}/{n}.toml`" for n in gone)
                + f": run `python scripts/report_{seed}.py --run`.\n")
    return None


def summary_line(title, body):
    marks = [s for s in ("**agrees**", "**disagrees**", "**not decided**") if s in body]
    counts = {m: body.count(m) for m in marks}
    return f"| {title.split(':')[0]} | " + ", ".join(f"{n} {m.strip('*')}" for m, n in counts.items()) + " |"
