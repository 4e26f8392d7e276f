"""The lateral blocks (components/lateral.py) against independent scipy solutions written here:
a gear body on its bearings under its weight (m x'' + c x' + k x = F), and a pinion and a gear,
each on bearings, coupled by a GearMesh through a LineOfAction (seed 003 eq. 5-7: the DTE with
the centres' projection on the line of action, the mesh force along it), as a 6-DOF ODE built by
hand.  Through the compiled engine, the FMUs the project builds (fmpy-loaded, our master) and
the monolithic reference."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from components.catalog import SPECS
from components.ports import ParameterError
from systems.engines.compiled import run_compiled
from systems.engines.cosim import run_cosim
from systems.engines.monolithic import run_monolithic
from systems.model import System

M, KX, KY, CX, CY, G = 40.0, 4e7, 9e7, 3000.0, 9000.0, 9.81  # zeta_y = 0.075: settled by 0.05 s


def _body_system(stop=0.05, step=2e-6):
    blocks = {"body": {"type": "LateralBearing", "params": {"m": M, "k_x": KX, "k_y": KY, "c_x": CX, "c_y": CY, "g": G,
                                                             "x_start": 1e-5, "vx_start": -0.02, "vy_start": 0.01}}}
    return System("body", blocks, [], record=["body.x", "body.y", "body.vx", "body.F_by"],
                  step=step, stop=stop, output_interval=1e-4)


def _body_reference(t):
    def f(_, s):
        x, y, vx, vy = s
        return [vx, vy, (-KX * x - CX * vx) / M, (-M * G - KY * y - CY * vy) / M]
    return solve_ivp(f, (0.0, t[-1]), [1e-5, 0.0, -0.02, 0.01], t_eval=t, rtol=1e-11, atol=1e-14, method="DOP853").y


@pytest.mark.parametrize("engine", ["compiled", "monolithic"])
def test_bearing_body_is_a_damped_oscillator(engine):
    s = _body_system()
    r = run_compiled(s) if engine == "compiled" else run_monolithic(s)
    x, y, vx, _ = _body_reference(r.time)
    scale = float(np.max(np.abs(x)))
    tol = 2e-3 if engine == "compiled" else 1e-7  # leapfrog at h sqrt(k/m) = 3e-3 against an error-controlled solve
    assert np.max(np.abs(r["body.x"] - x)) < tol * scale
    assert np.max(np.abs(r["body.y"] - y)) < tol * float(np.max(np.abs(y)))
    assert np.max(np.abs(r["body.vx"] - vx)) < tol * float(np.max(np.abs(vx)))
    # the static sag under the weight and the bearing's load at the end: m g, k y = -m g
    assert r["body.y"][-1] == pytest.approx(-M * G / KY, rel=2e-2)
    assert r["body.F_by"][-1] == pytest.approx(M * G, rel=2e-2)


def test_bearing_body_fmu(fmu_dir):
    s = _body_system(stop=0.01, step=5e-6)
    r = run_cosim(s, fmu_dir)
    c = run_compiled(s)
    assert np.array_equal(r["body.x"], c["body.x"]) and np.array_equal(r["body.y"], c["body.y"])


# -- a pinion and a gear on bearings, one mesh ---------------------------------------------------
JA, JB, RA, RB, MA, MB = 0.05, 2.0, 0.05, 0.15, 20.0, 90.0
KM, CM, B, PSI, TA = 1e9, 2e3, 1e-4, 0.35, 400.0
KB, CB = 3e8, 3e3


def _pair_system(stop=0.02, step=1e-6):
    blocks = {
        "pin": {"type": "Inertia", "params": {"J": JA}}, "gear": {"type": "Inertia", "params": {"J": JB}},
        "drive": {"type": "TorqueSource", "params": {"tau0": TA}},
        "load": {"type": "TorqueSource", "params": {"tau0": -TA * RB / RA}},
        "bp": {"type": "LateralBearing", "params": {"m": MA, "k_x": KB, "k_y": KB, "c_x": CB, "c_y": CB}},
        "bg": {"type": "LateralBearing", "params": {"m": MB, "k_x": 2 * KB, "k_y": KB, "c_x": CB, "c_y": CB}},
        "loa": {"type": "LineOfAction", "params": {"rb_a": RA, "psi": PSI}},
        "mesh": {"type": "GearMesh", "params": {"z_a": 20, "z_b": 60, "rb_a": RA, "rb_b": RB, "b": B, "k": KM, "c": CM,
                                                "e1": 2e-6}},
    }
    conns = ["drive.tau -> pin.tau_a", "load.tau -> gear.tau_a",
             "pin.phi -> loa.phi_a", "pin.w -> loa.w_a", "loa.phi_eff -> mesh.phi_a", "loa.w_eff -> mesh.w_a",
             "gear.phi -> mesh.phi_b", "gear.w -> mesh.w_b", "mesh.tau_a -> pin.tau_b", "mesh.tau_b -> gear.tau_b",
             "mesh.F -> loa.F", "loa.Fx_a -> bp.Fx_a", "loa.Fy_a -> bp.Fy_a", "loa.Fx_b -> bg.Fx_a", "loa.Fy_b -> bg.Fy_a"]
    for body, side in (("bp", "a"), ("bg", "b")):
        conns += [f"{body}.{q} -> loa.{q}_{side}" for q in ("x", "y", "vx", "vy")]
    return System("pair", blocks, conns, record=["mesh.x", "mesh.F", "bp.x", "bp.y", "bg.x", "bg.y", "pin.w"],
                  step=step, stop=stop, output_interval=2e-5)


def _pair_reference(t):
    """Seed 003 eq. 5-7 for one mesh, from the potential 1/2 k f(delta)^2: delta = RA tha - RB thb
    + (xa - xb) cos psi + (ya - yb) sin psi - e(tha), F = k f(delta) + c delta' in contact."""
    cp, sp = math.cos(PSI), math.sin(PSI)

    def f(_, s):
        tha, thb, xa, ya, xb, yb, wa, wb, vxa, vya, vxb, vyb = s
        # the TE follows the angle the mesh sees (components/lateral.py): the pinion's advanced by p / RA
        p = (xa - xb) * cp + (ya - yb) * sp
        pd = (vxa - vxb) * cp + (vya - vyb) * sp
        phi = tha + p / RA
        e, ed = 2e-6 * math.sin(20 * phi), 2e-6 * 20 * (wa + pd / RA) * math.cos(20 * phi)
        d = RA * tha - RB * thb + p - e
        dd = RA * wa - RB * wb + pd - ed
        F = 0.0
        if d > B / 2:
            F = max(0.0, KM * (d - B / 2) + CM * dd)
        elif d < -B / 2:
            F = min(0.0, KM * (d + B / 2) + CM * dd)
        return [wa, wb, vxa, vya, vxb, vyb, (TA - RA * F) / JA, (-TA * RB / RA + RB * F) / JB,
                (-F * cp - KB * xa - CB * vxa) / MA, (-F * sp - KB * ya - CB * vya) / MA,
                (F * cp - 2 * KB * xb - CB * vxb) / MB, (F * sp - KB * yb - CB * vyb) / MB]
    # max_step 1e-5 s: within 3e-9 of each state's maximum from the 2e-6 s steps (the contact onset is
    # not stepped over), against the test's 1e-2, in a third of the time
    return solve_ivp(f, (0.0, t[-1]), [0.0] * 12, t_eval=t, rtol=1e-10, atol=1e-15, method="DOP853", max_step=1e-5).y


@pytest.mark.slow
def test_mesh_on_bearings_follows_the_line_of_action():
    s = _pair_system()
    r = run_compiled(s)
    ref = _pair_reference(r.time)
    cp, sp = math.cos(PSI), math.sin(PSI)
    d = RA * ref[0] - RB * ref[1] + (ref[2] - ref[4]) * cp + (ref[3] - ref[5]) * sp \
        - 2e-6 * np.sin(20 * (ref[0] + ((ref[2] - ref[4]) * cp + (ref[3] - ref[5]) * sp) / RA))
    F_static = TA / RA
    assert r["mesh.F"][-1] == pytest.approx(F_static, rel=0.1)  # it closed the gap and carries the load
    for name, want in (("mesh.x", d), ("bp.x", ref[2]), ("bp.y", ref[3]), ("bg.x", ref[4]), ("bg.y", ref[5])):
        err = np.max(np.abs(r[name] - want)) / np.max(np.abs(want))
        assert err < 1e-2, (name, err)
    # the bearings carry the mesh force along the line of action: the gear's centre sits at F cos psi / 2 k_b, ...
    tail = r.time > 0.6 * r.time[-1]
    assert np.mean(r["bg.x"][tail]) == pytest.approx(F_static * cp / (2 * KB), rel=0.05)
    assert np.mean(r["bp.y"][tail]) == pytest.approx(-F_static * sp / KB, rel=0.05)


def test_mesh_on_bearings_monolithic_agrees():
    s = _pair_system(stop=0.004)
    mono, comp = run_monolithic(s, events=False), run_compiled(s)
    ref = _pair_reference(mono.time)
    # 3e-4 apart: without event location the error-controlled solver steps over the contact onset
    assert np.max(np.abs(mono["bg.x"] - ref[4])) < 1e-3 * np.max(np.abs(ref[4]))
    assert np.max(np.abs(comp["bg.x"] - ref[4])) < 2e-2 * np.max(np.abs(ref[4]))


def test_bad_bearing_parameter_names_the_block():
    with pytest.raises(ParameterError, match="LateralBearing.*m"):
        SPECS["LateralBearing"].build(m=0.0)
