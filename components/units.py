"""SI units used by the blocks, with their base-unit exponents for FMI's UnitDefinitions."""

# FMI 2.0 BaseUnit exponents in the order the standard lists them
BASE_ORDER = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

# unit name -> exponents of (kg, m, s, rad); FMI 2.0 BaseUnit attributes
UNITS = {
    "1": {},
    "s": {"s": 1},
    "Hz": {"s": -1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "rad/s3": {"rad": 1, "s": -3},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "s/m": {"m": -1, "s": 1},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "kg.m2": {"kg": 1, "m": 2},
    "kg": {"kg": 1},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
}

DEG = 3.141592653589793 / 180.0  # rad per degree: the papers quote angles in degrees
NMM = 1e-3  # N.m per N.mm: seed 000 quotes ktor and Tpre in N.mm

# how FMI tools should show a unit: display = factor * SI value (FMI 2.0 DisplayUnit, offset 0);
# the papers and the workshop read angles in degrees, speeds in rpm, stiffness per angle per degree
DISPLAY = {
    "rad": ("deg", 180.0 / 3.141592653589793),
    "rad/s": ("rpm", 60.0 / (2.0 * 3.141592653589793)),
    "N.m/rad": ("N.m/deg", 3.141592653589793 / 180.0),
}
