"""Seed 004's linear models against ours (docs/modes.md).

    python scripts/modes_seed004.py

Table 2 (the detailed neutral model: flywheel, clutch in its idle stage, hub, input shaft, primary
shaft and the five unloaded gears, each on its Table 1 mean mesh stiffness) and the reduced model
of Fig. 5a per gear (its highest mode: 3.25 / 3.99 / 4.83 / 4.83 / 4.97 kHz).  Both built from the
driveline topology's blocks and linearised by systems.analysis.modes (neutral: no mean torque, so
the clutch sits in its idle stage k1, as the seed linearises it).
"""
from __future__ import annotations

from pathlib import Path


from systems.analysis.modes import modes
from systems.model import System
from systems.topologies import driveline

TABLE2 = [0.0, 5.4, 478.0, 3129.9, 3670.5, 3944.6, 4187.4, 6424.4]
REDUCED_TOP = {1: 3250.0, 2: 3992.1, 3: 4828.3, 4: 4828.6, 5: 4973.5}


def detailed(**over) -> System:
    """The driveline with all five unloaded gears meshing with the primary shaft (no drag: the
    shaft's six torque inputs take the input shaft and the five meshes)."""
    s = driveline.build(**over)
    blocks = {k: v for k, v in s.to_dict()["blocks"].items() if k not in ("mesh", "gear", "drag_gear", "drag_shaft")}
    conns = [str(c) for c in s.connections if not any(x in (c.src, c.dst) for x in ("mesh", "gear", "drag_gear",
                                                                                      "drag_shaft"))]
    for g, inp in zip(range(1, 6), ("tau_b", "tau_c", "tau_d", "tau_e", "tau_f")):
        one = driveline.build(gear=g, **over).to_dict()["blocks"]
        blocks[f"mesh{g}"], blocks[f"gear{g}"] = one["mesh"], one["gear"]
        conns += [f"shaft.phi -> mesh{g}.phi_a", f"shaft.w -> mesh{g}.w_a", f"gear{g}.phi -> mesh{g}.phi_b",
                  f"gear{g}.w -> mesh{g}.w_b", f"mesh{g}.tau_a -> shaft.{inp}", f"mesh{g}.tau_b -> gear{g}.tau_a"]
    return System("driveline_table2", blocks, conns, kind="")


def main():
    m = modes(detailed(), load=False)
    print(m.table())
    print("\nTable 2, seed 004 against ours (Hz):")
    for i, (a, b) in enumerate(zip(TABLE2, m.frequencies), start=1):
        print(f"  mode {i}: seed {a:8.1f}   ours {b:9.1f}   {'' if a == 0 else f'{(b - a) / a:+.1%}'}")
    print("\nreduced model (Fig. 5a), highest mode per gear (Hz), clutch idle stage / drive stage:")
    for g, want in REDUCED_TOP.items():
        idle = modes(driveline.build(gear=g), load=False).frequencies
        drive = modes(driveline.build(gear=g)).frequencies
        print(f"  gear {g}: seed {want:7.1f}   ours {idle[-1]:7.1f} ({(idle[-1] - want) / want:+.1%})  "
              f"[{', '.join(f'{f:.1f}' for f in idle[1:])}]   drive stage [{', '.join(f'{f:.1f}' for f in drive[1:])}]")


if __name__ == "__main__":
    main()
