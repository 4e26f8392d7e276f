"""Campbell diagram: the excitation orders of a system against its input speed, with its natural
frequencies (systems.analysis.modes) as horizontal lines, and where they cross.

An order is a number of events per revolution of the input: a mesh excites at z_a times its
pinion's speed (the tooth passing frequency, seed 003's mesh frequency f_m = z n / 60) and its
harmonics, a shaft at its own speed (unbalance, once per revolution).  The speeds of the nodes
relative to the input come from the operating point of the modes (the steady motion: each
inertia's speed, each speed source's), so the ratios are the system's own kinematics, not a
table.  An order o meets a mode of frequency f at the input speed n = 60 f / o rpm.

    c = campbell(system, modes(system), (1000, 6000), input="inH")
    print(c.table()); plot(c, "campbell.png")
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from systems.analysis.linear import LinearizationError

RPM = 2 * math.pi / 60


@dataclass
class Order:
    label: str      # what excites: "m12H/m13H mesh x1", "inH shaft x1"
    kind: str       # mesh | shaft
    order: float    # events per input revolution
    harmonic: int
    blocks: list


@dataclass
class Crossing:
    order: str
    value: float    # the order
    mode: int       # 1-based mode number of the modes
    f_Hz: float
    rpm: float


@dataclass
class Campbell:
    system: str
    input: str
    rpm: tuple                  # the input speed range
    orders: list
    frequencies: list           # (mode number, f Hz) of the modes with f > 0
    crossings: list = field(default_factory=list)
    ratios: dict = field(default_factory=dict)  # node -> speed / input speed

    def lines(self, n=2):
        """{order label: (rpm, f Hz)}: each order's line over the speed range."""
        rpm = np.linspace(self.rpm[0], self.rpm[1], n)
        return {o.label: (rpm, o.order * rpm / 60.0) for o in self.orders}

    def near(self, rpm, tol):
        """The crossings within tol rpm of a speed."""
        return [c for c in self.crossings if abs(c.rpm - rpm) <= tol]

    def table(self) -> str:
        lines = [f"Campbell diagram of {self.system}: input {self.input}, {self.rpm[0]:g}-{self.rpm[1]:g} rpm",
                 "orders: " + ", ".join(f"{o.label} {o.order:.5g}" for o in self.orders),
                 f"{'rpm':>9} {'order':>10} {'f [Hz]':>11} {'mode':>4}  excitation"]
        for c in self.crossings:
            lines.append(f"{c.rpm:9.1f} {c.value:10.5g} {c.f_Hz:11.4f} {c.mode:4d}  {c.order}")
        return "\n".join(lines)

    def as_dict(self) -> dict:
        return {"system": self.system, "input": self.input, "rpm": list(self.rpm), "ratios": self.ratios,
                "orders": [o.__dict__ for o in self.orders],
                "modes": [{"n": n, "f_Hz": f} for n, f in self.frequencies],
                "crossings": [c.__dict__ for c in self.crossings]}


def _group(items):
    """Merge (order, label, blocks) entries of the same order (equal to 1e-9): one line each."""
    out = []
    for order, label, blocks in sorted(items):
        if out and math.isclose(out[-1][0], order, rel_tol=1e-9):
            out[-1][1].append(label)
            out[-1][2].extend(blocks)
        else:
            out.append((order, [label], list(blocks)))
    return out


def campbell(system, m, rpm, input=None, harmonics=(1, 2, 3), shaft_harmonics=(1,), fmax=None) -> Campbell:
    """Orders of every GearMesh (z_a x its pinion's speed ratio x harmonic) and of every node's
    speed (x shaft_harmonics) relative to the input node, and their crossings with the modes m
    over rpm = (from, to)."""
    speeds = {d: float(v) for d, v in zip(m.dofs, m.w)}
    speeds.update({n: float(s[1]) for n, s in m.held_state.items()})
    if input is None:
        input = m.held[0] if m.held else m.dofs[0]
    if input not in speeds:
        raise LinearizationError(f"--input {input!r}: not a node of {system.name}; nodes: {', '.join(speeds)}")
    w_in = speeds[input]
    if w_in == 0.0:
        raise LinearizationError(f"{input} does not turn at the operating point: the orders need a rotating one "
                                 f"(give speeds, or a topology speed such as speed_rpm)")
    ratios = {n: w / w_in for n, w in speeds.items()}
    items = []
    for name, b in system.blocks.items():
        if b.type != "GearMesh":
            continue
        pinion = next((c.src for c in system.connections if c.dst == name and c.input == "phi_a"), None)
        if pinion is None or pinion not in ratios:
            continue
        z = system.param(name, "z_a")
        for h in harmonics:
            items.append((abs(z * ratios[pinion]) * h, (name, h), [name]))
    orders = [Order(f"{'/'.join(n for n, _ in labels)} mesh x{labels[0][1]}", "mesh", o, labels[0][1], blocks)
              for o, labels, blocks in _group(items)]
    shaft = []
    for n, r in ratios.items():
        if r != 0.0:
            for h in shaft_harmonics:
                shaft.append((abs(r) * h, (n, h), [n]))
    orders += [Order(f"{'/'.join(n for n, _ in labels)} shaft x{labels[0][1]}", "shaft", o, labels[0][1], blocks)
               for o, labels, blocks in _group(shaft)]
    freqs = [(i + 1, float(f)) for i, f in enumerate(m.frequencies) if f > 0 and (fmax is None or f <= fmax)]
    crossings = []
    for o in orders:
        for n, f in freqs:
            speed = 60.0 * f / o.order
            if rpm[0] <= speed <= rpm[1]:
                crossings.append(Crossing(o.label, o.order, n, f, speed))
    crossings.sort(key=lambda c: c.rpm)
    return Campbell(system.name, input, (float(rpm[0]), float(rpm[1])), orders, freqs, crossings, ratios)


def plot(c: Campbell, path=None, ax=None, kinds=("mesh", "shaft")):
    """Draw the diagram: orders as lines through the origin, modes as horizontal lines, crossings as
    markers.  Returns what was drawn: {"orders": {label: (rpm, f)}, "modes": [f], "crossings": (rpm, f)}."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(12, 6))
    drawn = {"orders": {}, "modes": [], "crossings": None}
    fmax = max([f for _, f in c.frequencies] + [1.0]) * 1.15
    for o in c.orders:
        if o.kind not in kinds:
            continue
        rpm, f = c.lines()[o.label]
        ax.plot(rpm, f, lw=0.9, ls="-" if o.kind == "mesh" else ":", label=f"{o.label} ({o.order:.4g})")
        drawn["orders"][o.label] = (rpm, f)
    for n, f in c.frequencies:
        ax.axhline(f, color="0.5", lw=0.6, ls="--")
        drawn["modes"].append(f)
    xs = np.array([x.rpm for x in c.crossings if next(o for o in c.orders if o.label == x.order).kind in kinds])
    ys = np.array([x.f_Hz for x in c.crossings if next(o for o in c.orders if o.label == x.order).kind in kinds])
    ax.plot(xs, ys, "ko", ms=4, label="crossings")
    drawn["crossings"] = (xs, ys)
    ax.set_xlim(*c.rpm)
    ax.set_ylim(0, fmax)
    ax.set_xlabel(f"input speed {c.input} [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(f"Campbell diagram, {c.system} (dashed: natural frequencies)")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax.grid(alpha=0.3)
    if own and path is not None:
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return drawn
