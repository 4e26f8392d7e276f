"""What each gear mesh did over the metrics' window, for metrics.json: its impacts on each flank
(how often, how hard) and the time it spent in each meshing state, from the recorded signals
(systems.analysis.metrics.impact_statistics)."""
from __future__ import annotations

from systems.analysis.metrics import impact_statistics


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
        get = lambda port: window[f"{name}.{port}"] if f"{name}.{port}" in window else None  # noqa: E731
        out[name] = impact_statistics(window.time, window[f"{name}.x"], window[f"{name}.x_dot"],
                                      system.param(name, "b"), state=get("state"), counter=get("impacts"))
    return out
