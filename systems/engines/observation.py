"""What a run observes, declared once from the system, for every engine (libcosim's observers):

    obs = Observation.of(system, clock, units)
    obs.record       the rows' columns ("block.port"), in order, with obs.units
    obs.every        a row every `every` points (the clock's output interval)
    obs.bonds        the power bonds whose delivered and received energies are summed (bonds.py)
    obs.every_step   the columns whose mean square over every step of an output interval is kept
                     beside the rows (the rattle index from all the steps' samples)
    obs.finite       a non-finite recorded or transferred value stops the run

The Python master realises it as Python observers (observers.py: Samples, FiniteCheck,
Recording; bonds.BondEnergies), the compiled engine as statements of its generated loop
(compiled.Plan), the C master as the arrays its loop walks (fmu_master._Arrays), the libcosim
child as its sampling: each engine only decides how, none what.
"""
from __future__ import annotations

from dataclasses import dataclass

from systems.engines.bonds import find_bonds


@dataclass(frozen=True)
class Observation:
    record: tuple
    units: tuple
    every: int
    bonds: tuple
    every_step: tuple = ()
    finite: bool = True

    @classmethod
    def of(cls, system, clock, units) -> "Observation":
        record = tuple(system.record)
        if len(units) != len(record):
            raise ValueError(f"{len(units)} units for {len(record)} recorded signals")
        # fresh bonds per run: each sums its own energies
        every_step = tuple(record.index(n) for n in system.info.get("every_step", ()) if n in record)
        return cls(record, tuple(units), clock.every, tuple(find_bonds(system)), every_step)
