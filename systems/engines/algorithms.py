"""The two orders in which a fixed-step master transfers values and steps the FMUs (libcosim
calls them algorithms; the observers only read).

* GaussSeidel (ours, the default): at t_n set every input in dependency order (inertia states
  first, then the torques the force elements compute from them), then doStep every FMU.
* Jacobi (libcosim's fixed-step algorithm, fmpy.ssp.simulate_ssp): doStep every FMU with the
  inputs it holds, then transfer every output at t_n + h.  With initial_transfer the inputs are
  set in dependency order once before the first step, as libcosim's initialization does;
  without it they keep their start values for the first step, as fmpy.ssp.simulate_ssp does.
"""
from __future__ import annotations


class GaussSeidel:
    name = "gauss-seidel"

    def before(self, master, n, t):
        master.propagate(t)

    def after(self, master, t, h):
        master.advance(t, h)


class Jacobi:
    name = "jacobi"

    def __init__(self, initial_transfer=True):
        self.initial_transfer = initial_transfer

    def before(self, master, n, t):
        if n == 0 and self.initial_transfer:
            master.propagate(t)

    def after(self, master, t, h):
        master.advance(t, h)
        master.transfer_jacobi(t + h)


def algorithm(order="gauss-seidel", initial_transfer=True):
    if order == "gauss-seidel":
        if not initial_transfer:
            raise ValueError("initial_transfer=False is a Jacobi master's; Gauss-Seidel transfers at every point")
        return GaussSeidel()
    if order == "jacobi":
        return Jacobi(initial_transfer)
    raise ValueError(f"order {order!r}: expected 'gauss-seidel' or 'jacobi'")
