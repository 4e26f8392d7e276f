"""Measured excitation from files: a CSV of two columns (x, value) becomes the table string a
TorqueSource or SpeedSource takes (components.sources), in SI, so the system file and the FMU
carry the numbers themselves and run without the file.

    time [s],tau [N*m]          angle [deg],tau [N*m]          time [s],w [rpm]
    0.0,2.0                     0,2.0                          0.0,750
    ...                         ...                            ...

A header's units in brackets are converted with pint (systems.units); a column without one is
taken as SI.  On the command line: --set engine.table=@trace.csv.
"""
from __future__ import annotations

import csv
import re
from pathlib import Path

from systems.units import UnitError, to_unit

_HEAD = re.compile(r"^(?P<name>.*?)\s*\[(?P<unit>[^\]]*)\]\s*$")


def read_table(path, x_unit: str, v_unit: str) -> str:
    """The file's (x, value) rows in x_unit and v_unit, as 'x v; x v; ...' with every digit kept."""
    path = Path(path)
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise UnitError(f"{path}: no rows")
    units = ("", "")
    try:
        float(rows[0][0])
    except ValueError:  # a header
        heads = [_HEAD.match(h.strip()) for h in rows[0][:2]]
        units = tuple(m["unit"] if m else "" for m in heads)
        rows = rows[1:]
    factors = [_factor(u, target, path) for u, target in zip(units, (x_unit, v_unit))]
    try:
        pairs = [(float(r[0]) * factors[0], float(r[1]) * factors[1]) for r in rows]
    except (ValueError, IndexError) as e:
        raise UnitError(f"{path}: every row must be two numbers x, value ({e})") from None
    return "; ".join(f"{x!r} {v!r}" for x, v in pairs)


def _factor(unit, target, path):
    return 1.0 if not unit else to_unit(f"1 {unit}", target, f"{path} column [{unit}]")


def resolve_tables(system):
    """Every table parameter (BlockSpec.tables) given as "@file.csv" replaced by the file's table in
    SI: x in s against time, rad against angle (the block's `against`), values in the unit the
    block declares."""
    from components.catalog import SPECS

    for name, block in system.blocks.items():
        spec = SPECS.get(block.type)
        for param, v_unit in (spec.tables.items() if spec is not None else ()):
            value = block.params.get(param)
            if not (isinstance(value, str) and value.startswith("@")):
                continue
            against = block.params.get("against", spec.var("against").start)
            angle = against in (1, "angle")
            block.params[param] = read_table(value[1:], "rad" if angle else "s", v_unit)
    return system
