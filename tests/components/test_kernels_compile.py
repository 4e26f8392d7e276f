"""Every block's kernel compiles in numba's nopython mode unchanged (components.jit) and gives
the same numbers as the interpreted call: outputs, the values update needs, and the memory
after each step, over a random walk of inputs that crosses the mesh's gap, both flanks, the
clutch's stages and the back flank's geometry.  Equality is exact: the compiled engine is the
FMU co-simulation's fast twin and has to reproduce it."""
from __future__ import annotations

import math
import random

import pytest

pytest.importorskip("numba")

from components.catalog import SPECS  # noqa: E402
from components.jit import compiled  # noqa: E402

MESH_VARIANTS = {
    "constant, viscous": {"c": 500.0},
    "rectangular, Hunt-Crossley": {"k_model": "rectangular", "contact": "hunt_crossley", "gamma": 1.0, "eps_alpha": 1.6},
    "Cai, Johnson": {"k_model": "cai", "cai_pair": 5, "contact": "johnson", "ce": 0.7},
    "Fourier, static error": {"k_model": "fourier", "kc1": 2e7, "ks2": 1e7, "e1": 5e-6, "e_phase": 0.3, "c": 200.0},
    "six-harmonic error, damping always": {"e1": 3e-6, "e3": 2e-6, "e_phase3": 0.7, "e6": 1e-6, "e_phase6": -1.1,
                                           "damping": "always", "clip": "off", "c": 400.0},
    "ElastoBacklash": {"contact": "elasto_backlash", "c": 2000.0},
    "viscous unclipped": {"c": 2000.0, "clip": "off"},
    "table": {"k_model": "table", "k_table": "1.5e8, 2.5e8, 2.2e8, 1.8e8", "c": 100.0},
    "back flank mirrored, friction dowson": {"k_model": 1, "k_back": 1, "mu_model": "dowson", "zeta": 0.05,
                                           "J_a": 1e-3, "J_b": 2e-3, "thin_a": 2e-5},
    "friction constant": {"k_model": 1, "mu_model": 1, "mu0": 0.06, "c": 300.0},
    "internal pair": {"z_a": 21, "z_b": 84, "m": 5e-3, "alpha": 0.35, "internal": "internal", "k_model": 1},
}

CASES = [("Inertia", {"J": 2e-3, "w_start": 3.0}), ("SpringDamper", {"c": 1e3, "d": 2.0, "phi_rel0": 0.01}),
         ("Clutch", {"H1": 0.2, "H2": 1.0, "d": 0.01, "H_start": 0.05}),
         ("AntibacklashSpring", {"ktor": 100.0, "Tpre": 1.0, "c23": 0.1}),
         ("TorqueSource", {"A2": 0.3, "f2": 50.0, "p2": 0.4}), ("SpeedSource", {"dwdt": 2.0, "phi0": 0.1}),
         ("Load", {"T_load": 0.3, "d_load": 0.02}),
         ("LateralBearing", {"m": 2.0, "k_x": 1e6, "k_y": 2e6, "c_x": 10.0, "c_y": 20.0, "g": 9.81, "vx_start": 0.1}),
         ("LineOfAction", {"rb_a": 0.07, "psi": 0.4})]
N_PLAIN = len(CASES)
CASES += [("GearMesh", p) for p in MESH_VARIANTS.values()]
IDS = [c[0] for c in CASES[:N_PLAIN]] + [f"GearMesh {k}" for k in MESH_VARIANTS]


def _inputs(spec, P, rng, n):
    """A random walk of the inputs.  For a mesh, gear b follows gear a with a transmission error
    that wanders over -3b/2 .. 3b/2, so both flanks and the gap are visited."""
    names = [v.name for v in spec.inputs]
    u = [0.0] * len(names)
    mesh = "da" in names
    for _ in range(n):
        for i, name in enumerate(names):
            if name.startswith("phi"):
                u[i] += rng.gauss(0.0, 2e-3)
                if mesh and name == "phi_b":
                    rb_a, rb_b, half_b = P[0][1], P[0][2], P[1][0]
                    u[i] = (rb_a * u[0] - rng.uniform(-3.0, 3.0) * half_b) / rb_b
            elif name.startswith("w"):
                u[i] = rng.gauss(0.0, 5.0)
            elif name == "da":
                u[i] = rng.choice((0.0, 0.0, rng.gauss(0.0, 5e-5)))
            else:
                u[i] = rng.gauss(0.0, 1.0)
        yield tuple(u)


@pytest.mark.parametrize("block, params", CASES, ids=IDS)
def test_compiled_equals_interpreted(block, params):
    spec = SPECS[block]
    k = spec.kernel
    P = k.prepare(spec.checked(params))
    ev, up, st = compiled(k.evaluate), compiled(k.update), compiled(k.start)
    sw = compiled(k.switches) if k.switches is not None else None
    rng = random.Random(7)
    S = S_c = k.initial(P)
    t, h = 0.0, 1e-5
    seen = set()
    for n, u in enumerate(_inputs(spec, P, rng, 400)):
        if n == 0:
            S, S_c = k.start(P, S, t, u), st(P, S_c, t, u)
            assert S == S_c
        y, z = k.evaluate(P, S, t, u)
        y_c, z_c = ev(P, S_c, t, u)
        assert y_c == y and z_c == z, (n, y, y_c)
        if sw is not None:  # the switching functions of the event-located reference compile too
            g = k.switches(P, S, t, u)
            assert sw(P, S_c, t, u) == g and len(g) == len(k.SWITCHES), (n, g)
        S, S_c = k.update(P, S, t, h, u, y, z), up(P, S_c, t, h, u, y_c, z_c)
        assert S_c == S, (n, S, S_c)
        if block == "GearMesh":
            seen.add(y[6])
        t += h
    assert all(math.isfinite(v) for v in y if not isinstance(v, bool))
    if block == "GearMesh" and not params.get("internal"):
        assert {-1, 0, 1} <= seen, seen  # the walk reached both flanks and the gap


def test_numba_is_imported_without_scipy_linalg_which_stays_importable():
    """components.jit imports numba with its BLAS probe answered "no" (scipy.linalg is a sixth of a
    run's start-up): a fresh interpreter shows scipy.linalg not loaded by it, and still importable
    and working afterwards (the kernels' own compiles are the test above)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from components.jit import numba_module\n"
        "numba_module()\n"
        "assert 'numba' in sys.modules and 'scipy.linalg' not in sys.modules, sorted(sys.modules)\n"
        "import numba.np.arraymath as am\n"
        "assert am._HAVE_BLAS is False\n"
        "import scipy.linalg, numpy as np\n"
        "assert abs(scipy.linalg.det(np.eye(3) * 2.0) - 8.0) < 1e-12\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


def test_what_an_inner_function_may_not_return_is_told_apart():
    """The kernels' twins run without reference counting (components.jit.INNER), so the compiled
    engine refuses a kernel that returns reference-counted memory (an array or a string, in a
    tuple too); numbers and tuples of numbers pass, and so does every block's evaluate as
    declared (compiled for its default parameters)."""
    import numpy as np

    from components.jit import inner, numba_module, returns_counted

    numba = numba_module()
    assert returns_counted(numba.typeof(np.zeros(3)))
    assert returns_counted(numba.typeof((1.0, (2.0, np.zeros(2)))))
    assert returns_counted(numba.typeof("text"))
    assert not returns_counted(numba.typeof((1.0, (2, 3.0), True)))
    for name, spec in SPECS.items():
        k = spec.kernel
        P = k.prepare(spec.checked({}))
        S, u = k.initial(P), tuple(v.start for v in spec.inputs)
        args = tuple(numba.typeof(x) for x in (P, S, 0.0, u))
        ev = inner(k.evaluate)
        ev.compile(args)
        assert not returns_counted(ev.overloads[args].signature.return_type), name
