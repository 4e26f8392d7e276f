"""Whether a run resolved what it simulated, said in the run's summary instead of left silent.

Two signs of a step too long for the dynamics:
* short contacts: a mesh contact that ends after fewer than n_resolve steps (GearMesh counts
  them; 10 steps keep a drop test's restitution within 0.5 %, 5 lose 3 %, 2 lose 90 %).  Past
  SHORT_FRACTION of the contacts in the metrics' window, the run is under-resolved;
* bond energy residuals: a power bond whose delivered and received energies differ by more
  than BOND_RESIDUAL of the energy it carried (the residual is first order in the step).
"""
from __future__ import annotations

SHORT_FRACTION = 0.10
BOND_RESIDUAL = 0.10


def resolution(steady, system, bonds) -> dict:
    """steady: the results over the metrics' window; bonds: the run's bond residual dicts."""
    meshes, warnings = {}, []
    for name, block in system.blocks.items():
        if block.type != "GearMesh" or f"{name}.impacts" not in steady or len(steady.time) < 2:
            continue
        impacts = float(steady[f"{name}.impacts"][-1] - steady[f"{name}.impacts"][0])
        short = float(steady[f"{name}.short_contacts"][-1] - steady[f"{name}.short_contacts"][0])
        fraction = short / impacts if impacts else 0.0
        meshes[name] = {"contacts": impacts, "short_contacts": short, "short_fraction": fraction,
                        "n_resolve": system.param(name, "n_resolve")}
        if fraction > SHORT_FRACTION:
            warnings.append(f"under-resolved: {short:.0f} of the {impacts:.0f} contacts of {name} in the metrics' "
                            f"window lasted fewer than {meshes[name]['n_resolve']} steps (> {SHORT_FRACTION:.0%}); "
                            f"shorten the step")
    for b in bonds:
        if b["relative"] > BOND_RESIDUAL:
            warnings.append(f"under-resolved: bond {b['bond']} lost {b['relative']:.0%} of its energy between the two "
                            f"sides (> {BOND_RESIDUAL:.0%}); shorten the step")
    return {"meshes": meshes, "short_fraction_limit": SHORT_FRACTION, "bond_residual_limit": BOND_RESIDUAL,
            "warnings": warnings}
