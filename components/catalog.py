"""All blocks of the library by name (the FMU build and the systems layer read this)."""
from . import antibacklash, clutch, inertia, lateral, sources, spring_damper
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
    )
}
