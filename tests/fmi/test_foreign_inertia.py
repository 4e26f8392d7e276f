"""ForeignInertia: a hand-written C FMU of the library's Inertia, its arithmetic term for term.

A system whose inertias and spring are all foreign C FMUs reproduces the same system of our
own FMUs bit for bit, through the Python master and through the compiled FMU master."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from systems.engines.cosim import run_cosim
from systems.engines.fmu import Fmu
from systems.engines.fmu_master import run_fmu_compiled

INERTIA_MAP = {"J": "inertia", "phi_start": "angleStart", "w_start": "speedStart", "phi": "angle", "w": "speed",
               "a": "acceleration", **{f"tau_{c}": f"torque{i}" for i, c in enumerate("abcdef", start=1)}}
SPRING_MAP = {"c": "stiffness", "d": "damping", "phi_rel0": "angleOffset", "phi_a": "angleA", "w_a": "speedA",
              "phi_b": "angleB", "w_b": "speedB", "tau_a": "torqueA", "tau_b": "torqueB", "tau": "springTorque"}
RECORD = ["J1.phi", "J1.w", "J1.a", "J2.phi", "J2.w", "J2.a", "spring.tau_a", "spring.tau_b"]


def _pair(pair_system, foreign_fmu=None, foreign_inertia=None):
    """The pair system, its inertias and spring swapped for the foreign C FMUs when given."""
    s = pair_system()
    s.record = list(RECORD)
    if foreign_inertia is not None:
        for name in ("J1", "J2"):
            s.blocks[name].fmu, s.blocks[name].map = str(foreign_inertia), dict(INERTIA_MAP)
    if foreign_fmu is not None:
        s.blocks["spring"].fmu, s.blocks["spring"].map = str(foreign_fmu), dict(SPRING_MAP)
    return s


def _same(a, b):
    assert np.array_equal(a.time, b.time)
    assert a.names == b.names
    for name in b.names:
        assert np.array_equal(a[name], b[name]), name


def test_validate_fmu_reports_nothing(foreign_inertia):
    assert foreign_inertia.name == "ForeignInertia.fmu" and foreign_inertia.is_file()
    assert validate_fmu(str(foreign_inertia)) == []


def test_a_lone_inertia_under_constant_torque_is_exact(foreign_inertia):
    """phi = phi0 + w0 t + a t^2/2 and w = w0 + a t: the scheme is exact for a constant torque."""
    f = Fmu(foreign_inertia, "x")
    try:
        f.initialize(inertia=0.5, angleStart=0.25, speedStart=-1.0)
        assert f.get("angle", "speed") == [0.25, -1.0]
        f.set(torque1=1.0, torque6=0.5)  # a = 3
        h = 1e-3
        for n in range(1000):
            f.do_step(n * h, h)
        t = 1.0
        angle, speed, acceleration = f.get("angle", "speed", "acceleration")
        assert acceleration == 3.0
        assert angle == pytest.approx(0.25 - t + 1.5 * t * t, rel=1e-12)
        assert speed == pytest.approx(-1.0 + 3.0 * t, rel=1e-12)
    finally:
        f.free()


def test_equals_our_fmus_bit_for_bit(fmu_dir, foreign_fmu, foreign_inertia, pair_system):
    ours = run_cosim(_pair(pair_system), fmu_dir)
    theirs = run_cosim(_pair(pair_system, foreign_fmu, foreign_inertia), fmu_dir)
    _same(theirs, ours)  # the same arithmetic in the same order, compiled without FMA
    assert ours.meta["bonds"] == theirs.meta["bonds"]


def test_the_compiled_master_equals_the_python_master(fmu_dir, foreign_fmu, foreign_inertia, pair_system):
    s = _pair(pair_system, foreign_fmu, foreign_inertia)
    c = run_fmu_compiled(s, fmu_dir)
    _same(c, run_cosim(s, fmu_dir))
    assert c.meta["engine"] == "fmu-compiled"
