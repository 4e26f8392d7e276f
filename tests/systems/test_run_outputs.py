"""What a run folder shows a rattle engineer: Welch spectra in dB, impact statistics, plots drawn
from the metrics' window and relative to the flanks.  Each check is against numbers derived here
(analytic spectra of sines, a piecewise-linear impact sequence), not against the code's earlier
output; the plots are checked by the data they drew, not by pixels."""
from __future__ import annotations

import math

import numpy as np
import pytest

from systems import topologies
from systems.analysis.metrics import impact_statistics, welch_db
from systems.analysis.plots import make_plots
from systems.results import Results


# -- Welch spectra --------------------------------------------------------------------------------
def test_welch_puts_sines_at_their_frequencies_and_rms_levels():
    """Sines on bins of the segment length: the power spectrum holds A^2/2 at f, so the level is
    20 log10(A / sqrt(2) / ref) dB; a sine 40 dB lower reads 40 dB lower."""
    fs, n = 1024.0, 2 ** 14
    t = np.arange(n) / fs
    parts = ((50.0, 1.0, 0.3), (120.5, 0.01, 1.0), (300.0, 0.25, 0.0))  # f [Hz], A [m], phase
    x = 3.0 + sum(A * np.sin(2 * math.pi * f * t + p) for f, A, p in parts)
    f, level, nperseg = welch_db(t, x, ref=1e-6)
    assert nperseg == 2048 and f[1] - f[0] == pytest.approx(0.5)
    for fk, A, _ in parts:
        i = int(np.argmin(abs(f - fk)))
        assert level[i] == pytest.approx(20 * math.log10(A / math.sqrt(2) / 1e-6), abs=0.05)
        assert level[i] == level[max(i - 3, 0):i + 4].max()  # the peak is at f
    peaks = f[(level > level.max() - 60) & (np.r_[0, np.diff(level)] > 0) & (np.r_[np.diff(level), 0] < 0)]
    assert sorted(peaks) == [50.0, 120.5, 300.0]
    assert level[0] < level.max() - 100  # the mean (3 m) is removed


# -- impacts ---------------------------------------------------------------------------------------
def bouncing(b, A, speeds, dt):
    """x(t) straight between -A and +A (A > b/2) with the k-th crossing of the gap at speeds[k]:
    an analytic sequence with one impact per crossing, drive flank on the way up."""
    knots_t, knots_x, t = [0.0], [-A], 0.0
    for k, v in enumerate(speeds):
        t += 2 * A / v
        knots_t.append(t)
        knots_x.append(A if k % 2 == 0 else -A)
    time = np.arange(0.0, t, dt)
    x = np.interp(time, knots_t, knots_x)
    seg = np.minimum(np.searchsorted(knots_t, time, side="right") - 1, len(speeds) - 1)
    x_dot = np.where(seg % 2 == 0, 1.0, -1.0) * np.asarray(speeds)[seg]
    return time, x, x_dot, np.asarray(knots_t)


def test_impact_statistics_count_an_analytic_sequence_exactly():
    b, A, dt = 1e-4, 0.8e-4, 1e-6
    speeds = [0.02, 0.01, 0.04, 0.03, 0.016, 0.05, 0.025]
    t, x, x_dot, knots = bouncing(b, A, speeds, dt)
    state = np.where(x > b / 2, 1, np.where(x < -b / 2, -2, 0))
    counter = np.cumsum(np.r_[0, (np.diff(np.sign(state)) != 0) & (state[1:] != 0)])  # the mesh's own count
    counter[-1] += 1  # one contact too short for the samples
    s = impact_statistics(t, x, x_dot, b, state=state, counter=counter)
    drive, back = speeds[0::2], speeds[1::2]
    duration = t[-1] - t[0]
    assert (s["drive_impacts"], s["back_impacts"]) == (len(drive), len(back))
    assert s["drive_impacts_per_s"] == len(drive) / duration and s["back_impacts_per_s"] == len(back) / duration
    assert s["drive_v_impact_max_m_s"] == max(drive) and s["back_v_impact_max_m_s"] == max(back)
    assert s["drive_v_impact_mean_m_s"] == pytest.approx(np.mean(drive), rel=1e-14)
    assert s["back_v_impact_mean_m_s"] == pytest.approx(np.mean(back), rel=1e-14)
    # every straight run from one end to the other spends (A - b/2) / (2 A) of its time beyond each flank
    flank = (A - b / 2) / (2 * A)
    frac = s["time_fraction"]
    assert frac["drive_single"] == pytest.approx(flank, abs=20 * dt / duration)
    assert frac["back_double"] == pytest.approx(flank, abs=20 * dt / duration)
    assert frac["separated"] == pytest.approx(1 - 2 * flank, abs=20 * dt / duration)
    assert sum(frac.values()) == pytest.approx(1.0)
    assert s["impacts_counted_by_mesh"] == len(speeds) + 1 and s["impacts_between_samples"] == 1


def test_impact_times_are_where_the_flanks_are_crossed():
    from systems.analysis.metrics import impacts

    b, A = 1e-4, 0.8e-4
    speeds = [0.02, 0.01, 0.04]
    t, x, x_dot, knots = bouncing(b, A, speeds, 1e-6 * math.pi)  # samples off the crossings
    hits = impacts(t, x, x_dot, b)
    # up from -A at speed v: x = b/2 after (A + b/2) / v
    assert hits["drive"][0] == pytest.approx([knots[0] + (A + b / 2) / speeds[0], knots[2] + (A + b / 2) / speeds[2]],
                                             rel=1e-12)
    assert hits["back"][0] == pytest.approx([knots[1] + (A + b / 2) / speeds[1]], rel=1e-12)


# -- plots from the steady window ---------------------------------------------------------------------
def synthetic(system):
    """Results with every recorded output of the system: a slow sine plus a tone, over the run."""
    dt = max(system.output_interval, system.stop / 4000)  # few points: the plots draw fast
    t = np.arange(0.0, system.stop + 0.5 * dt, dt)
    data, units = {}, {}
    from components.catalog import SPECS

    for i, ref in enumerate(system.record):
        block, port = ref.split(".", 1)
        units[ref] = SPECS[system.blocks[block].type].var(port).unit
        data[ref] = (1 + 0.1 * i) * 1e-4 * np.sin(2 * math.pi * (20.0 + i) / system.stop * t) + 1e-5 * t
        if port == "w":
            data[ref] = 100.0 + 0.0 * t
        if port in ("state", "impacts", "short_contacts"):
            data[ref] = np.floor(10 * t)
    return Results(t, data, units)


@pytest.mark.parametrize("name", topologies.NAMES)
def test_plots_are_drawn_from_the_steady_window_and_from_the_flanks(name, tmp_path):
    mod = topologies.get(name)
    system = mod.build()
    res = synthetic(system)
    t0 = system.info["t_settle"]
    drawn = make_plots(res, system, tmp_path, "steady", mod.PLOTS, getattr(mod, "derived", None))
    assert {"time_histories", "dte", "phase", "spectrum", "impacts"} <= set(drawn)
    for plot in ("time_histories", "dte", "impacts"):
        for label, (tt, _) in drawn[plot]["data"].items():
            assert tt.size == 0 or tt.min() >= t0, (plot, label)
    keep = res.time >= t0
    for n, (tt, y) in drawn["dte"]["data"].items():
        block = n.split(".")[0]
        if system.blocks[block].type == "GearMesh":
            np.testing.assert_array_equal(y, 1e6 * (res[n][keep] - system.param(block, "b") / 2))
    # the spectrum is of the window: its resolution follows the window's length, not the run's
    f, _ = next(iter(drawn["spectrum"]["data"].values()))
    assert (f[1] - f[0]) * (res.time[-1] - t0) > 4  # about 8 Welch segments in the window
    assert all(p["path"].stat().st_size > 0 for p in drawn.values())


def test_the_whole_run_with_the_window_shaded(tmp_path):
    mod = topologies.get("powersplit")
    system = mod.build()
    res = synthetic(system)
    drawn = make_plots(res, system, tmp_path, "all", mod.PLOTS, mod.derived)
    tt, y = drawn["time_histories"]["data"]["out.a_t"]
    assert tt[0] == 0.0
    # plotted where the metric is: rb6 theta6'' in m/s2
    np.testing.assert_array_equal(y, system.param("m46H", "rb_b") * res["out.a"])
    # load sharing: each II-stage pinion's force over the four
    share = drawn["load_sharing"]["data"]["m46H.F"][1]
    total = sum(res[n] for n in ("m46H.F", "m56H.F", "m46L.F", "m56L.F"))
    with np.errstate(invalid="ignore"):
        np.testing.assert_allclose(share, res["m46H.F"] / total)


def test_drawn_figures_are_freed_before_the_next_and_the_collector_is_handed_back(tmp_path):
    """A Figure is a web of reference cycles: with the collector off (as if it had not run during
    the plots, which it had not, often enough), none of make_plots' figures may outlive it, and
    the objects frozen while they are drawn are the collector's again after."""
    import gc

    from matplotlib.figure import Figure

    mod = topologies.get("driveline")
    system = mod.build()
    res = synthetic(system)
    gc.collect()
    gc.disable()
    try:
        drawn = make_plots(res, system, tmp_path, "steady", mod.PLOTS)
        alive = [o for o in gc.get_objects() if isinstance(o, Figure)]
    finally:
        gc.enable()
    assert len(drawn) >= 5 and not alive
    assert gc.get_freeze_count() == 0


def test_long_runs_are_drawn_through_their_envelope_with_every_peak():
    """envelope() against the samples it thins: each column's samples lie between the minimum and the
    maximum drawn for it, a one-sample spike survives, time stays in order, short series stay whole."""
    from systems.analysis.plots import COLUMNS, envelope

    rng = np.random.default_rng(3)
    n = 250_007
    t = np.arange(n) * 1e-4
    y = np.sin(7.0 * t) + 1e-2 * rng.normal(size=n)
    y[54_321], y[200_001] = 30.0, -25.0  # two impacts, one sample each
    tt, yy = envelope(t, y)
    k = n // COLUMNS
    assert len(tt) <= 2 * -(-n // k) + 2 and np.all(np.diff(tt) >= 0)  # two per run of k, the ends
    assert yy.max() == 30.0 and yy.min() == -25.0 and tt[0] == t[0] and tt[-1] == t[-1]
    column = np.searchsorted(t, tt, side="right") - 1  # the sample index of each drawn point
    assert np.array_equal(t[column], tt)
    for c in range(COLUMNS):
        inside = yy[(column >= c * k) & (column < (c + 1) * k)]
        assert inside.min() == y[c * k:(c + 1) * k].min() and inside.max() == y[c * k:(c + 1) * k].max(), c
    short_t, short_y = t[:2 * COLUMNS], y[:2 * COLUMNS]
    a, b = envelope(short_t, short_y)
    assert a is not None and np.array_equal(a, short_t) and np.array_equal(b, short_y)


@pytest.mark.parametrize("log", [False, True])
def test_a_long_spectrum_is_drawn_through_each_pixel_columns_extremes(log):
    """thin_curve() against the points it thins, columns cut here in f or in log f: every column
    keeps its own minimum and maximum (a one-bin tone survives), nothing else, in order; a short
    spectrum is drawn whole."""
    from systems.analysis.plots import thin_curve

    rng = np.random.default_rng(5)
    f = np.arange(1, 32_769) * 0.763  # a Welch grid without its zero
    level = -60 + 3 * rng.normal(size=f.size)
    level[20_000] = 40.0  # a tone in one bin
    columns = 500
    ff, ll = thin_curve(f, level, columns, log)
    u = np.log(f) if log else f
    edges = np.linspace(u[0], u[-1], columns + 1)
    col = np.clip(np.searchsorted(edges, u, side="right") - 1, 0, columns - 1)
    want = set()
    for c in np.unique(col):
        idx = np.flatnonzero(col == c)
        want |= {int(idx[np.argmin(level[idx])]), int(idx[np.argmax(level[idx])])}
    got = np.searchsorted(f, ff)
    assert np.array_equal(f[got], ff) and np.array_equal(level[got], ll) and np.all(np.diff(ff) > 0)
    # equal values tie-break differently; the values kept per column are what counts
    assert {(int(col[i]), level[i]) for i in got} == {(int(col[i]), level[i]) for i in want}
    assert ll.max() == 40.0 and len(ff) <= 2 * columns
    if log:  # the first decades are sparser than a column: every point kept
        assert np.array_equal(ff[:10], f[:10])
    assert np.array_equal(thin_curve(f[:2 * columns], level[:2 * columns], columns, log)[1], level[:2 * columns])


def test_a_long_phase_plot_keeps_real_samples_and_both_coordinates_extremes(tmp_path):
    from systems.analysis.plots import PHASE_COLUMNS, phase

    n = 3 * PHASE_COLUMNS + 11
    t = np.arange(n) * 1e-5
    x = 1e-4 * np.sin(300.0 * t)
    v = 3e-2 * np.cos(300.0 * t)
    v[12_345] = 5.0  # an impact's velocity jump, one sample
    drawn = phase(Results(t, {"mesh.x": x, "mesh.x_dot": v}, {"mesh.x": "m", "mesh.x_dot": "m/s"}),
                  "mesh.x", "mesh.x_dot", tmp_path / "phase.png")
    xs, vs = drawn["data"]["mesh.x"]
    assert len(xs) < n and vs.max() == 5.0 and xs.max() == 1e6 * x.max() and xs.min() == 1e6 * x.min()
    pairs = set(zip(1e6 * x, v))
    assert all((a, b) in pairs for a, b in zip(xs, vs))  # every drawn point is a sample, x with its own v
