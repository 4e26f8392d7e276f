"""What each block declares for the engines, studies and the linearisation (components.ports.BlockSpec,
components.kernel.Kernel), and that the catalog refuses a declaration that does not hold."""
from __future__ import annotations

import dataclasses
import sys

import pytest

from components.catalog import SPECS, _check
from components.kernel import Kernel
from components.ports import Axis

NAMES = sorted(SPECS)


@pytest.mark.parametrize("name", NAMES)
def test_output_tuple_matches_the_spec_by_name(name):
    spec = SPECS[name]
    k = spec.kernel
    assert tuple(k.outputs) == tuple(v.name for v in spec.outputs)
    P = k.prepare(spec.checked({}))
    S = k.initial(P)
    assert len(S) == len(k.memory)
    u = tuple(float(v.start) for v in spec.inputs)
    y, _ = k.evaluate(P, k.start(P, S, 0.0, u), 0.0, u)
    assert len(y) == len(k.outputs)


@pytest.mark.parametrize("name", NAMES)
def test_named_slot_constants_are_the_positions_of_their_names(name):
    k = SPECS[name].kernel
    module = sys.modules[k.evaluate.__module__]
    for prefix, names in (("S_", k.memory), ("Y_", k.outputs)):
        for i, n in enumerate(names):
            const = getattr(module, prefix + n.upper(), None)
            assert const is None or const == i, (name, prefix + n.upper(), const, i)


def test_gear_mesh_reads_its_slots_by_name():
    # the mesh's memory and outputs are addressed through constants (the block with the most slots)
    from components.mesh import mesh

    assert mesh.S_IMPACTS == mesh.MEMORY.index("impacts") and mesh.Y_E_FRIC == mesh.OUTPUTS.index("E_fric")
    src = open(mesh.__file__).read()
    body = src[src.index("def evaluate("):src.index("# -- switching functions")]
    import re
    assert not re.search(r"\b[SPy]\[\d", body), "a positional slot index in GearMesh's evaluate/update"


def test_state_axes_start_where_their_parameters_say():
    # an Inertia and a LateralBearing report their start parameters as the first positions and speeds
    for name, starts in (("Inertia", {"phi_start": 0.3, "w_start": -2.0}),
                         ("LateralBearing", {"x_start": 1e-5, "vx_start": 0.01, "y_start": -2e-5, "vy_start": 0.02})):
        spec = SPECS[name]
        k = spec.kernel
        P = k.prepare(spec.checked(starts))
        u = tuple(float(v.start) for v in spec.inputs)
        y, _ = k.evaluate(P, k.initial(P), 0.0, u)
        out = dict(zip(k.outputs, y))
        for axis in spec.states:
            assert out[axis.position] == starts[axis.position_start]
            assert out[axis.speed] == starts[axis.speed_start]


def test_the_catalog_refuses_what_does_not_hold():
    spring = SPECS["SpringDamper"]
    swapped = dataclasses.replace(spring, kernel=dataclasses.replace(spring.kernel, outputs=spring.kernel.outputs[::-1]))
    not_a_record = dataclasses.replace(spring, kernel=sys.modules[spring.kernel.evaluate.__module__])
    bad_arity = dataclasses.replace(spring, kernel=Kernel(prepare=spring.kernel.prepare, evaluate=lambda P, S, u: 0))
    bad_axis = dataclasses.replace(SPECS["Inertia"], states=(Axis("phi", "omega", "a", "phi_start", "w_start"),))
    bad_table = dataclasses.replace(SPECS["TorqueSource"], tables={"trace": "N.m"})
    for spec, words in ((swapped, "one order for both"), (not_a_record, "not a components.kernel.Kernel"),
                        (bad_arity, "takes 3 arguments"), (bad_axis, "no output 'omega'"),
                        (bad_table, "table parameter 'trace'")):
        with pytest.raises(TypeError, match=words):
            _check({spec.name: spec})
