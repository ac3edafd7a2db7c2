"""Quantities with units: ``"100kPa"``, ``"30 rpm"``, ``"0.25deg"``.

Each dimension has a table of accepted unit spellings and their factor to a
base unit; :func:`convert` reads a number or a string and returns the value in
the unit a spec field wants (e.g. kPa for ``pressure_kpa``). A bare number, or
a string without a unit, is taken to be in the field's unit already.
"""

from __future__ import annotations

import math
import re

# Factor of each spelling to the dimension's base unit (the first entry).
DIMENSIONS: dict[str, dict[str, float]] = {
    "pressure": {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "gpa": 1e9, "bar": 1e5},
    "speed": {"rpm": 1.0, "rev/min": 1.0, "rps": 60.0, "rev/s": 60.0, "hz": 60.0},
    "viscosity": {
        "pa s": 1.0, "pa.s": 1.0, "pas": 1.0, "pa*s": 1.0, "pa·s": 1.0,
        "cp": 1e-3, "mpa s": 1e-3, "mpa.s": 1e-3, "mpas": 1e-3, "mpa·s": 1e-3, "p": 0.1,
    },
    "angle": {"deg": 1.0, "°": 1.0, "degree": 1.0, "degrees": 1.0, "rad": 180.0 / math.pi},
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "min": 60.0, "h": 3600.0},
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6},
    "mass": {"kg": 1.0, "g": 1e-3},
    "count": {"": 1.0},
}

# The units to show in messages, per dimension.
SHOWN: dict[str, str] = {
    "pressure": "Pa, kPa, MPa, GPa, bar",
    "speed": "rpm, rps (rev/s, Hz)",
    "viscosity": "cP, mPa s, Pa s, P",
    "angle": "deg, rad",
    "time": "s, ms, us, min, h",
    "length": "m, mm, cm, um",
    "mass": "kg, g",
    "count": "a plain number",
}

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def convert(name: str, value: object, dimension: str, unit: str) -> float:
    """``value`` (a number or a string such as ``"100kPa"``) in ``unit``.

    ``name`` is the parameter, for the message of the ValueError raised when
    the value does not read or its unit is not one of the dimension's.
    """
    table = DIMENSIONS[dimension]
    accepted = f"accepted units: {SHOWN[dimension]}"
    if isinstance(value, bool):
        raise ValueError(f"{name}: expected a number with a unit, got {value!r} ({accepted})")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"{name}: expected a number or a string like '10{unit}', got {value!r}")
    match = _QUANTITY.match(value)
    if not match:
        raise ValueError(f"{name}: cannot read {value!r} as a quantity ({accepted}, e.g. '10{unit}')")
    number, spelled = float(match[1]), match[2].lower()
    if spelled == "":
        return number
    if spelled not in table:
        raise ValueError(f"{name}: unknown unit {match[2]!r} in {value!r} ({accepted})")
    return number * table[spelled] / table[unit.lower()]


def to_int(name: str, value: object) -> int:
    """``value`` as a whole number (``2000``, ``"2000"``, ``2e3``)."""
    try:
        number = float(value) if isinstance(value, str) else value
    except ValueError:
        raise ValueError(f"{name}: expected a whole number, got {value!r}") from None
    if isinstance(number, bool) or not isinstance(number, (int, float)) or number != int(number):
        raise ValueError(f"{name}: expected a whole number, got {value!r}")
    return int(number)
