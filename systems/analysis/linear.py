"""A System linearised about an operating point: mass, tangent stiffness and damping matrices.

Generic over the blocks: the degrees of freedom are the Inertia blocks (a block that is a node,
components.ports.BlockSpec.node, and has a moment of inertia J); a node without J (SpeedSource)
is a held degree of freedom: its angle and speed come from its own kernel at t = 0 and stay.
Every other block is evaluated through its own kernel (components.kernel: prepare, initial,
start, evaluate) with its inputs fed, along the system's connections, from the nodes' angles and
speeds; the torques it feeds into the inertias' tau_a..tau_f are its generalised forces.  The
tangent stiffness of a block is minus the central finite difference of those torques with
respect to the angles of the inertias, its damping the same with respect to their speeds, so
the physics stays in the kernels (a SpringDamper gives c, a Clutch the stiffness of the stage
it sits in, a GearMesh k rb_i rb_j on its line of action with the signs of docs/conventions.md,
an AntibacklashSpring ktor, a Load its d_load as damping, a TorqueSource nothing).

What "about the operating point" means for the parts of a block that are not a tangent:

* the excitation is removed (each block's BlockSpec.mean): a TorqueSource keeps its mean tau0; a GearMesh
  keeps the mean e0 of its static transmission error and loses the harmonics, whose slope
  de/dphi_a would otherwise read as a stiffness;
* a time-varying mesh stiffness is replaced by its mean over one mesh period, sampled from the
  block's own stiffness law (components.mesh.stiffness.stiffness); the mesh damping c the block
  would use (from zeta or given) is kept;
* tooth friction is off (a Coulomb force has no tangent at the operating point);
* the clutch hysteresis (a Jenkins slider, seed 004 eq. 2) is off: the linear model is seed
  004's, the stage stiffness k1 or k2.  Held stuck, the slider would add its regularising
  stiffness k_h (1e4 N.m/rad, 17 times k2) for oscillations below its slip amplitude;
* a mesh open at the operating point (in its backlash) or closed by less than the finite-
  difference reach is linearised on the flank it leans on (the sign of its force; an unloaded
  mesh on its drive flank), as seed 004's linear model does (closed=True; closed=False keeps the
  open mesh's zero stiffness).

The operating point is given (angles and speeds of the inertias) or the static equilibrium under
the mean loads: the torque sources' means and the loads at the start speeds; a system without a
held degree of freedom and with a net torque along a rigid-body mode accelerates along it, and
the equilibrium is then the quasi-static one in that accelerating frame (d'Alembert: the inertia
torques -M r a join the loads).  It is solved by pseudo-transient continuation from the start
angles: implicit steps of an overdamped motion whose time step grows until they are Newton
steps, so a mesh that starts in its backlash closes as it would in a slow motion.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from components.catalog import SPECS
from components.errors import BadInput

D_PHI = 1e-8   # [rad] finite-difference step of an angle: far below any deflection of interest,
D_W = 1e-6     # [rad/s] and of a speed; the blocks are piecewise linear, so a central difference is exact
               # within a piece up to rounding


class LinearizationError(BadInput):
    pass


def mean_parameters(system):
    """{block: checked parameters of the linear model}, and the notes saying what changed."""
    out, notes = {}, []
    for name, b in system.blocks.items():
        if b.fmu is not None and b.map:
            raise LinearizationError(f"block {name!r} is another tool's FMU ({b.fmu}); linearising needs the "
                                     f"library's own kernels")
        spec = SPECS[b.type]
        p = spec.checked(b.params)
        rule = spec.mean  # the block's own linear model (BlockSpec.mean)
        if rule is not None:
            p, note = rule(name, p)
            p = spec.checked(p)
            notes.append(note)
        out[name] = p
    return out, notes


# -- the assembled force function -----------------------------------------------------------
@dataclass
class _Element:
    name: str
    kernel: object
    P: tuple
    params: dict
    u0: list                    # default inputs
    feeds: list                 # (input index, node, "phi" | "w" | ("out", j)) for the inputs from nodes / sources
    to_dofs: list               # (output index, dof index)
    out_idx: dict
    S: tuple = ()
    dofs: set = field(default_factory=set)


class Linearizer:
    """The system's generalised forces f(q, w) on its inertias, block by block, from the kernels."""

    def __init__(self, system, closed=True):
        self.system = system
        self.closed = closed
        self.params, self.notes = mean_parameters(system)
        blocks = system.blocks
        nodes = {n for n, b in blocks.items() if SPECS[b.type].node is not None}
        self.dofs = [n for n in blocks if n in nodes and "J" in SPECS[blocks[n].type].defaults()]
        self.held = [n for n in blocks if n in nodes and n not in self.dofs]
        self.index = {n: i for i, n in enumerate(self.dofs)}
        self.M = np.diag([float(self.params[n]["J"]) for n in self.dofs])
        # held nodes: their own kernel at t = 0 gives (phi, w)
        self.held_state = {}
        for n in self.held:
            spec = SPECS[blocks[n].type]
            k = spec.kernel
            P = k.prepare(self.params[n])
            y, _ = k.evaluate(P, k.initial(P), 0.0, tuple(v.start for v in spec.inputs))
            names = [v.name for v in spec.outputs]
            phi_name, w_name, _ = spec.node
            self.held_state[n] = (y[names.index(phi_name)], y[names.index(w_name)])
        self.node_ports = {n: SPECS[blocks[n].type].node for n in nodes}
        self.elements = []
        for name, b in blocks.items():
            if name in nodes:
                continue
            spec = SPECS[b.type]
            ins = {v.name: i for i, v in enumerate(spec.inputs)}
            outs = {v.name: i for i, v in enumerate(spec.outputs)}
            feeds, to_dofs = [], []
            for c in system.connections:
                if c.dst == name:
                    if c.src in nodes:
                        phi_name, w_name, _ = self.node_ports[c.src]
                        what = "phi" if c.output == phi_name else "w" if c.output == w_name else None
                        if what is None:
                            raise LinearizationError(f"{name}.{c.input} is fed by {c.src}.{c.output}: only a node's "
                                                     f"angle and speed can feed a force element here")
                        feeds.append((ins[c.input], c.src, what))
                    else:
                        raise LinearizationError(f"{name}.{c.input} is fed by {c.src}.{c.output}, not by a node: "
                                                 f"not supported by the linearisation")
                if c.src == name and c.dst in self.index:
                    if c.input not in self.node_ports[c.dst][2]:
                        raise LinearizationError(f"{c}: {c.dst}.{c.input} is not one of its torque inputs")
                    to_dofs.append((outs[c.output], self.index[c.dst]))
            k = spec.kernel
            el = _Element(name, k, k.prepare(self.params[name]), self.params[name],
                          [v.start for v in spec.inputs], feeds, to_dofs, outs)
            el.dofs = {self.index[n] for _, n, _ in feeds if n in self.index}
            el.S = k.initial(el.P)
            self.elements.append(el)
        self.types = {el.name: blocks[el.name].type for el in self.elements}

    # -- evaluation ------------------------------------------------------------------------
    def inputs(self, el, q, w):
        u = list(el.u0)
        for i, node, what in el.feeds:
            if node in self.index:
                j = self.index[node]
                u[i] = q[j] if what == "phi" else w[j]
            else:
                phi, ww = self.held_state[node]
                u[i] = phi if what == "phi" else ww
        return tuple(u)

    def outputs(self, el, q, w, P=None, S=None):
        u = self.inputs(el, q, w)
        y, _ = el.kernel.evaluate(el.P if P is None else P, el.S if S is None else S, 0.0, u)
        return y

    def force(self, el, q, w, P=None, S=None):
        f = np.zeros(len(self.dofs))
        y = self.outputs(el, q, w, P, S)
        for j, i in el.to_dofs:
            f[i] += y[j]
        return f

    def start(self, q, w):
        """Each block's memory as it starts at (q, w) (components.kernel.start)."""
        for el in self.elements:
            el.S = el.kernel.start(el.P, el.kernel.initial(el.P), 0.0, self.inputs(el, q, w))

    def total_force(self, q, w):
        return sum((self.force(el, q, w) for el in self.elements), np.zeros(len(self.dofs)))

    # -- tangents ----------------------------------------------------------------------------
    def _shifted(self, el, q, w, closed):
        """([P, ...], why): the prepared parameters to evaluate a tangent with.  A mesh that is open, or
        closed by less than the finite differences reach, is evaluated closed on the flank it leans on
        (closed=True) at the penetrations reach and 2 reach, and the tangent extrapolated to a contact
        just closed (2 X(reach) - X(2 reach)): exact for a law linear in the penetration, so a
        Hunt-Crossley damping k gamma p vanishes there as it does at zero load."""
        if not closed or self.types[el.name] != "GearMesh":
            return [el.P], None
        y = self.outputs(el, q, w)
        x, F, b_eff = y[el.out_idx["x"]], y[el.out_idx["F"]], y[el.out_idx["b_eff"]]
        kin = el.P[0]
        reach = 100.0 * D_PHI * max(kin[1], kin[2])
        pen = abs(x) - 0.5 * b_eff
        if pen > reach:
            return [el.P], None
        side = math.copysign(1.0, F) if F != 0.0 else 1.0  # an unloaded mesh: the drive flank
        Ps = [el.kernel.prepare(dict(el.params, e0=el.params["e0"] + x - side * (0.5 * b_eff + r)))
              for r in (reach, 2 * reach)]
        why = (f"{el.name}: {'open' if pen <= 0 else 'closed by only ' + format(pen, '.3g') + ' m'} at the operating "
               f"point (DTE {x:.4g} m, backlash {b_eff:.4g} m); linearised on its {'drive' if side > 0 else 'back'} "
               f"flank, just closed")
        return Ps, why

    def _tangent(self, el, q, w, P, notes):
        n = len(self.dofs)
        K, C = np.zeros((n, n)), np.zeros((n, n))
        f0 = self.force(el, q, w, P=P)  # the unshifted force, the same for every column
        for j in sorted(el.dofs):
            for M_, x, d in ((K, q, D_PHI), (C, w, D_W)):
                xp, xm = x.copy(), x.copy()
                xp[j] += d
                xm[j] -= d
                args = (lambda xx: (xx, w)) if x is q else (lambda xx: (q, xx))
                fp = self.force(el, *args(xp), P=P)
                fm = self.force(el, *args(xm), P=P)
                M_[:, j] = -(fp - fm) / (2 * d)
                fwd, bwd = (fp - f0) / d, (f0 - fm) / d
                scale = max(np.abs(fwd).max(), np.abs(bwd).max())
                if scale > 0 and np.abs(fwd - bwd).max() > 1e-3 * scale:
                    notes.append(f"{el.name}: its torque kinks at the operating point ({'angle' if x is q else 'speed'}"
                                 f" of {self.dofs[j]}: one-sided slopes {(-fwd).round(6).tolist()} and "
                                 f"{(-bwd).round(6).tolist()}); the tangent is their mean")
        return K, C

    def tangents(self, q, w, closed=None):
        """{block: (K_e, C_e)} about (q, w), and notes on meshes closed for the tangent and on kinks.
        closed: None takes the linearizer's choice."""
        closed = self.closed if closed is None else closed
        n = len(self.dofs)
        self.start(q, w)
        out, notes = {}, []
        for el in self.elements:
            Ps, why = self._shifted(el, q, w, closed)
            if why:
                notes.append(why)
            if len(Ps) == 1:
                K, C = self._tangent(el, q, w, Ps[0], notes)
            else:
                (K1, C1), (K2, C2) = (self._tangent(el, q, w, P, notes) for P in Ps)
                K, C = 2 * K1 - K2, 2 * C1 - C2
            out[el.name] = (K, C)
        return out, notes

    # -- operating point ---------------------------------------------------------------------
    def start_state(self):
        q = np.array([float(self.params[n]["phi_start"]) for n in self.dofs])
        w = np.array([float(self.params[n]["w_start"]) for n in self.dofs])
        return q, w

    def equilibrium(self, q0=None, w=None, load=True, tol=1e-10, max_iter=400):
        """Static equilibrium (q, w, notes) under the mean loads at speeds w (load=False: with the
        external sources' torques removed; the blocks' internal preloads stay)."""
        q_start, w_start = self.start_state()
        q = q_start.copy() if q0 is None else np.asarray(q0, float).copy()
        w = w_start if w is None else np.asarray(w, float)
        n = len(self.dofs)
        sources = [el for el in self.elements if not el.feeds] if not load else []

        def residual(qq):
            self.start(qq, w)
            return sum((self.force(el, qq, w) for el in self.elements if el not in sources), np.zeros(n))

        blocks = self.tangents(q, w, closed=True)[0]
        Kc = sum(K for K, _ in blocks.values())
        Cc = sum(C for _, C in blocks.values())
        R = rigid_modes(self.M, Kc)
        r = R.shape[1]
        # along a rigid-body mode the system turns steadily where the loads' damping holds it (the speed
        # along it is unknown), and accelerates uniformly where nothing does (the acceleration is)
        RCR = R.T @ Cc @ R
        steady = r > 0 and np.linalg.matrix_rank(RCR, tol=1e-9 * max(np.abs(RCR).max(), 1e-300)) == r
        B = -Cc @ R if steady else -self.M @ R   # d residual / d (rigid unknowns)
        v = np.zeros(r)
        m = np.sqrt(np.diag(self.M))
        lam_max = max(float(np.linalg.eigvalsh(Kc / np.outer(m, m)).max()), 1e-300)
        inv_tau2 = lam_max  # pseudo time step at the fastest mode's time scale, growing to Newton's
        MR = self.M @ R

        def rigid(qq, vv):
            ww = w + R @ vv if steady else w
            return residual(qq, ww) + (0.0 if steady else -MR @ vv)

        def residual(qq, ww):
            self.start(qq, ww)
            return sum((self.force(el, qq, ww) for el in self.elements if el not in sources), np.zeros(n))

        g = rigid(q, v)
        self.start(q, w)
        scale = max([np.abs(self.force(el, q, w)).max() for el in self.elements] + [np.abs(g).max()])
        scale = scale if scale > 0 else 1.0
        for it in range(max_iter + 1):
            if np.abs(g).max() <= tol * scale:  # an equilibrium, whatever step reached it (or the start)
                break
            if it == max_iter:
                raise LinearizationError(f"no static equilibrium found in {max_iter} iterations (largest torque "
                                         f"residual {np.abs(g).max():.3g} N.m of {scale:.3g}); give the operating "
                                         f"point instead")
            ww = w + R @ v if steady else w
            Kt = sum(K for K, _ in self.tangents(q, ww, closed=False)[0].values())
            A = np.zeros((n + r, n + r))
            A[:n, :n] = -Kt - inv_tau2 * self.M
            A[:n, n:] = B
            A[n:, :n] = MR.T
            rhs = -np.concatenate([g, MR.T @ (q - q_start)])
            step = np.linalg.lstsq(A, rhs, rcond=None)[0]
            q, v = q + step[:n], v + step[n:]
            g_old, g = g, rigid(q, v)
            # the pseudo time step grows at least fourfold an iteration, and as fast as the residual
            # falls where it falls faster (switched evolution relaxation): a system near its linear
            # regime reaches Newton's step in a few iterations instead of the schedule's 24
            fall = np.abs(g).max() / max(np.abs(g_old).max(), 1e-300)
            inv_tau2 = 0.0 if inv_tau2 < 1e-14 * lam_max else inv_tau2 * min(0.25, fall)
        notes = []
        if r and steady:
            w = w + R @ v
            notes.append(f"{r} rigid-body mode(s), held by the loads' damping: steady rotation at "
                         + ", ".join(f"{d} {x:.6g} rad/s" for d, x in zip(self.dofs, w)))
            return q, w, notes
        if r:
            notes.append(f"{r} rigid-body mode(s): quasi-static equilibrium accelerating along them at "
                         + ", ".join(f"{d} {x:.6g} rad/s2" for d, x in zip(self.dofs, R @ v)))
        return q, w, notes


def rigid_modes(M, K, rtol=1e-9):
    """The columns spanning K's null space (rigid-body modes), M-orthonormal."""
    m = np.sqrt(np.diag(M))
    A = K / np.outer(m, m)
    lam, V = np.linalg.eigh(0.5 * (A + A.T))
    keep = lam < rtol * max(abs(lam).max(), 1e-300)
    return V[:, keep] / m[:, None]
