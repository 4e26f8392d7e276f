"""What each gear mesh did over the metrics' window, for metrics.json: its impacts on each flank
(how often, how hard) and the time it spent in each meshing state, from the recorded signals
(systems.analysis.metrics.impact_statistics)."""
from __future__ import annotations

from systems.analysis.metrics import ImpactTally


def impact_summary(window, system) -> dict:
    """mesh name -> impact statistics, for every GearMesh whose x and x_dot were recorded;
    state fractions from its recorded `state` where it is, its impact counter set against the
    samples where `impacts` is."""
    out = {}
    for name, block in system.blocks.items():
        if block.type != "GearMesh" or f"{name}.x" not in window or f"{name}.x_dot" not in window:
            continue
        if len(window.time) < 2:
            continue
        out[name] = mesh_impacts(window, name, system.param(name, "b")).statistics(
            float(window.time[-1] - window.time[0]),
            (window[f"{name}.impacts"][0], window[f"{name}.impacts"][-1]) if f"{name}.impacts" in window else None)
    return out


def mesh_impacts(window, name, b) -> ImpactTally:
    """The impacts and states of mesh `name` over the window, read a block at a time."""
    has_state = f"{name}.state" in window
    tally = ImpactTally(b, states=has_state)
    names = [f"{name}.x", f"{name}.x_dot"] + ([f"{name}.state"] if has_state else [])
    for i, t, cols in window.chunks(names, overlap=1):
        tally.add(t, cols[0], cols[1], pre=min(i, 1), state=cols[2] if has_state else None)
    return tally
