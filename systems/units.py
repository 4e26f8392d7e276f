"""Quantities with units at the edges: what a user types ("0.1 N*m/deg", "3000 rpm", "50 um")
converted to the SI unit a parameter is declared in, and SI values shown in the papers' units.

The blocks and the FMUs stay SI (components.units); only the command line, study files and
tables read from files come through here.  pint does the parsing, with one change to its
definitions: the radian is a dimension of its own, [angle], instead of pint's dimensionless
radian, so that an angle given for a stiffness per angle (N*m for N.m/rad) or a frequency for a
speed (Hz for rad/s: cycles or radians?) is a dimension error instead of a silent factor 2 pi.
"""
from __future__ import annotations

import functools
import math
import re
from pathlib import Path

from components.errors import BadInput


class UnitError(BadInput):
    """A quantity that does not parse, or whose dimension is not the parameter's; the message
    names the parameter, what was given and what it must be."""


# our unit names (components.units, "N.m/rad", "kg.m2", "rad/s2") -> pint expressions
def pint_expr(unit: str) -> str:
    if unit in ("", "1"):
        return "dimensionless"
    expr = unit.replace(".", "*")
    return re.sub(r"([A-Za-z])(\d+)", r"\1**\2", expr)  # kg*m2 -> kg*m**2, rad/s2 -> rad/s**2


@functools.lru_cache(maxsize=1)
def registry():
    import pint

    import shutil
    import tempfile

    here = Path(pint.__file__).parent
    text = (here / "default_en.txt").read_text()
    if "radian = [] = rad" not in text:  # pint changed its file: say so rather than go on silently
        raise RuntimeError("pint's default_en.txt has no 'radian = [] = rad' line to give angles a dimension")
    # pint reads definitions from files (with their @import): a copy with the one line changed
    folder = Path(tempfile.mkdtemp(prefix="backlash_units_"))
    shutil.copy(here / "constants_en.txt", folder / "constants_en.txt")
    (folder / "default_en.txt").write_text(text.replace("radian = [] = rad", "radian = [angle] = rad", 1))
    try:
        return pint.UnitRegistry(str(folder / "default_en.txt"), autoconvert_offset_to_baseunit=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def has_unit(text) -> bool:
    """Whether a --set value carries a unit (a number followed by a unit name)."""
    if not isinstance(text, str):
        return False
    try:
        float(text)
        return False
    except ValueError:
        return bool(re.match(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*[A-Za-z%µ]", text))


def to_unit(text: str, unit: str, what: str = "value") -> float:
    """The quantity `text` ("0.1 N*m/deg") in `unit` (ours: "N.m/rad"), as a float.  what: the
    parameter's name, for the error."""
    import pint

    ureg = registry()
    try:
        q = ureg.Quantity(text.replace("µ", "u"))
    except (pint.errors.PintError, SyntaxError, ValueError, TypeError, AttributeError) as e:
        raise UnitError(f"{what} = {text!r}: not a quantity pint reads ({e}); write e.g. '0.1 N*m/deg'") from None
    try:
        # by the factor below 1, multiplied or divided: the papers' values converted by hand as
        # 4 * DEG or 0.1 / DEG come out the same to the last bit
        target = pint_expr(unit)
        forward = float(ureg.Quantity(1.0, q.units).to(target).magnitude)
        if abs(forward) <= 1.0:
            return float(q.magnitude) * forward
        return float(q.magnitude) / float(ureg.Quantity(1.0, target).to(q.units).magnitude)
    except pint.errors.DimensionalityError:
        raise UnitError(f"{what} = {text!r}: wrong dimension {q.dimensionality} for a parameter in {unit} "
                        f"({ureg.Unit(pint_expr(unit)).dimensionality})") from None


def from_si(value: float, unit: str, display: str) -> float:
    """An SI value in `unit` shown in `display` (e.g. rad -> deg)."""
    return to_unit(f"{value!r} {pint_expr(unit)}" if unit not in ("", "1") else repr(value), display)


def convert(value, unit, what="value"):
    """A --set value: a quantity with a unit becomes a float in the parameter's unit; a plain
    number or text is returned as it is."""
    return to_unit(value, unit, what) if has_unit(value) else value


def display(value, unit, paper_unit) -> str:
    """'5.7296 N.m/rad = 0.1 N*m/deg': the SI value beside the paper's unit."""
    if not paper_unit or not isinstance(value, (int, float)) or isinstance(value, bool):
        return ""
    v = from_si(float(value), unit, paper_unit)
    return f"{_g(v)} {paper_unit}"


def _g(v):
    return f"{v:.6g}" if math.isfinite(v) else repr(v)
