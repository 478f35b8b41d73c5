"""Reader of the optional video-gauge (virtual extensometer) export named in the manifest.

The manifest gives the time column and one strain column per gauge line by header name
(``video_gauge.time_column``, in s unless its header gives a time unit, ``video_gauge.lines[*].column``, unit ``strain_unit``:
"1", "%" or "ustrain"). A strain column whose header gives a unit (``Top strain (%)``) must
agree with ``strain_unit``: the two disagreeing means one of them is wrong, and the reader
will not pick one. Returns strains as dimensionless numbers; rows with an empty/NaN value in
any used column are dropped with a warning naming their lines and counted in
``attrs["dropped_rows"]`` (lines in ``attrs["dropped_lines"]``).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

from vppdic.io.tabular import (LogFormatError, check_time, dropped_lines, locate_table,
                               parse_column)
from vppdic.units import TIME_TO_S

STRAIN_FACTOR = {"1": 1.0, "%": 1e-2, "ustrain": 1e-6}
#: header spellings of each ``strain_unit`` (compared lower-case, spaces removed)
STRAIN_UNIT_SPELLINGS = {
    "1": {"1", "-", "mm/mm", "m/m"},
    "%": {"%", "percent"},
    "ustrain": {"ustrain", "\u00b5strain", "\u03bcstrain", "microstrain", "\u00b5\u03b5",
                "\u03bc\u03b5", "ue", "um/m", "\u00b5m/m", "\u03bcm/m"},
}


def _check_strain_unit(table, j: int, declared: str, field: str) -> None:
    """The header's unit of strain column ``j``, if it gives one, must be ``declared``."""
    unit = table.units[j]
    if unit is None:
        return
    key = "".join(unit.split()).lower()
    found = next((k for k, names in STRAIN_UNIT_SPELLINGS.items() if key in names), None)
    if found is None:
        raise LogFormatError(f"{table.path}: line {table.header_line}: column "
                             f"{table.names[j]!r}: unknown strain unit {unit!r}; expected one of "
                             f"'1', '%', 'ustrain' (or no unit in the header)")
    if found != declared:
        raise LogFormatError(f"{table.path}: line {table.header_line}: column "
                             f"{table.names[j]!r}: the header gives the unit {unit!r} but the "
                             f"manifest's video_gauge.strain_unit is {declared!r} ({field}); "
                             f"expected them to agree (set strain_unit: {found!r} if the header "
                             f"is right)")


def _index(table, wanted: str, field: str) -> int:
    for j, (name, unit) in enumerate(zip(table.names, table.units)):
        full = f"{name} ({unit})" if unit is not None else name
        if wanted.strip().lower() in (name.lower(), full.lower()):
            return j
    raise LogFormatError(f"{table.path}: line {table.header_line}: no column {wanted!r} "
                         f"(manifest {field}); the header has: "
                         f"{', '.join(repr(n) for n in table.names)}")


def read_video_gauge(path: str | Path, spec: Mapping[str, Any]) -> pd.DataFrame:
    """Columns ``time_s`` and one strain column per line name (dimensionless)."""
    table = locate_table(path, encoding=spec.get("encoding"))
    declared = spec.get("strain_unit", "1")
    factor = STRAIN_FACTOR[declared]
    jt = _index(table, spec["time_column"], "video_gauge.time_column")
    unit = table.units[jt]
    key = "s" if unit is None else unit.strip().lower()
    if key not in TIME_TO_S:
        raise LogFormatError(f"{table.path}: line {table.header_line}: column {table.names[jt]!r}: "
                             f"unknown time unit {unit!r}; expected one of {', '.join(sorted(TIME_TO_S))}")
    cols = {"time_s": parse_column(table, jt) * TIME_TO_S[key]}
    for i, line in enumerate(spec["lines"]):
        j = _index(table, line["column"], f"video_gauge.lines.{i}.column")
        _check_strain_unit(table, j, declared, f"video_gauge.lines.{i}.column")
        cols[line["name"]] = parse_column(table, j) * factor
    if not table.rows:
        raise LogFormatError(f"{table.path}: no data rows after the header (line "
                             f"{table.header_line}); the video-gauge log is empty")
    bad = np.zeros(len(table.rows), dtype=bool)
    for v in cols.values():
        bad |= np.isnan(v)
    if bad.all():
        raise LogFormatError(f"{table.path}: every data row has an empty/NaN value; the "
                             f"video-gauge log is empty")
    lines = np.asarray(table.row_lines)
    dropped = dropped_lines(table, bad)
    df = pd.DataFrame({k: v[~bad] for k, v in cols.items()})
    check_time(table.path, df["time_s"].to_numpy(), lines[~bad].tolist())
    df.attrs.update({"source": str(table.path), "dropped_rows": len(dropped),
                     "dropped_lines": dropped})
    return df
