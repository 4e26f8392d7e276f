"""The `modes` command: natural frequencies and mode shapes of a topology or a system file,
linearised about its operating point (systems.analysis.modes), and its Campbell diagram.

    modes driveline [--set gear=4 --set clutch.k1=10]     static equilibrium under the mean loads
    modes driveline --unloaded                            without the sources' mean torques (seed 004's
                                                          neutral linear model: the clutch in its idle stage)
    modes --system my_system.toml --at gear=0.01          a given operating point (angles in rad)
    modes powersplit --campbell 1000:6000 --input inH     mesh and shaft orders against input speed [rpm]
    modes antibacklash --open                             open meshes keep their zero stiffness

Prints a table, writes modes.json (and campbell.json, campbell.png with --campbell) into --out
(default: the current folder).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import math

from systems import topologies
from systems.commands import guard
from systems.commands.guard import BadInput
from systems.commands.runfolder import writable
from systems.commands.sets import apply_sets, make_system
from systems.model import System
from systems.analysis.modes import modes


def _pairs(items, what, unit):
    """--at/--speed NAME=NUMBER items as {name: float}, each one checked."""
    out = {}
    for item in items:
        if "=" not in item:
            raise BadInput(f"--{what} {item!r}: expected INERTIA=NUMBER")
        k, v = item.split("=", 1)
        try:
            x = float(v)
        except ValueError:
            x = math.nan
        if not math.isfinite(x):
            raise BadInput(f"--{what} {item!r}: {v.strip()!r} is not a finite number [{unit}]")
        out[k.strip()] = x
    return out


def _range(text):
    """--campbell FROM:TO [rpm], two finite numbers, 0 <= FROM < TO."""
    parts = text.split(":")
    try:
        lo, hi = (float(x) for x in parts)
    except ValueError:
        lo = hi = math.nan
    if len(parts) != 2 or not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
        raise BadInput(f"--campbell {text!r}: expected FROM:TO, input speeds in rpm with 0 <= FROM < TO "
                       "(e.g. 1000:6000)")
    return lo, hi


def main(argv=None):
    ap = argparse.ArgumentParser(prog="modes", description=__doc__.split("\n\n")[0])
    ap.add_argument("topology", nargs="?", default="driveline", choices=topologies.NAMES)
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a topology parameter, or BLOCK.PARAM (as for run; a system file takes BLOCK.PARAM only)")
    ap.add_argument("--system", type=Path, help="a system TOML file instead of a topology")
    ap.add_argument("--at", action="append", default=[], metavar="INERTIA=ANGLE",
                    help="give the operating point (rad; the others at their start angles) instead of solving for it")
    ap.add_argument("--speed", action="append", default=[], metavar="INERTIA=SPEED", help="speeds [rad/s] at the "
                    "operating point (default: the start speeds, or the steady speed the loads' damping sets)")
    ap.add_argument("--unloaded", action="store_true", help="equilibrium without the torque sources' mean torques")
    ap.add_argument("--open", action="store_true", help="an open mesh keeps its zero stiffness (default: closed on "
                    "the flank it leans on)")
    ap.add_argument("--campbell", metavar="FROM:TO", help="Campbell diagram over this input speed range [rpm]")
    ap.add_argument("--input", help="the node whose speed is the input speed (default: the first speed source, "
                    "else the first inertia)")
    ap.add_argument("--harmonics", type=int, default=3, help="mesh-order harmonics in the Campbell diagram (default 3)")
    ap.add_argument("--out", type=Path, default=Path("."), help="folder for modes.json (default: here)")
    ap.add_argument("--debug", action="store_true", help="show the traceback of an error")
    args = ap.parse_args(argv if argv is not None else sys.argv[1:])
    return guard.run(lambda: _main(args), debug=args.debug)


def _main(args):
    # every option checked before anything is computed or written
    at, speeds = _pairs(args.at, "at", "rad"), _pairs(args.speed, "speed", "rad/s")
    rpm = _range(args.campbell) if args.campbell else None
    if args.harmonics < 1:
        raise BadInput(f"--harmonics {args.harmonics}: at least 1 (the mesh orders drawn: 1 .. harmonics)")
    if args.system:
        system = apply_sets(System.from_toml(args.system), args.set)
    else:
        system = make_system(args.topology, args.set)
    system.validate()  # an unknown block type or a parameter out of range, named, before linearising
    m = modes(system, at=at or None, speeds=speeds or None, load=not args.unloaded, closed=not args.open)
    c = None
    if rpm:
        from systems.analysis.campbell import campbell

        c = campbell(system, m, rpm, input=args.input, harmonics=range(1, args.harmonics + 1))
    writable(args.out, "--out", "modes.json into it")  # all computed: now or never written
    print(m.table())
    print(f"-> {m.write_json(args.out / 'modes.json')}")
    if c is not None:
        from systems.analysis.campbell import plot

        print(c.table())
        (args.out / "campbell.json").write_text(json.dumps(c.as_dict(), indent=2))
        plot(c, args.out / "campbell.png")
        print(f"-> {args.out / 'campbell.json'}, {args.out / 'campbell.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
