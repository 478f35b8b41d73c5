"""Reader of the optional video-gauge (virtual extensometer) export named in the manifest.

The manifest gives the time column and one strain column per gauge line by header name
(``video_gauge.time_column``, in s unless its header gives a time unit, ``video_gauge.lines[*].column``, unit ``strain_unit``:
"1", "%" or "ustrain"). Returns strains as dimensionless numbers; rows with an empty/NaN
value in any used column are dropped and counted in ``attrs["dropped_rows"]``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

from vppdic.io.tabular import LogFormatError, check_time, locate_table, parse_column
from vppdic.units import TIME_TO_S

STRAIN_FACTOR = {"1": 1.0, "%": 1e-2, "ustrain": 1e-6}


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
    factor = STRAIN_FACTOR[spec.get("strain_unit", "1")]
    jt = _index(table, spec["time_column"], "video_gauge.time_column")
    unit = table.units[jt]
    key = "s" if unit is None else unit.strip().lower()
    if key not in TIME_TO_S:
        raise LogFormatError(f"{table.path}: line {table.header_line}: column {table.names[jt]!r}: "
                             f"unknown time unit {unit!r}; expected one of {', '.join(sorted(TIME_TO_S))}")
    cols = {"time_s": parse_column(table, jt) * TIME_TO_S[key]}
    for i, line in enumerate(spec["lines"]):
        j = _index(table, line["column"], f"video_gauge.lines.{i}.column")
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
    df = pd.DataFrame({k: v[~bad] for k, v in cols.items()})
    check_time(table.path, df["time_s"].to_numpy(), np.asarray(table.row_lines)[~bad].tolist())
    df.attrs.update({"source": str(table.path), "dropped_rows": int(bad.sum())})
    return df
