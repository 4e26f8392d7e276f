"""A run written to its files is analysed a block of rows at a time (issue #23 item 3: memory
bounded by the output, not the run).  Here the blocks are made a few dozen rows long, so that
every boundary case occurs hundreds of times, and the run folder's numbers are held against
numpy on the whole arrays read back from the Parquet file, written out in the test: the
metrics, the impacts the samples show, the envelope the plots draw, the Welch spectrum (scipy
on the whole column), and the Parquet file itself against the .npy."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import welch

import systems.results as results_mod
from systems.analysis.meshes import impact_summary
from systems.analysis.metrics import impacts, welch_db_of
from systems.analysis.plots import extremes_of
from systems.engines.compiled import run_compiled
from systems.results import Results, steady
from systems.topologies import driveline

STOP = 0.6  # the rattle starts at about 0.08 s; the window is the run's second half: 3000 rows


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("streamed")
    system = driveline.build(stop=STOP)
    res = run_compiled(system, csv_path=folder / "results.csv")
    assert res.rows is not None  # the file-backed Results the CLI analyses
    res.write_parquet(folder / "results.parquet")
    return system, res, Results.read(folder / "results.parquet"), folder


@pytest.fixture()
def small_blocks(monkeypatch):
    """Blocks of 8 kB: 46 rows of this run's 22 columns."""
    monkeypatch.setattr(results_mod, "CHUNK_BYTES", 8 * 1024)


def _rms(x):
    return float(np.sqrt(np.mean(x * x)))


def _interval(ms_g, ms_f, batches=10):
    """Batch means of RI^2 written out: 10 equal parts of the window, over the flywheel's mean."""
    n = len(ms_g) // batches
    ri2 = np.array([ms_g[b * n:(b + 1) * n].mean() for b in range(batches)]) / ms_f[:n * batches].mean()
    from scipy import stats

    half = stats.t.ppf(0.975, batches - 1) * ri2.std(ddof=1) / np.sqrt(batches)
    return np.sqrt(max(ri2.mean() - half, 0.0)), np.sqrt(ri2.mean() + half)  # a lower bound below 0 reads 0


def test_the_parquet_file_holds_the_npy_rows_to_the_bit(run):
    _, res, back, folder = run
    raw = np.load(folder / "results.npy")
    assert back.time.tobytes() == raw[:, 0].tobytes()
    for i, name in enumerate(res.names):
        assert back[name].tobytes() == raw[:, i + 1].tobytes(), name


def test_the_metrics_read_in_blocks_are_numpy_on_the_whole_arrays(run, small_blocks):
    system, res, back, _ = run
    m = driveline.metrics(res, system)
    w = steady(back, system)
    g, f, phi, x = w["gear.a"], w["flywheel.a"], w["clutch.phi_rel"], w["mesh.x"]
    b, theta12 = system.param("mesh", "b"), system.param("clutch", "theta12")
    rel = 1e-12  # sums of block sums against numpy's pairwise sum of the whole
    assert m["RI"] == pytest.approx(_rms(g) / _rms(f), rel=rel)
    assert m["RI_ci95"] == pytest.approx(_interval(g * g, f * f), rel=1e-9)
    gc, fc = g - g.mean(), f - f.mean()
    assert m["RI_ac"] == pytest.approx(_rms(gc) / _rms(fc), rel=rel)
    assert m["RI_ac_ci95"] == pytest.approx(_interval(gc * gc, fc * fc), rel=1e-9)
    assert m["RI_0.1ms"] == pytest.approx(np.sqrt(np.mean(g * g) / np.mean(f * f)), rel=rel)
    assert m["gear_a_peak_rad_s2"] == np.abs(g).max()
    assert m["clutch_dtheta_range_deg"] == [-phi.max() / driveline.DEG, -phi.min() / driveline.DEG]
    assert m["fraction_separated"] == np.mean((x > -b / 2) & (x < b / 2))
    assert m["fraction_back_flank"] == np.mean(x <= -b / 2)
    assert m["clutch_fraction_drive"] == np.mean(-phi > theta12)
    assert m["clutch_fraction_idle"] == np.mean(np.abs(phi) <= theta12)
    assert m["shaft_speed_mean_rad_s"] == pytest.approx(w["shaft.w"].mean(), rel=rel)
    assert m["rms_dte_m"] == pytest.approx(_rms(x), rel=rel)
    # the every-step mean squares, from their own file, over the rows after the window's start
    es = np.load(res.meta["every_step"].rows[0].path)
    keep = es[:, 0] > w.time[0] + 0.5 * (w.time[1] - w.time[0])
    assert m["RI_every_step"] == pytest.approx(np.sqrt(es[keep, 1].mean() / es[keep, 2].mean()), rel=rel)
    assert m["RI_every_step_ci95"] == pytest.approx(_interval(es[keep, 1], es[keep, 2]), rel=1e-9)
    assert 0.5 < m["fraction_separated"] < 1.0 and m["RI"] > 1.0  # the window rattles: the checks bite


def test_one_block_gives_the_numbers_of_the_same_rows_in_memory(run):
    """A run in memory is one block: its metrics are numpy's own bits on the whole arrays
    (written out here), and the file read in one block gives the same."""
    system, res, back, _ = run
    back.meta = res.meta
    m_mem = driveline.metrics(back, system)
    w = steady(back, system)
    g, f, phi, x = w["gear.a"], w["flywheel.a"], w["clutch.phi_rel"], w["mesh.x"]
    b = system.param("mesh", "b")
    gc, fc = g - g.mean(), f - f.mean()
    assert m_mem["RI"] == _rms(g) / _rms(f)
    assert m_mem["RI_ac"] == _rms(gc) / _rms(fc)
    assert m_mem["RI_0.1ms"] == float(np.sqrt(np.mean(g * g) / np.mean(f * f)))
    assert m_mem["clutch_dtheta_mean_deg"] == float(-phi.mean() / driveline.DEG)
    assert m_mem["rms_dte_m"] == _rms(x)
    assert m_mem["fraction_separated"] == float(((x > -b / 2) & (x < b / 2)).mean())
    assert m_mem["shaft_speed_mean_rad_s"] == float(w["shaft.w"].mean())
    assert len(w.time) * res.rows[0].n_cols * 8 < results_mod.CHUNK_BYTES  # the file is one block too
    assert driveline.metrics(res, system) == m_mem


def test_impacts_seen_in_blocks_are_those_of_the_whole_window(run, monkeypatch):
    system, res, back, _ = run
    w, wf = steady(back, system), steady(res, system)
    b = system.param("mesh", "b")
    whole = impacts(w.time, w["mesh.x"], w["mesh.x_dot"], b)
    p = w["mesh.x"] - b / 2
    first = int(np.nonzero((p[1:] > 0) & (p[:-1] <= 0))[0][0]) + 1  # the first sample inside the drive flank
    n_cols = res.rows[0].n_cols
    for rows in (46, first):  # the second puts a block boundary between the samples of an impact
        monkeypatch.setattr(results_mod, "CHUNK_BYTES", rows * 8 * n_cols)
        s = impact_summary(wf, system)["mesh"]
        for flank in ("drive", "back"):
            assert s[f"{flank}_impacts"] == whole[flank][0].size, rows
            if whole[flank][1].size:
                assert s[f"{flank}_v_impact_max_m_s"] == whole[flank][1].max()
    # without the row before each block, that impact would be lost
    alone = sum(impacts(t, x, v, b)["drive"][0].size for _, t, (x, v) in wf.chunks(["mesh.x", "mesh.x_dot"]))
    assert alone < whole["drive"][0].size
    states, counts = np.unique(np.rint(w["mesh.state"]).astype(int), return_counts=True)
    assert sum(s["time_fraction"].values()) == pytest.approx(1.0)
    assert len(s["time_fraction"]) == states.size and max(s["time_fraction"].values()) == counts.max() / w.time.size


def test_the_envelope_read_in_blocks_keeps_every_columns_extremes(run, small_blocks):
    system, res, back, _ = run
    w, wf = steady(back, system), steady(res, system)
    columns = 100
    t, (y,) = extremes_of(wf, ["mesh.F"], columns)
    whole = w["mesh.F"]
    k = whole.size // columns
    body = whole[:columns * k].reshape(columns, k)
    kept = set(zip(t.tolist(), y.tolist()))
    tt = w.time[:columns * k].reshape(columns, k)
    for c in range(columns):
        lo, hi = np.argmin(body[c]), np.argmax(body[c])
        assert (tt[c, lo], body[c, lo]) in kept and (tt[c, hi], body[c, hi]) in kept
    assert np.all(np.diff(t) > 0) and t[0] == w.time[0] and t[-1] == w.time[-1]
    assert len(t) <= 2 * -(-whole.size // k) + 2  # two per run of k samples, and the ends


def test_the_welch_spectrum_read_in_blocks_is_scipys_on_the_whole_column(run, small_blocks):
    system, res, back, _ = run
    w = steady(back, system)
    f, level, nperseg = welch_db_of(steady(res, system), "gear.a")
    x = w["gear.a"]
    fs = 1.0 / np.mean(np.diff(w.time))
    f0, p0 = welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant",
                   scaling="spectrum")
    assert (len(x) - nperseg) // (nperseg // 2) + 1 > 4  # several calls of four segments each
    np.testing.assert_allclose(f, f0, rtol=1e-9)
    np.testing.assert_allclose(level, 10 * np.log10(p0), rtol=0, atol=1e-9)


def test_blocks_with_an_overlap_lead_with_the_rows_before(run, small_blocks):
    _, res, _, folder = run
    raw = np.load(folder / "results.npy")
    seen = []
    for i, t, (x,) in res.chunks(["mesh.x"], overlap=1):
        pre = min(i, 1)
        assert t.tobytes() == raw[i - pre:i - pre + len(t), 0].tobytes()
        assert x.tobytes() == raw[i - pre:i - pre + len(t), res.names.index("mesh.x") + 1].tobytes()
        seen.append(len(t) - pre)
    assert sum(seen) == len(raw) and len(seen) > 50


def test_the_t_table_is_students_t():
    """metrics.T_975 against scipy.stats (its own implementation, not the stdtrit the table was made from)."""
    from scipy import stats

    from systems.analysis.metrics import t_quantile

    for n in range(2, 33):
        assert t_quantile(n) == pytest.approx(stats.t.ppf(0.975, n - 1), rel=1e-12), n
    assert t_quantile(11, 0.9) == pytest.approx(stats.t.ppf(0.95, 10), rel=1e-12)  # other levels: scipy


def test_a_name_with_dots_keeps_its_own_npy(tmp_path):
    """x.0.5.csv -> x.0.5.npy: two runs in one folder never share the rows' file."""
    from systems.engines.rows import Rows

    for k, name in enumerate(("case.k1.csv", "case.k2.csv")):
        rows = Rows(["a.x"], ["m"], tmp_path / name, every_step=["a.x"])
        rows.add(np.full((3, 1), float(k)), 0, 1, 0.1, np.full((3, 1), float(k)))
        rows.close()
    for k, stem in enumerate(("case.k1", "case.k2")):
        assert np.load(tmp_path / f"{stem}.npy")[:, 1].tolist() == [k] * 3
        assert np.load(tmp_path / f"{stem}.every_step_ms.npy")[:, 1].tolist() == [k] * 3


def test_a_ctrl_c_while_the_writer_catches_up_keeps_every_row(tmp_path):
    """close() waits for the rows handed to the writer through a Ctrl-C, then raises it: the files
    hold every row the engine recorded (the error message says they do)."""
    import signal
    import time

    from systems.engines.rows import Rows

    rows = Rows(["a.x"], ["m"], tmp_path / "r.csv")
    write = rows.csv.append_block

    def slow(t, rec):
        time.sleep(0.05)
        write(t, rec)

    rows.csv.append_block = slow
    for b in range(8):
        rows.add(np.full((10, 1), float(b)), 10 * b, 1, 0.1)

    def interrupt(*_):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.08)
        with pytest.raises(KeyboardInterrupt):
            rows.close()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    rows.close()  # a second close: nothing left to do, no stale error
    assert len(np.load(tmp_path / "r.npy")) == 80
    assert len(Results.read(tmp_path / "r.csv").time) == 80


@pytest.mark.parametrize("block_rows, n, columns", [(17, 5003, 37), (135, 5003, 37), (300, 5003, 37),
                                                     (6000, 5003, 37), (300, 10001, 2400)])
def test_envelope_runs_that_span_blocks(tmp_path, monkeypatch, block_rows, n, columns):
    """Runs of 135 rows read in blocks shorter than a run, equal to it, longer and not a
    multiple of it, and the whole file: the samples kept are those numpy's argmin / argmax over
    each whole run (and the tail) pick, with their times and both signals' values.  10 001 rows
    in 2400 columns: runs of 4, and no stretch of the record is left without a sample (cut into
    2400 runs, the last 401 rows were one run, two samples)."""
    from systems.results import ArrayWriter, RowFile

    rng = np.random.default_rng(7)
    t = np.arange(n) * 1e-3
    data = rng.normal(size=(n, 2))
    data[100:110, 0] = 3.0  # equal maxima: the first one is kept
    w = ArrayWriter(tmp_path / "r.npy", 2)
    w.append_block(t, data)
    w.close()
    res = Results(t, {"a": data[:, 0], "b": data[:, 1]}, {}, rows=(RowFile(tmp_path / "r.npy"), 0, {"a": 1, "b": 2}))
    monkeypatch.setattr(results_mod, "CHUNK_BYTES", block_rows * 3 * 8)
    got_t, (got_a, got_b) = extremes_of(res, ["a", "b"], columns)
    k = n // columns
    want = {0, n - 1}
    for lo in range(0, n, k):  # runs of k rows, the last one shorter
        for c in (0, 1):
            want |= {lo + int(np.argmin(data[lo:lo + k, c])), lo + int(np.argmax(data[lo:lo + k, c]))}
    rows = np.array(sorted(want))
    assert got_t.tolist() == t[rows].tolist()
    assert got_a.tolist() == data[rows, 0].tolist() and got_b.tolist() == data[rows, 1].tolist()
    assert np.diff(rows).max() < 2 * k  # every run holds a kept sample
