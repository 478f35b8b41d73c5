"""The unit vocabulary of vppdic and the few conversions that cross its edges.

Internally everything is N, mm, s and MPa (= N/mm^2); strain is dimensionless ("1").
Pressure is kPa at the user-facing edge (manifests, tables) and MPa inside the models:
convert once, with :func:`kpa_to_mpa`. Image quantities are in pixels ("px").

Every stored variable carries a ``units`` attribute spelled with the constants below.
"""
from __future__ import annotations

from typing import Final

# Canonical unit strings (used verbatim in netCDF/HDF5 ``units`` attributes).
NEWTON: Final = "N"
MILLIMETRE: Final = "mm"
SECOND: Final = "s"
MPA: Final = "MPa"
KPA: Final = "kPa"
PIXEL: Final = "px"
DIMENSIONLESS: Final = "1"
PERCENT: Final = "%"
HERTZ: Final = "Hz"
VOLT: Final = "V"
PER_MM: Final = "1/mm"
N_MM: Final = "N mm"
N_MM2: Final = "N mm^2"
MM_PER_PX: Final = "mm/px"
MM4: Final = "mm^4"

KPA_PER_MPA: Final = 1000.0

# Conversions into the internal unit of each quantity kind, keyed by accepted spellings
# (lower-case, stripped). Readers of lab files use these tables; nothing else guesses units.
TIME_TO_S: Final = {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0,
                    "ms": 1e-3, "min": 60.0, "mins": 60.0, "minute": 60.0, "minutes": 60.0,
                    "h": 3600.0, "hr": 3600.0, "hour": 3600.0, "hours": 3600.0}
LENGTH_TO_MM: Final = {"mm": 1.0, "millimetre": 1.0, "millimeter": 1.0, "millimetres": 1.0,
                       "millimeters": 1.0, "cm": 10.0, "m": 1000.0, "um": 1e-3, "µm": 1e-3,
                       "in": 25.4, "inch": 25.4, "inches": 25.4, '"': 25.4}
FORCE_TO_N: Final = {"n": 1.0, "newton": 1.0, "newtons": 1.0, "kn": 1000.0, "mn": 1e-3,
                     "lbf": 4.4482216152605, "lb": 4.4482216152605, "kgf": 9.80665}
PRESSURE_TO_KPA: Final = {"kpa": 1.0, "pa": 1e-3, "mpa": 1000.0, "bar": 100.0, "mbar": 0.1,
                          "psi": 6.894757293168, "atm": 101.325, "torr": 0.1333223684,
                          "mmhg": 0.1333223684}

#: Standard atmosphere: the largest vacuum (gauge, below ambient) a test can have.
ATMOSPHERE_KPA: Final = 101.325


def kpa_to_mpa(pressure_kpa: float) -> float:
    """Convert a pressure from kPa (user edge) to MPa (model internals)."""
    return pressure_kpa / KPA_PER_MPA


def mpa_to_kpa(pressure_mpa: float) -> float:
    """Convert a pressure from MPa (model internals) to kPa (user edge)."""
    return pressure_mpa * KPA_PER_MPA


def conversion_factor(unit: str, table: dict[str, float], *, quantity: str) -> float:
    """Factor that converts a value in ``unit`` into the internal unit of ``quantity``.

    ``unit`` is matched case-insensitively after stripping spaces and surrounding brackets.
    Raises ``ValueError`` naming the unit, the quantity and the accepted spellings.
    """
    key = unit.strip().strip("()[]{}").strip().lower()
    if key in table:
        return table[key]
    accepted = ", ".join(sorted(table))
    raise ValueError(f"unknown {quantity} unit {unit!r}; expected one of: {accepted}")


def second_moment_rectangle_mm4(width_mm: float, height_mm: float) -> float:
    """I = w h^3 / 12 of a rectangular section [mm^4] (paper Sec. III, Eq. 22 context)."""
    return width_mm * height_mm**3 / 12.0


def section_modulus_rectangle_mm3(width_mm: float, height_mm: float) -> float:
    """Z = w h^2 / 6 of a rectangular section [mm^3] (paper Eq. 17)."""
    return width_mm * height_mm**2 / 6.0
