"""Reader of load-frame exports (Instron-Bluehill-like CSV) -> time_s, displacement_mm, load_N.

Columns are mapped by the *unit* of each column, never by English names or column order:
a time unit (s, min, ms, h) is the time, a length unit (mm, in, cm, m, um) the crosshead
displacement, a force unit (N, kN, lbf, kgf) the load (unit tables in :mod:`vppdic.units`).
When a role is ambiguous (two length columns, say) name the column with ``columns``.

Rows with an empty or NaN value in any of the three mapped columns are dropped; their count
and file lines are reported in ``attrs["dropped_rows"]`` / ``attrs["dropped_lines"]`` and a
warning is logged. Every other problem raises :class:`~vppdic.io.tabular.LogFormatError`
(a ValueError) naming the file, the line and the column.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from vppdic.io.tabular import (LogFormatError, Table, check_time, dropped_lines, locate_table,
                               parse_column)
from vppdic.units import FORCE_TO_N, LENGTH_TO_MM, TIME_TO_S


ROLES: dict[str, tuple[str, dict[str, float], str]] = {
    # role: (output column, unit table, quantity name)
    "time": ("time_s", TIME_TO_S, "time"),
    "displacement": ("displacement_mm", LENGTH_TO_MM, "length"),
    "load": ("load_N", FORCE_TO_N, "force"),
}


def _unit_key(unit: str | None) -> str | None:
    return None if unit is None else unit.strip().strip("()[]{}").strip().lower()


def _role_of(unit: str | None) -> str | None:
    key = _unit_key(unit)
    hits = [role for role, (_, table, _) in ROLES.items() if key in table]
    return hits[0] if len(hits) == 1 else None


def _column_index(table: Table, wanted: str, role: str) -> int:
    for j, (name, unit) in enumerate(zip(table.names, table.units)):
        full = f"{name} ({unit})" if unit is not None else name
        if wanted.strip().lower() in (name.lower(), full.lower()):
            return j
    raise LogFormatError(f"{table.path}: line {table.header_line}: columns.{role} = {wanted!r} "
                         f"is not a column; the header has: {', '.join(map(repr, table.names))}")


def map_columns(table: Table, columns: Mapping[str, str] | None = None) -> dict[str, int]:
    """Column index per role (time, displacement, load); ``columns`` overrides by header name."""
    columns = dict(columns or {})
    unknown = sorted(set(columns) - set(ROLES))
    if unknown:
        raise ValueError(f"columns: unknown role(s) {unknown}; expected keys among "
                         f"{sorted(ROLES)} mapping to header names")
    found: dict[str, int] = {r: _column_index(table, n, r) for r, n in columns.items()}
    for role in ROLES:
        if role in found:
            continue
        cands = [j for j, u in enumerate(table.units)
                 if _role_of(u) == role and j not in found.values()]
        if len(cands) > 1:
            names = ", ".join(repr(table.names[j]) for j in cands)
            raise LogFormatError(f"{table.path}: line {table.header_line}: {len(cands)} columns "
                                 f"have a {ROLES[role][2]} unit ({names}); name the {role} column "
                                 f"with columns={{'{role}': ...}} (manifest load_log.columns.{role})")
        if cands:
            found[role] = cands[0]
    missing = [r for r in ROLES if r not in found]
    if missing:
        unknown_units = [(table.names[j], u) for j, u in enumerate(table.units)
                         if u is not None and _role_of(u) is None and j not in found.values()]
        need = "; ".join(f"{r}: {', '.join(sorted(ROLES[r][1]))}" for r in missing)
        if unknown_units:
            listed = ", ".join(f"{u!r} in column {n!r}" for n, u in unknown_units)
            raise LogFormatError(f"{table.path}: line {table.header_line}: unknown unit {listed}; "
                                 f"no column found for {', '.join(missing)}; expected units - {need}")
        nounit = [n for n, u in zip(table.names, table.units) if u is None]
        hint = (f" (columns without a unit: {', '.join(map(repr, nounit))}; give units as "
                f"'Name (unit)' or a units row like '(s),(mm),(N)')") if nounit else ""
        raise LogFormatError(f"{table.path}: line {table.header_line}: no column with a "
                             f"{' / '.join(ROLES[r][2] for r in missing)} unit for "
                             f"{', '.join(missing)}; expected units - {need}{hint}")
    for role, j in found.items():
        if table.units[j] is None:
            raise LogFormatError(f"{table.path}: line {table.header_line}: column "
                                 f"{table.names[j]!r} ({role}) has no unit; expected "
                                 f"'{table.names[j]} (unit)' or a units row")
    return found


def _metadata(table: Table) -> tuple[dict[str, str], list[dict[str, str]]]:
    """Metadata ``key,value[,unit]`` lines and any results-table rows before the header."""
    meta: dict[str, str] = {}
    for _, row in table.pre_rows:
        filled = [c for c in row if c]
        if len(filled) in (2, 3) and row[0]:
            meta[row[0]] = " ".join(filled[1:])
        elif len(filled) == 1:
            meta.setdefault(filled[0], "")
    results = [{"line": str(line), "cells": ",".join(row)} for line, row in table.pre_rows
               if len([c for c in row if c]) > 3]
    return meta, results


def read_load_log(path: str | Path, *, encoding: str | None = None,
                  columns: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Read a load-frame export into a DataFrame with ``time_s``, ``displacement_mm``, ``load_N``.

    ``encoding``: None = UTF-8 only (else a clear error names the code page to pass);
    ``columns``: optional ``{"time"|"displacement"|"load": header name}`` overrides.
    ``.attrs`` holds ``metadata`` (key -> "value unit"), ``results_rows``, ``source``,
    ``encoding``, ``delimiter``, ``decimal``, ``header_line``, ``source_columns`` and
    ``source_units`` per role, ``dropped_rows`` and ``dropped_lines``.
    """
    table = locate_table(path, encoding=encoding)
    idx = map_columns(table, columns)
    if not table.rows:
        raise LogFormatError(f"{table.path}: no data rows after the header (line "
                             f"{table.header_line}); expected rows of numbers - the log is empty")
    out: dict[str, np.ndarray] = {}
    for role, (col, unit_table, quantity) in ROLES.items():
        j = idx[role]
        try:
            factor = unit_table[_unit_key(table.units[j])]
        except KeyError:
            raise LogFormatError(f"{table.path}: line {table.header_line}: column "
                                 f"{table.names[j]!r} ({role}): unknown {quantity} unit "
                                 f"{table.units[j]!r}; expected one of "
                                 f"{', '.join(sorted(unit_table))}") from None
        out[col] = parse_column(table, j) * factor
    lines = np.asarray(table.row_lines)
    bad = np.isnan(out["time_s"]) | np.isnan(out["displacement_mm"]) | np.isnan(out["load_N"])
    dropped = dropped_lines(table, bad)
    keep = ~bad
    if not keep.any():
        raise LogFormatError(f"{table.path}: all {bad.size} data rows (from line "
                             f"{table.row_lines[0]}) have empty/NaN values; the log is empty")
    df = pd.DataFrame({k: v[keep] for k, v in out.items()})
    check_time(table.path, df["time_s"].to_numpy(), lines[keep].tolist())
    meta, results = _metadata(table)
    df.attrs.update({
        "source": str(table.path), "encoding": table.encoding, "delimiter": table.delimiter,
        "decimal": table.decimal, "header_line": table.header_line, "metadata": meta,
        "results_rows": results,
        "source_columns": {r: table.names[j] for r, j in idx.items()},
        "source_units": {r: table.units[j] for r, j in idx.items()},
        "dropped_rows": len(dropped), "dropped_lines": dropped,
    })
    return df
