"""What every per-paper report script (scripts/report_seed*.py) shares: run a folder of study files
and copy their tables (and, if asked, their per-point artefacts) beside the report, read the tables
back, pick rows and values, format numbers and verdicts, draw a metric per group, write the
markdown (a summary line per figure, a section per figure).

    from systems.studies import report as R
    R.run_studies(Path("studies/seed001"), data, workers=2, artefacts=True)
    tables = R.load_tables(data)                  # stem -> [ok rows], numbers as floats
    R.val(tables["states"], "share_separated", f_mesh=600.0, branch="up")

The figures' own text stays in the scripts: each is a function ctx -> markdown.
"""
from __future__ import annotations

import csv
import json
import math
import os
import shutil
import time
from pathlib import Path

NAN = float("nan")


# ---------------------------------------------------------------- running and reading the tables

def run_studies(studies_dir: Path, data_dir: Path, workers: int, out_root: Path | None = None, artefacts=False,
                thin=None) -> dict:
    """Run every study file of studies_dir (resumable: a rerun keeps what finished), copy each
    results.csv to data_dir/<stem>.csv and, with artefacts, the ok points' artefacts to
    data_dir/<stem>.artefacts.json ({point index: artefacts}, thin(artefacts) applied first).
    timing.json keeps the wall time of the run that computed a study whole."""
    from systems.studies import load, run_study

    data_dir.mkdir(parents=True, exist_ok=True)
    timing = {}
    for path in sorted(studies_dir.glob("*.toml")):
        study = load(path)
        t0 = time.perf_counter()
        res = run_study(study, workers=workers, **({"out": out_root / study.name} if out_root else {}))
        wall = time.perf_counter() - t0
        shutil.copyfile(res.csv, data_dir / f"{path.stem}.csv")
        if artefacts:
            keep = {}
            for row in res.rows:
                rec = _point_record(res, row)
                if row.get("status") == "ok" and rec.get("artefacts"):
                    keep[str(row["point"])] = thin(rec["artefacts"]) if thin else rec["artefacts"]
            if keep:
                (data_dir / f"{path.stem}.artefacts.json").write_text(json.dumps(keep, separators=(",", ":")) + "\n")
        timing[path.stem] = {"wall_s": round(wall, 2), "points": len(res.rows), "workers": workers,
                             "ran": res.ran, "reused": res.reused, "counts": dict(res.counts)}
    timing.update(run_fits(studies_dir / "fits", data_dir, workers, out_root))
    old = data_dir / "timing.json"
    kept = json.loads(old.read_text()) if old.exists() else {}
    for stem, t in timing.items():
        # a rerun that found points done measures nothing: keep the timing of the run that computed them all
        if t["reused"] == 0:
            kept[stem] = t
    old.write_text(json.dumps(kept, indent=1) + "\n")
    return timing


def _point_record(res, row) -> dict:
    path = Path(res.table).parent / "points" / f"{row['key']}.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def _num(v):
    if v is None or v == "":
        return NAN
    try:
        return float(v)
    except ValueError:
        return v


def load_tables(data_dir: Path) -> dict:
    """stem -> the ok rows of data_dir/<stem>.csv, numbers as floats; a row's artefacts (from
    <stem>.artefacts.json, where there is one) under the key "artefacts"."""
    tables = {}
    for path in sorted(data_dir.glob("*.csv")):
        art = data_dir / f"{path.stem}.artefacts.json"
        arts = json.loads(art.read_text()) if art.exists() else {}
        with open(path, newline="") as f:
            rows = [{k: _num(v) for k, v in row.items()} for row in csv.DictReader(f) if row.get("status") == "ok"]
        for r in rows:
            a = arts.get(str(int(r["point"]))) if isinstance(r.get("point"), float) else None
            if a is not None:
                r["artefacts"] = a
        tables[path.stem] = rows
    return tables


def rows_where(rows, **cond):
    return [r for r in rows if all(_close(r.get(k, NAN), v) for k, v in cond.items())]


def _close(a, b):
    if isinstance(b, str):
        return a == b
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


def run_fits(fits_dir: Path, data_dir: Path, workers: int, out_root: Path | None = None) -> dict:
    """Run every fit file of fits_dir (a study file with a [fit] table; resumable: a rerun takes
    the evaluations it has) and copy its fit.json, fit.png and slices.png to
    data_dir/fits/<stem>.*, where load_fits reads them.  Returns their timing, as run_studies'."""
    from systems.studies import load
    from systems.studies.fit import run_fit
    from systems.studies.study import default_out

    timing = {}
    for path in sorted(fits_dir.glob("*.toml")) if fits_dir.is_dir() else []:
        study = load(path)
        out = (out_root / "fits" / study.name) if out_root else default_out(study).parent.parent / "fits" / study.name
        t0 = time.perf_counter()
        summary = run_fit(study, out, workers=workers, progress=False)
        keep = data_dir / "fits"
        keep.mkdir(parents=True, exist_ok=True)
        for name in ("fit.json", "fit.png", "slices.png"):
            if (out / name).exists():
                shutil.copyfile(out / name, keep / f"{path.stem}.{name}")
        search = summary["search"]
        # reused: the evaluations the search asked for again and took from evals.jsonl (a rerun's timing is not kept)
        timing[f"fits/{path.stem}"] = {"wall_s": round(time.perf_counter() - t0, 2), "points": search["evaluations"],
                                       "workers": workers, "reused": search["reused"]}
    return timing


def load_fits(data_dir: Path) -> dict:
    """stem -> the fit.json a report's fit left in data_dir/fits/ (run_fits)."""
    return {p.name[:-len(".fit.json")]: json.loads(p.read_text())
            for p in sorted((data_dir / "fits").glob("*.fit.json"))}


def fit_paragraph(ctx, stem, si_units=None) -> str:
    """The markdown of a report's fit: each free parameter's best value, range and source and
    whether the targets pin it (its 95 % slice), the targets against the model at the best set,
    the chi-square and the worst miss; '' where the fit has not run.  A free parameter is shown
    in the unit its fit file gives it, else in SI with si_units' name for it."""
    f = ctx.get("fits", {}).get(stem)
    if not f:
        return ""
    given = f.get("best_given", {})
    lines = ["| free parameter | best | range | 95 % slice (chi-square + 3.84) | range's source |", "|---|---|---|---|---|"]
    loose_jagged = []
    for p in f["free"]:
        name, unit = p["name"], p.get("unit") or (si_units or {}).get(p["name"], "(SI)")
        scale = (f["best"][name] / given[name]) if name in given and given[name] else 1.0
        best = f"{fmt(f['best'][name] / scale, 4)} {unit}"
        lo, hi = p["slice_ci95"]
        sl = (f"[{'the range' + chr(39) + 's bottom' if lo is None else fmt(lo / scale, 4)}, "
              f"{'the range' + chr(39) + 's top' if hi is None else fmt(hi / scale, 4)}]")
        grid = (f.get("slices") or {}).get(name)
        if grid:  # a jagged loss (a chaotic metric): grid points outside the interval that are within it too
            level = f["chi2"] + 3.84
            inside = [x for x, v in zip(grid["x"], grid["loss"]) if v is not None and v <= level]
            away = [x for x in inside if (lo is not None and x < lo) or (hi is not None and x > hi)]
            if away:
                sl += (f"; but the slice's grid is within it also at {', '.join(fmt(x / scale, 3) for x in away)}: "
                       f"the loss is jagged, {name} is not pinned over {fmt(min(inside) / scale, 3)}-"
                       f"{fmt(max(inside) / scale, 3)}")
                loose_jagged.append(name)
        lines.append(f"| {name} | {best} | {fmt(p['range'][0] / scale, 4)}-{fmt(p['range'][1] / scale, 4)} {unit} | "
                     f"{sl} | {p['source']} |")
    targets = ["| target (at) | metric | read | sigma | model at the best set |", "|---|---|---|---|---|"]
    for t in f["targets"]:
        at = ", ".join(f"{k} = {v:g}" for k, v in t["at"].items()) or "-"
        targets.append(f"| {at} | `{t['metric']}` | {fmt(t['value'], 4)} | {fmt(t['sigma'], 2)} | {fmt(t['model'], 4)} |")
    per = f", {fmt(f['chi2_per_dof'], 3)} per degree of freedom" if f.get("chi2_per_dof") is not None else \
        f" with {len(f['targets'])} targets for {len(f['free'])} free parameters (no degree of freedom left)"
    s = f["search"]
    img_note = ""
    for kind in ("fit.png", "slices.png"):  # drawn by the fit, linked where run_fits keeps them
        src = ctx["data"] / "fits" / f"{stem}.{kind}" if "data" in ctx else None
        if src is not None and src.exists():
            rel = Path(os.path.relpath(src, ctx["out"].parent)).as_posix()
            img_note += f"![{stem} {kind[:-4]}]({rel})\n"
    worst = max(f["targets"], key=lambda t: abs(t["model"] - t["value"]) / t["sigma"])
    miss = abs(worst["model"] - worst["value"]) / worst["sigma"]
    loose = [p["name"] for p in f["free"] if None in p["slice_ci95"] or p["name"] in loose_jagged]
    tail = (f" The worst target is missed by {fmt(miss, 3)} sigma ({fmt(worst['model'], 4)} against "
            f"{fmt(worst['value'], 4)} at {', '.join(f'{k} = {v:g}' for k, v in worst['at'].items()) or 'the base point'})"
            + (f"; {', '.join(loose)} not pinned by the targets (a slice reaches its range's end, or its "
                 "loss is jagged)" if loose else "") + ".")
    return (f"Fitted (`{ctx.get('studies', 'studies')}/fits/{stem}.toml`, {s['method']} seeded {s['seed']}, "
            f"{s['evaluations']} evaluations; loss {f['loss']}):\n\n" + "\n".join(lines) + "\n\n"
            + "\n".join(targets) + f"\n\nchi-square {fmt(f['chi2'], 4)}{per}.{tail}\n\n" + img_note)


def nanmax(xs):
    xs = [x for x in xs if isinstance(x, float) and not math.isnan(x)]
    return max(xs) if xs else NAN


def nanmin(xs):
    xs = [x for x in xs if isinstance(x, float) and not math.isnan(x)]
    return min(xs) if xs else NAN


def mean(xs):
    xs = [x for x in xs if isinstance(x, float) and not math.isnan(x)]
    return sum(xs) / len(xs) if xs else NAN


# ---------------------------------------------------------------- verdicts read against the intervals
#
# A claim is judged on the points' 95 % intervals, not their values: it agrees only where every
# interval lies on the claim's side, disagrees only where an interval lies wholly on the other
# side, and is UNDECIDED where an interval holds both (issue #25: "agree" or "disagree" only
# when the intervals exclude the other).  The batch-means intervals are themselves a lower bound
# on a point's scatter (docs/convergence.md), so an agreement read here is the most that can be
# said, never more.  A metric the tables keep without an interval (a count, a fraction) is its
# own interval.  None: no data.

UNDECIDED = "undecided"


def verdict(ok, none="no data"):
    """none: why a claim without an answer has none (no data; the points it needs are unsettled)."""
    if ok is UNDECIDED:
        return "**undecided** (an interval holds both sides)"
    return "**agrees**" if ok is True else "**disagrees**" if ok is False else f"**not decided** ({none})"


def check(x, cond):
    return None if not isinstance(x, float) or math.isnan(x) else bool(cond(x))


def span(row, y):
    """(low, value, high) of a row's metric y: its 95 % interval (y_ci95_0, y_ci95_1) around
    it, or the value three times where the table has no interval; None where y is missing."""
    v = row.get(y, NAN) if row else NAN
    if not isinstance(v, float) or math.isnan(v):
        return None
    lo, hi = row.get(y + "_ci95_0", NAN), row.get(y + "_ci95_1", NAN)
    if not (isinstance(lo, float) and isinstance(hi, float)) or math.isnan(lo) or math.isnan(hi):
        return v, v, v
    return min(lo, v), v, max(hi, v)


def span_at(rows, y, **where):
    """span() of y in the first row matching where (rows_where), None if there is none."""
    sel = rows_where(rows, **where)
    return span(sel[0], y) if sel else None


def mean_span(rows, y):
    """The mean of the rows' y with an interval taken as the mean of their bounds: as if the
    points' errors went together, wider than independent errors would give (the safe side for
    a verdict that must exclude)."""
    spans = [s for s in (span(r, y) for r in rows) if s is not None]
    if not spans:
        return None
    return tuple(sum(s[i] for s in spans) / len(spans) for i in range(3))


def point(x):
    """A number as a span without an interval (None for nan)."""
    return None if not isinstance(x, float) or math.isnan(x) else (x, x, x)


def greater(a, b):
    """a > b for spans: True where a's interval lies above b's, False where below, else UNDECIDED."""
    if a is None or b is None:
        return None
    if a[0] > b[2]:
        return True
    if a[2] < b[0]:
        return False
    return UNDECIDED


def every(oks):
    """All of the claims: False if one is, else None if one has no data, UNDECIDED if one is, else True."""
    oks = list(oks)
    if not oks or any(o is None for o in oks) and not any(o is False for o in oks):
        return None
    if any(o is False for o in oks):
        return False
    return UNDECIDED if any(o is UNDECIDED for o in oks) else True


def _spans(rows, y):
    return [s for s in (span(r, y) for r in rows) if s is not None]  # rows without y skipped (nanmax's way)


def below(rows, y, bound):
    """Every row's y below bound (None: no row has y)."""
    spans = _spans(rows, y)
    return every(greater(point(float(bound)), s) for s in spans) if spans else None


def above(rows, y, bound):
    """Every row's y above bound (None: no row has y)."""
    spans = _spans(rows, y)
    return every(greater(s, point(float(bound))) for s in spans) if spans else None


# ---------------------------------------------------------------- plots and markdown

def plot_lines(rows, x, y, group, path, xlabel, ylabel, title, logx=False, xscale=1.0, band=True, hline=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
    """The sentence for a figure whose tables are not there: which study files to run, and how."""
    gone = [n for n in names if not ctx["tables"].get(n)]
    if gone:
        seed = ctx.get("seed", "seed004")
        studies = ctx.get("studies", f"studies/{seed}")
        command = ctx.get("command", f"python scripts/report_{seed}.py")
        return ("No table for " + ", ".join(f"`{studies}/{n}.toml`" for n in gone)
                + f": run `{command} --run`.\n")
    return None


CLASSES = {
    "a": "(a) the paper contradicts its own equations or parameters",
    "b": "(b) the paper leaves a value out, and a value it leaves out explains the figure",
    "c": "(c) a model gap",
    "?": "(?) not classified yet: neither a fit nor the arithmetic decides it",
}


def claim(ctx, figure, text, ok, ours, cls="", why="", fitted="-", none="no data"):
    """Records one of the paper's claims for the report's table of claims (issue #25 item 4):
    what the paper says, ours at the defaults, ours at the fitted set ('-': no fit), the verdict
    (verdict()'s True/False/UNDECIDED/None) and, where it does not agree, its class (CLASSES'
    key) and why in a line (the figure's section has the arithmetic).  Returns verdict(ok)."""
    if cls and cls not in CLASSES:
        raise ValueError(f"claim {text!r}: class {cls!r}; known: {', '.join(CLASSES)}")
    ctx.setdefault("claims", []).append({"figure": figure, "claim": text, "ok": ok, "ours": ours,
                                         "fitted": fitted, "class": cls, "why": why})
    return verdict(ok, none)


def claims_table(ctx) -> str:
    """The table of every claim recorded by claim(), '' where none was."""
    rows = ctx.get("claims") or []
    if not rows:
        return ""
    word = {True: "agrees", False: "disagrees", UNDECIDED: "undecided", None: "not decided"}
    out = ["| figure | the paper's claim | ours at the defaults | at the fitted set | verdict | class | why |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['figure']} | {r['claim']} | {r['ours']} | {r['fitted']} | {word[r['ok']]} | "
                   f"{r['class'] and '(' + r['class'] + ')' or '-'} | {r['why'] or '-'} |")
    legend = "; ".join(CLASSES.values())
    return ("\n## Every claim, judged\n\nEach claim of the paper that this report judges, as its figure's section "
            f"judges it (the section has the numbers and the arithmetic). Classes of what does not agree (or of what "
            f"qualifies an agreement): {legend}; '-' where the claim agrees and nothing qualifies it.\n\n" + "\n".join(out) + "\n")


def summary_line(title, body):
    marks = [s for s in ("**agrees**", "**disagrees**", "**undecided**", "**not decided**") if s in body]
    counts = {m: body.count(m) for m in marks}
    return f"| {title.split(':')[0]} | " + ", ".join(f"{n} {m.strip('*')}" for m, n in counts.items()) + " |"


def write_report(figures, header, data_dir: Path, out: Path, img_dir: Path, studies: str, command: str,
                 unsummarised=("Speed",), extra=None) -> Path:
    """header + a summary line per figure + a section per figure; figures: [(title, fn(ctx))];
    extra: what a report's figures read besides the tables and the timing (into ctx)."""
    img_dir.mkdir(parents=True, exist_ok=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    timing_file = data_dir / "timing.json"
    ctx = {"tables": load_tables(data_dir), "fits": load_fits(data_dir), "data": data_dir,
           "img": img_dir, "out": out, "studies": studies, "command": command,
           "timing": json.loads(timing_file.read_text()) if timing_file.exists() else {}, **(extra or {})}
    sections = [(title, fn(ctx)) for title, fn in figures]
    text = header + "\n".join(summary_line(t, b) for t, b in sections
                              if not any(u in t for u in unsummarised)) + "\n" + claims_table(ctx)
    for title, body in sections:
        text += f"\n## {title}\n\n{body.strip()}\n"
    out.write_text(text)
    return out


def arguments(doc: str, seed: str, repo: Path):
    """The command line every report script shares (--run, --workers, --studies, --data, --out,
    --img, --runs) with its defaults for seed ("seed004": studies/seed004/, docs/studies/...)."""
    import argparse

    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--run", action="store_true", help="run the study files first (resumable)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--studies", type=Path, default=repo / "studies" / seed)
    ap.add_argument("--data", type=Path, default=repo / "docs" / "studies" / "data" / seed)
    ap.add_argument("--out", type=Path, default=repo / "docs" / "studies" / f"{seed}.md")
    ap.add_argument("--img", type=Path, default=None, help="default: img/ beside --out")
    ap.add_argument("--runs", type=Path, default=None, help="the study folders' parent (default: runs/studies/)")
    return ap


def main(argv, doc: str, seed: str, repo: Path, write, run_options=None, more_arguments=None, after_run=None):
    """What every report script's main does: its command line (arguments, plus more_arguments(ap)),
    the study files run first with --run (run_studies with run_options), after_run(a) where a
    report has more to compute, then write(data, out, img)."""
    ap = arguments(doc, seed, repo)
    if more_arguments:
        more_arguments(ap)
    a = ap.parse_args(argv)
    if a.run:
        run_studies(a.studies, a.data, a.workers, a.runs, **(run_options or {}))
    if after_run:
        after_run(a)
    path = write(a.data, a.out, a.img or a.out.parent / "img")
    print(f"wrote {path}")
    return 0


def peaks(rows, x, y, rise=0.05):
    """Local maxima of y(x): above both neighbours by more than `rise` of the value."""
    sel = sorted(rows, key=lambda r: r[x])
    out = []
    for a, b, c in zip(sel, sel[1:], sel[2:]):
        if b[y] > (1 + rise) * a[y] and b[y] > (1 + rise) * c[y]:
            out.append((b[x], b[y]))
    return out
