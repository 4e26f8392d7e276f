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

from systems import topologies
from systems.commands.sets import parse_value, make_system
from systems.model import System, SystemError_
from systems.analysis.linear import LinearizationError
from systems.analysis.modes import modes


def _pairs(items, what):
    out = {}
    for item in items:
        if "=" not in item:
            raise SystemExit(f"--{what} {item!r}: expected NAME=VALUE")
        k, v = item.split("=", 1)
        out[k.strip()] = float(v)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="modes", description=__doc__.split("\n\n")[0])
    ap.add_argument("topology", nargs="?", default="driveline", choices=topologies.NAMES)
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a topology parameter, or BLOCK.PARAM (as for run)")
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
    args = ap.parse_args(argv if argv is not None else sys.argv[1:])
    try:
        system = System.from_toml(args.system) if args.system else make_system(args.topology, args.set)
        if args.system and args.set:
            for item in args.set:
                key, val = item.split("=", 1)
                block, param = key.split(".", 1)
                system.blocks[block].params[param] = parse_value(val)
        m = modes(system, at=_pairs(args.at, "at") or None, speeds=_pairs(args.speed, "speed") or None,
                  load=not args.unloaded, closed=not args.open)
    except (LinearizationError, SystemError_, ValueError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    print(m.table())
    path = m.write_json(args.out / "modes.json")
    print(f"-> {path}")
    if args.campbell:
        from systems.analysis.campbell import campbell, plot

        try:
            lo, hi = (float(x) for x in args.campbell.split(":"))
            c = campbell(system, m, (lo, hi), input=args.input, harmonics=range(1, args.harmonics + 1))
        except (LinearizationError, ValueError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        print(c.table())
        (args.out / "campbell.json").write_text(json.dumps(c.as_dict(), indent=2))
        plot(c, args.out / "campbell.png")
        print(f"-> {args.out / 'campbell.json'}, {args.out / 'campbell.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
