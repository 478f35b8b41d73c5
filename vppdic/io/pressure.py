"""Reader of the vacuum log -> time_s, pressure_kPa (gauge vacuum, below ambient).

The log is ``Time (s),Vacuum (kPa)`` (any pressure unit of :data:`vppdic.units.PRESSURE_TO_KPA`)
or, for a raw sensor, ``Time (s),Signal (V)`` converted with the manifest's linear calibration
``pressure_kPa = slope_kPa_per_V * volts + offset_kPa``. Columns are found by unit, as in the
load-log reader. Rows with an empty/NaN value are dropped and counted in ``attrs``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from vppdic.io.tabular import (LogFormatError, check_time, dropped_lines, locate_table,
                               parse_column)
from vppdic.units import ATMOSPHERE_KPA, PRESSURE_TO_KPA, TIME_TO_S


VOLTAGE_TO_V = {"v": 1.0, "volt": 1.0, "volts": 1.0, "mv": 1e-3}
#: readings this far below zero are accepted as sensor noise around "no vacuum" [kPa]
NOISE_KPA = 2.0


def _unit_key(u):
    return None if u is None else u.strip().strip("()[]").strip().lower()


def _find(table, units: dict[str, float], what: str, expected: str) -> int:
    hits = [j for j, u in enumerate(table.units) if _unit_key(u) in units]
    if len(hits) == 1:
        return hits[0]
    if not hits:
        listed = ", ".join(f"{n!r} ({u})" for n, u in zip(table.names, table.units))
        raise LogFormatError(f"{table.path}: line {table.header_line}: no {what} column; found "
                             f"{listed}; expected a column with a unit among {expected}")
    raise LogFormatError(f"{table.path}: line {table.header_line}: {len(hits)} {what} columns "
                         f"({', '.join(repr(table.names[j]) for j in hits)}); expected one")


def read_pressure_log(path: str | Path, *, quantity: str = "kPa", slope_kPa_per_V: float | None = None,
                      offset_kPa: float = 0.0, encoding: str | None = None) -> pd.DataFrame:
    """Read a vacuum log into ``time_s`` [s] and ``pressure_kPa`` [kPa, gauge vacuum].

    ``quantity`` is ``"kPa"`` (a pressure column) or ``"volts"`` (a voltage column plus the
    calibration ``slope_kPa_per_V``, ``offset_kPa``). Values outside -2..101.325 kPa raise.
    """
    if quantity not in ("kPa", "volts"):
        raise ValueError(f"quantity={quantity!r}: expected 'kPa' or 'volts'")
    if quantity == "volts" and slope_kPa_per_V is None:
        raise ValueError("quantity='volts' needs slope_kPa_per_V (manifest "
                         "pressure_log.calibration.slope_kPa_per_V)")
    table = locate_table(path, encoding=encoding)
    jt = _find(table, TIME_TO_S, "time", "s, min, ms, h")
    if quantity == "kPa":
        jp = _find(table, PRESSURE_TO_KPA, "pressure", ", ".join(sorted(PRESSURE_TO_KPA)))
    else:
        jp = _find(table, VOLTAGE_TO_V, "voltage", "V, mV")
    if not table.rows:
        raise LogFormatError(f"{table.path}: no data rows after the header (line "
                             f"{table.header_line}); the pressure log is empty")
    t = parse_column(table, jt) * TIME_TO_S[_unit_key(table.units[jt])]
    raw = parse_column(table, jp)
    if quantity == "kPa":
        p = raw * PRESSURE_TO_KPA[_unit_key(table.units[jp])]
    else:
        p = slope_kPa_per_V * raw * VOLTAGE_TO_V[_unit_key(table.units[jp])] + offset_kPa
    lines = np.asarray(table.row_lines)
    bad = np.isnan(t) | np.isnan(p)
    if bad.all():
        raise LogFormatError(f"{table.path}: all {bad.size} data rows have empty/NaN values; "
                             f"the pressure log is empty")
    dropped = dropped_lines(table, bad)
    t, p, kept = t[~bad], p[~bad], lines[~bad]
    check_time(table.path, t, kept.tolist())
    out = np.flatnonzero((p < -NOISE_KPA) | (p > ATMOSPHERE_KPA))
    if out.size:
        k = int(out[0])
        raise LogFormatError(f"{table.path}: line {kept[k]}: column {table.names[jp]!r}: vacuum "
                             f"{p[k]:g} kPa; expected a gauge vacuum between 0 and "
                             f"{ATMOSPHERE_KPA} kPa (check the unit or the calibration)")
    df = pd.DataFrame({"time_s": t, "pressure_kPa": p})
    df.attrs.update({"source": str(table.path), "quantity": quantity,
                     "source_columns": {"time": table.names[jt], "pressure": table.names[jp]},
                     "source_units": {"time": table.units[jt], "pressure": table.units[jp]},
                     "dropped_rows": len(dropped), "dropped_lines": dropped})
    return df
