"""One declared observation (systems.engines.observation) per run, realised by every engine: the
same recorded columns in the same order, the same bonds with energies that agree, and the
every-step mean squares where the engine keeps them."""
from __future__ import annotations

import pytest

from systems.engines.observation import Observation
from systems.engines.protocol import Clock
from systems.engines.run import run
from systems.topologies import get


def test_every_engine_observes_what_the_observation_declares(fmu_dir):
    system = get("driveline").build(stop=0.01)
    obs = Observation.of(system, Clock.of(system), [""] * len(system.record))
    assert obs.bonds and obs.every_step and obs.every == 20  # 5e-6 s steps, 1e-4 s rows
    names = [b.as_dict()["bond"] for b in obs.bonds]
    runs = {e: run(system, e, fmu_dir=fmu_dir) for e in ("compiled", "fmu", "fmpy", "libcosim")}
    for engine, r in runs.items():
        assert r.names == list(obs.record), engine
        if engine != "libcosim":  # libcosim's child records rows only; its bonds are not summed
            assert [b["bond"] for b in r.meta["bonds"]] == names, engine
    # the energies the engines sum through the same bonds agree (the Gauss-Seidel ones to the bit)
    for a, b in zip(runs["compiled"].meta["bonds"], runs["fmpy"].meta["bonds"]):
        assert a["delivered_J"] == pytest.approx(b["delivered_J"], rel=1e-12, abs=1e-15)
        assert a["received_J"] == pytest.approx(b["received_J"], rel=1e-12, abs=1e-15)
    assert set(runs["compiled"].meta["every_step_ms"]) == {obs.record[c] for c in obs.every_step}
