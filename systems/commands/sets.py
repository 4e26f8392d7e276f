"""The --set NAME=VALUE parsing that `run` and `modes` share: a topology parameter or a block's
(BLOCK.PARAM), a value with or without a unit (converted to the parameter's SI unit by pint), and
the system built from them.  Every problem is BadInput naming the --set."""
from __future__ import annotations

from systems import topologies
from systems.commands.guard import BadInput


def parse_value(text):
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def _quantity(value, unit, name):
    """A --set value with a unit ("0.1 N*m/deg") in the parameter's own unit; others as given."""
    from systems.units import UnitError, convert

    try:
        return convert(value, unit, f"--set {name}")
    except UnitError as e:
        raise BadInput(str(e)) from None


def _block_unit(system, block, param):
    from components.catalog import SPECS

    try:
        return SPECS[system.blocks[block].type].var(param).unit
    except KeyError:
        return ""  # a foreign FMU's parameter, or none: the block's own check says so


def _split(sets):
    """--set items as [(name, value)], each checked for its NAME=VALUE form."""
    out = []
    for item in sets:
        if "=" not in item:
            raise BadInput(f"--set {item!r}: expected NAME=VALUE")
        key, val = item.split("=", 1)
        out.append((key.strip(), parse_value(val.strip())))
    return out


def _set_blocks(system, block_over):
    for key, val in block_over.items():
        block, param = key.split(".", 1)
        if block not in system.blocks:
            raise BadInput(f"--set {key}: no block {block!r}; blocks: {', '.join(system.blocks)}")
        system.blocks[block].params[param] = _quantity(val, _block_unit(system, block, param), key)


def _tables(system):
    from systems.tables import resolve_tables

    try:
        return resolve_tables(system)  # --set engine.table=@trace.csv: the file's table, in SI
    except (OSError, ValueError) as e:
        raise BadInput(str(e)) from None


def make_system(name, sets, stop=None):
    top_over, block_over = {}, {}
    for key, val in _split(sets):
        (block_over if "." in key else top_over)[key] = val
    mod = topologies.get(name)
    top_over = {k: _quantity(v, mod.DEFAULTS[k][1] if k in mod.DEFAULTS else "", k) for k, v in top_over.items()}
    try:
        system = mod.build(**top_over)
    except (KeyError, ValueError, TypeError) as e:  # the topology names the parameter and what it takes
        raise BadInput(f"--set: {e.args[0] if e.args else e}") from None
    _set_blocks(system, block_over)
    if block_over:  # the operating point of the parameters that run (topologies.with_start)
        topologies.with_start(system)  # a LinearizationError is bad input, and says start = 'operating'
    if stop is not None:
        system.stop = stop
    return _tables(system)


def apply_sets(system, sets):
    """--set BLOCK.PARAM=VALUE on a system read from a file (it has blocks, no topology
    parameters); the system, changed."""
    pairs = _split(sets)
    top = [k for k, _ in pairs if "." not in k]
    if top:
        raise BadInput(f"--set {', '.join(top)}: a system file takes BLOCK.PARAM=VALUE only (it has no topology "
                       f"parameters); blocks: {', '.join(system.blocks)}")
    _set_blocks(system, dict(pairs))
    return _tables(system)
