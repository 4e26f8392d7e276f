"""Natural frequencies, mode shapes, energy distribution and damping of a System linearised about
its operating point (systems.analysis.linear builds M, K, C from the blocks' kernels).

    from systems.analysis.modes import modes
    m = modes(driveline.build(gear=5))
    print(m.table()); m.write_json("modes.json")

Undamped modes from K phi = omega^2 M phi (scipy.linalg.eigh), shapes normalised to a largest
amplitude of +1; per mode the kinetic energy share of each inertia, J_i phi_i^2 / phi^T M phi,
and the strain energy share of each force element, phi^T K_e phi / phi^T K phi (both sum to 1);
a modal damping ratio phi^T C phi / (2 omega phi^T M phi) (the diagonal of the modal damping
matrix) and, with damping, the damped system's eigenvalues from its first-order form.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.linalg import eig, eigh

from systems.analysis.linear import Linearizer, LinearizationError

TWO_PI = 2.0 * math.pi


@dataclass
class Modes:
    system: str
    dofs: list
    held: list
    q: np.ndarray             # operating point: angles [rad] and speeds [rad/s] of the inertias
    w: np.ndarray
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    blocks: dict              # {block: (K_e, C_e)}
    frequencies: np.ndarray   # [Hz], ascending; rigid-body modes 0
    shapes: np.ndarray        # columns, largest amplitude +1
    kinetic: np.ndarray       # (mode, dof) energy shares
    strain: dict              # {block: share per mode}
    zeta: np.ndarray          # modal damping ratio per mode (nan for a rigid mode)
    damped: list = field(default_factory=list)  # (f_damped [Hz], zeta) of the damped eigenvalues, by frequency
    notes: list = field(default_factory=list)
    held_state: dict = field(default_factory=dict)  # {held node: (phi, w)} from its own kernel at t = 0

    def as_dict(self) -> dict:
        return {
            "system": self.system, "dofs": self.dofs, "held": self.held,
            "held_state": {n: {"phi_rad": float(p), "w_rad_s": float(v)} for n, (p, v) in self.held_state.items()},
            "operating_point": {d: {"phi_rad": float(p), "w_rad_s": float(v)} for d, p, v in zip(self.dofs, self.q, self.w)},
            "modes": [{
                "n": i + 1, "f_Hz": float(f),
                "shape": {d: float(s) for d, s in zip(self.dofs, self.shapes[:, i])},
                "kinetic_energy": {d: float(e) for d, e in zip(self.dofs, self.kinetic[i])},
                "strain_energy": {b: float(e[i]) for b, e in self.strain.items()},
                "zeta": None if not math.isfinite(self.zeta[i]) else float(self.zeta[i]),
            } for i, f in enumerate(self.frequencies)],
            "damped": [{"f_Hz": float(f), "zeta": float(z)} for f, z in self.damped],
            "M": self.M.tolist(), "K": self.K.tolist(), "C": self.C.tolist(),
            "notes": self.notes,
        }

    def write_json(self, path) -> Path:
        path = Path(path)
        path.write_text(json.dumps(self.as_dict(), indent=2))
        return path

    def table(self, share=0.05) -> str:
        """One line per mode: frequency, damping ratio, the inertias that move (kinetic share >= share)
        and the elements that are strained."""
        lines = [f"{self.system}: {len(self.dofs)} inertias ({', '.join(self.dofs)})"
                 + (f", held: {', '.join(self.held)}" if self.held else ""),
                 f"{'mode':>4} {'f [Hz]':>12} {'zeta':>8}  kinetic energy | strain energy (shares >= {share:g})"]
        for i, f in enumerate(self.frequencies):
            kin = ", ".join(f"{d} {e:.2f}" for d, e in sorted(zip(self.dofs, self.kinetic[i]), key=lambda t: -t[1])
                            if e >= share)
            strain = ", ".join(f"{b} {e[i]:.2f}" for b, e in sorted(self.strain.items(), key=lambda t: -t[1][i])
                               if e[i] >= share)
            z = f"{abs(self.zeta[i]) if abs(self.zeta[i]) < 5e-13 else self.zeta[i]:8.4f}" if math.isfinite(self.zeta[i]) else f"{'-':>8}"
            lines.append(f"{i + 1:4d} {f:12.4f} {z}  {kin} | {strain or '(rigid)'}")
        for n in self.notes:
            lines.append(f"note: {n}")
        return "\n".join(lines)


def modes(system, at=None, speeds=None, load=True, closed=True) -> Modes:
    """The modes of system about its operating point.

    at: {inertia: angle [rad]} given operating point (the rest at their start angles), or None for
    the static equilibrium under the mean loads (load=False: without the sources' torques).
    speeds: {inertia: speed [rad/s]} (default: the start speeds).  closed: linearise open meshes on
    the flank they lean on (systems.analysis.linear)."""
    lin = Linearizer(system, closed=closed)
    if not lin.dofs:
        raise LinearizationError(f"{system.name}: no Inertia block, nothing to linearise")
    q, w = lin.start_state()
    if speeds:
        w = w.copy()
        for d, v in speeds.items():
            w[_dof(lin, d)] = float(v)
    notes = list(lin.notes)
    if at is None:
        if not load:
            notes.append("equilibrium without the torque sources' torques (unloaded)")
        q, w, more = lin.equilibrium(q, w, load=load)
        notes += more
    else:
        q = q.copy()
        for d, v in at.items():
            q[_dof(lin, d)] = float(v)
        notes.append("operating point given")
    blocks, more = lin.tangents(q, w)
    notes += more
    n = len(lin.dofs)
    K = sum((Ke for Ke, _ in blocks.values()), np.zeros((n, n)))
    C = sum((Ce for _, Ce in blocks.values()), np.zeros((n, n)))
    asym = np.abs(K - K.T).max() / max(np.abs(K).max(), 1e-300)
    if asym > 1e-6:
        notes.append(f"the tangent stiffness is not symmetric (relative {asym:.3g}); its symmetric part is used")
    K, C = 0.5 * (K + K.T), 0.5 * (C + C.T)
    lam, V = eigh(K, lin.M)  # M-orthonormal columns
    tol = 1e-9 * max(abs(lam).max(), 1e-300)
    lam = np.where(np.abs(lam) < tol, 0.0, lam)
    if lam.min() < 0:
        notes.append(f"negative stiffness eigenvalue {lam.min():.4g}: the operating point is unstable")
    omega = np.sqrt(np.clip(lam, 0.0, None))
    shapes = V / np.take_along_axis(V, np.abs(V).argmax(axis=0)[None, :], axis=0)
    m_diag = np.diag(lin.M)
    kinetic = (m_diag[:, None] * V**2).T  # V is M-normalised: the shares sum to 1
    strain = {}
    for b, (Ke, _) in blocks.items():
        if np.any(Ke):
            e = np.einsum("im,ij,jm->m", V, 0.5 * (Ke + Ke.T), V)
            strain[b] = np.where(omega > 0, e / np.where(lam > 0, lam, 1.0), 0.0)
    zeta = np.array([(V[:, i] @ C @ V[:, i]) / (2 * omega[i]) if omega[i] > 0 else math.nan for i in range(n)])
    damped = []
    if np.any(C):
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(lin.M, K), -np.linalg.solve(lin.M, C)]])
        ev = eig(A, right=False)
        for s in sorted((s for s in ev if s.imag > 0), key=lambda s: s.imag):
            damped.append((s.imag / TWO_PI, -s.real / abs(s)))
    return Modes(system.name, list(lin.dofs), list(lin.held), q, w, lin.M, K, C, blocks, omega / TWO_PI, shapes,
                 kinetic, strain, zeta, damped, notes, dict(lin.held_state))


def _dof(lin, name):
    if name not in lin.index:
        raise LinearizationError(f"{name!r} is not an inertia of the system; inertias: {', '.join(lin.dofs)}")
    return lin.index[name]
