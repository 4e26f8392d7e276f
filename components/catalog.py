"""All blocks of the library by name (the FMU build and the systems layer read this).  Adding a
block: its module in components/, its SPEC in the list below; each spec is checked here when the
catalog loads (its Kernel record and its declarations, BlockSpec.problems)."""
from . import antibacklash, clutch, ground, inertia, lateral, sources, spring_damper
from .mesh import mesh

SPECS = {
    s.name: s
    for s in (
        inertia.SPEC,
        spring_damper.SPEC,
        clutch.SPEC,
        mesh.SPEC,
        antibacklash.SPEC,
        sources.TORQUE_SOURCE,
        sources.SPEED_SOURCE,
        sources.LOAD,
        lateral.LATERAL_BEARING,
        lateral.LINE_OF_ACTION,
        ground.SPEC,
    )
}


def _check(specs):
    problems = [p for spec in specs.values() for p in spec.problems()]
    if problems:
        raise TypeError("the block catalog does not hold:\n" + "\n".join(problems))


_check(SPECS)
