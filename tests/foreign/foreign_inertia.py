"""Build ForeignInertia.fmu: a hand-written C inertia packaged as another tool would export it.

Importable by path (no relative imports): ``build_foreign_inertia(dest_dir)`` compiles inertia.c
with the system C compiler against the FMI 2.0 headers shipped with fmpy, writes
modelDescription.xml and zips both into ``dest_dir/ForeignInertia.fmu``.  The physics is the
library's Inertia term for term, so the binary is built with -ffp-contract=off (no fused
multiply-add) to round as Python does.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

MODEL_IDENTIFIER = "ForeignInertia"
SOURCE = Path(__file__).resolve().parent / "inertia.c"
TORQUES = [f"torque{i}" for i in range(1, 7)]

# (name, value reference, causality, unit, description, start)
VARIABLES = [
    ("inertia", 1, "parameter", "kg.m2", "Moment of inertia", 1.0e-3),
    ("angleStart", 2, "parameter", "rad", "Angle before the first step", 0.0),
    ("speedStart", 3, "parameter", "rad/s", "Angular speed before the first step", 0.0),
    *[(name, 11 + i, "input", "N.m", f"Torque applied to the body by connection {i + 1}", 0.0)
      for i, name in enumerate(TORQUES)],
    ("angle", 30, "output", "rad", "Absolute rotation angle", None),
    ("speed", 31, "output", "rad/s", "Angular speed (synchronous estimate at the communication point)", None),
    ("acceleration", 32, "output", "rad/s2", "Angular acceleration from the torques currently applied", None),
]

# output -> the variables it depends on: (at communication points, at initialization)
DEPENDENCIES = {
    "angle": ([], ["angleStart"]),
    "speed": ([], ["speedStart"]),
    "acceleration": (TORQUES, ["inertia", *TORQUES]),
}

# unit name -> SI base unit exponents
UNITS = {
    "kg.m2": {"kg": 1, "m": 2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
}


def _shared():
    """tests/foreign/c_fmu.py, loaded by path like this module."""
    spec = importlib.util.spec_from_file_location("c_fmu", Path(__file__).resolve().parent / "c_fmu.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _model_description() -> str:
    c = _shared()
    return c.model_description(MODEL_IDENTIFIER, c.guid(SOURCE, "FI_GUID"),
                               "Rotational inertia with six torque inputs (hand-written C, foreign to the library)",
                               "hand-written C, tests/foreign/foreign_inertia.py", SOURCE, UNITS, VARIABLES, DEPENDENCIES,
                               bounded=("inertia",))


def build_foreign_inertia(dest_dir) -> Path:
    """Compile and package ForeignInertia; return the path of dest_dir/ForeignInertia.fmu."""
    return _shared().package(MODEL_IDENTIFIER, SOURCE, _model_description(), dest_dir)


if __name__ == "__main__":
    import sys

    print(build_foreign_inertia(sys.argv[1] if len(sys.argv) > 1 else "."))
