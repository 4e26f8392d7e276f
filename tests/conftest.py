"""Shared fixtures: the FMUs are built once per test session by the project's own build."""
from __future__ import annotations

import pytest

from components.fmi.build import build
from systems.engines.fmu import Fmu


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    dest = tmp_path_factory.mktemp("fmus")
    build(dest=dest, quiet=True)
    return dest


@pytest.fixture
def load(fmu_dir):
    """load(block, instance=None, **parameters) -> an initialized Fmu, freed after the test."""
    made = []

    def _load(block, instance=None, start_time=0.0, **params):
        f = Fmu(fmu_dir / f"{block}.fmu", instance or block)
        made.append(f)
        f.initialize(start_time, None, **params)
        return f

    yield _load
    for f in made:
        f.free()
