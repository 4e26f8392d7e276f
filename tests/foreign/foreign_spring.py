"""Build ForeignSpring.fmu: a hand-written C spring-damper packaged as another tool would export it.

Importable by path (no relative imports): ``build_foreign_spring(dest_dir)`` compiles
spring_damper.c with the system C compiler against the FMI 2.0 headers shipped with fmpy,
writes modelDescription.xml and zips both into ``dest_dir/ForeignSpring.fmu``.  Built with
-ffp-contract=off: where the target has FMA (aarch64, -march=native) GCC would otherwise fuse
c*x + d*y and round differently from the library's SpringDamper.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

MODEL_IDENTIFIER = "ForeignSpring"
SOURCE = Path(__file__).resolve().parent / "spring_damper.c"

# (name, value reference, causality, unit, description, start)
VARIABLES = [
    ("stiffness", 100, "parameter", "N.m/rad", "Torsional stiffness of the spring", 1.0e4),
    ("damping", 101, "parameter", "N.m.s/rad", "Viscous damping coefficient", 0.0),
    ("angleOffset", 102, "parameter", "rad", "Relative angle angleB - angleA at which the spring is unloaded", 0.0),
    ("angleA", 7, "input", "rad", "Absolute angle of flange A", 0.0),
    ("speedA", 8, "input", "rad/s", "Angular speed of flange A", 0.0),
    ("angleB", 9, "input", "rad", "Absolute angle of flange B", 0.0),
    ("speedB", 10, "input", "rad/s", "Angular speed of flange B", 0.0),
    ("torqueA", 20, "output", "N.m", "Torque exerted on the body at flange A (+springTorque)", None),
    ("torqueB", 21, "output", "N.m", "Torque exerted on the body at flange B (-springTorque)", None),
    ("springTorque", 22, "output", "N.m",
     "Spring-damper torque stiffness*(angleB-angleA-angleOffset) + damping*(speedB-speedA)", None),
]

# unit name -> SI base unit exponents
UNITS = {
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
}


def _shared():
    """tests/foreign/c_fmu.py, loaded by path like this module."""
    spec = importlib.util.spec_from_file_location("c_fmu", Path(__file__).resolve().parent / "c_fmu.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _dependencies():
    """every output depends on every input (and, at initialization, on the parameters too)"""
    inputs = [v[0] for v in VARIABLES if v[2] == "input"]
    knowns = [v[0] for v in VARIABLES if v[2] in ("parameter", "input")]
    return {v[0]: (inputs, knowns) for v in VARIABLES if v[2] == "output"}


def _model_description() -> str:
    c = _shared()
    return c.model_description(MODEL_IDENTIFIER, c.guid(SOURCE, "FS_GUID"),
                               "Rotational spring-damper between two flanges (hand-written C, foreign to the library)",
                               "hand-written C, tests/foreign/build.py", SOURCE, UNITS, VARIABLES, _dependencies(),
                               bounded=("stiffness",))


def build_foreign_spring(dest_dir) -> Path:
    """Compile and package ForeignSpring; return the path of dest_dir/ForeignSpring.fmu."""
    return _shared().package(MODEL_IDENTIFIER, SOURCE, _model_description(), dest_dir)


if __name__ == "__main__":
    import sys

    print(build_foreign_spring(sys.argv[1] if len(sys.argv) > 1 else "."))
