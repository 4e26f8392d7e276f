"""Seed 001 internal pair: drive-side contact only at low mesh frequency, back-side impacts as it
rises; the script writes the state map and the Poincare sections."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from systems.engines.cosim import run_cosim
from systems.topologies.internal_pair import EPS, internal_pair, natural_frequency, poincare, state_fractions

REPO = Path(__file__).resolve().parents[1]


def test_low_frequency_is_drive_side_only_with_the_geometric_zones(fmu_dir):
    s = internal_pair(0.3 * natural_frequency(), periods=150)
    r = run_cosim(s, fmu_dir)
    fr = state_fractions(r, s, skip_periods=50)
    assert fr[0] == fr[-1] == fr[-2] == 0.0
    assert fr[2] == pytest.approx(EPS - 1, abs=0.01)  # double-tooth share = eps - 1 (1.884 from geometry)
    x, v = poincare(r, s, skip_periods=50)
    assert len(x) == 101  # periods 50..150, both ends recorded
    assert x.max() - x.min() < 1e-6  # one point: a period-1 motion at quasi-static excitation


def test_back_side_impacts_appear_as_the_frequency_rises(fmu_dir):
    s = internal_pair(0.6 * natural_frequency(), periods=150)
    fr = state_fractions(run_cosim(s, fmu_dir), s, skip_periods=50)
    assert fr[0] > 0.1 and fr[-1] + fr[-2] > 0.05


def test_script_writes_the_plots(tmp_path, fmu_dir):
    proc = subprocess.run([sys.executable, str(REPO / "scripts" / "meshing_states.py"), "--points", "3",
                           "--periods", "90", "--out", str(tmp_path), "--fmus", str(fmu_dir)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    for f in ("state_map.png", "poincare.png", "states.csv"):
        assert (tmp_path / f).stat().st_size > 0
