"""Shared machinery of the lab-log readers: delimiter sniffing, header and unit detection,
and numeric parsing that names the file, line and column of every problem (the strict
decoding of the bytes is :mod:`vppdic.io.textdecode`).

A lab CSV is seen as: free lines (metadata ``key,value[,unit]``, result tables, blank lines),
then one *header row* (column names, units either inline as ``Name (unit)`` / ``Name [unit]``
or on the next row as ``(unit)``), then the data rows until the end of the file. The header
chosen is the LAST text row followed by a numeric row, so a results table exported before the
raw data is skipped. Line numbers in messages are 1-based lines of the file.
"""
from __future__ import annotations

import csv
import logging
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from vppdic.io.textdecode import SUGGESTED_ENCODINGS, LogFormatError, decode_text

__all__ = ["LogFormatError", "SUGGESTED_ENCODINGS", "Table", "check_time", "decode_text", "dropped_lines",
           "locate_table", "parse_column", "sniff_delimiter", "split_unit"]

#: cell texts read as a missing value (the row is then counted and dropped by the readers)
NAN_TEXTS = frozenset({"", "nan", "NaN", "NAN", "-nan", "n/a", "N/A", "NA", "-", "--", "null"})

_UNIT_CELL = re.compile(r"^\s*[\(\[]\s*(?P<unit>[^\)\]]*?)\s*[\)\]]\s*$")
_INLINE_UNIT = re.compile(r"^(?P<name>.*?)\s*[\(\[]\s*(?P<unit>[^\)\]]*?)\s*[\)\]]\s*$")
_COMMA_NUMBER = re.compile(r"[+-]?[\d.]*\d,\d+(?:[eE][+-]?\d+)?")
_SPACES = re.compile(r"[\s\u00a0\u202f']")


log = logging.getLogger(__name__)


def sniff_delimiter(lines: list[str]) -> str:
    """``;`` or tab if most non-blank lines of the last part of the file contain it, else ``,``."""
    tail = [ln for ln in lines if ln.strip()][-50:]
    for delim in (";", "\t"):
        if tail and sum(delim in ln for ln in tail) >= 0.8 * len(tail):
            return delim
    return ","


def split_unit(cell: str) -> tuple[str, str | None]:
    """``"Extension (mm)"`` -> ``("Extension", "mm")``; no bracketed unit -> ``(cell, None)``."""
    m = _INLINE_UNIT.match(cell)
    if m and m.group("name").strip():
        return m.group("name").strip(), m.group("unit")
    return cell.strip(), None


def _numeric_like(cell: str, decimal: str) -> bool:
    s = _SPACES.sub("", cell)
    if decimal == ",":
        s = s.replace(".", "").replace(",", ".")
    else:
        s = s.replace(",", "")
    try:
        float(s)
        return True
    except ValueError:
        return False


def split_rows(path: Path, lines: list[str], delim: str) -> list[list[str]]:
    """CSV cells of every line, one row per line (blank lines give ``[]``).

    A quote that is not closed on its own line (``"1`` cut mid-number, or a stray quote) is
    an error naming the line: a lab export never puts line breaks inside a field, and reading
    on would silently merge lines or keep a truncated number.
    """
    reader = csv.reader(lines, delimiter=delim, skipinitialspace=True, strict=True)
    rows: list[list[str]] = []
    done = 0  # lines consumed so far
    try:
        for row in reader:
            if reader.line_num - done > 1:
                raise LogFormatError(_unclosed(path, done + 1, lines[done]))
            rows.append(row)
            done = reader.line_num
    except csv.Error as exc:
        if "end of data" in str(exc) or "EOF" in str(exc):
            raise LogFormatError(_unclosed(path, done + 1, lines[done] if done < len(lines) else "")) from None
        shown = lines[done][:60] if done < len(lines) else ""
        raise LogFormatError(f"{path}: line {done + 1}: misplaced quote ({exc}) in {shown!r}; "
                             f"expected each field either unquoted or wholly inside one pair of "
                             f"quotes") from None
    return rows


def _unclosed(path: Path, line: int, text: str) -> str:
    return (f"{path}: line {line}: a quote opened in {text.strip()[:60]!r} is never closed; "
            f"expected every quoted field to end on its own line (the file was probably cut "
            f"off mid-number: re-export or re-copy it)")


def _trim_trailing(row: list[str]) -> list[str]:
    end = len(row)
    while end and not row[end - 1]:
        end -= 1
    return row[:end]


def _looks_grouped(cells: list[str], k: int) -> bool:
    return (k + 1 < len(cells) and re.fullmatch(r"[+-]?\d{1,3}", cells[k] or "") is not None
            and re.fullmatch(r"\d{3}([.]\d*)?", cells[k + 1] or "") is not None)


def _check_width(path: Path, line: int, row: list[str], n: int, header_line: int,
                 delim: str) -> list[str]:
    """A data row must have the header's number of fields (empty trailing fields beyond
    the header are tolerated); otherwise an error naming the line."""
    if len(row) > n and not any(row[n:]):
        row = row[:n]
    if len(row) == n:
        return row
    if len(row) > n:
        hint = ""
        if delim == "," and any(_looks_grouped(row, k) for k in range(len(row))):
            hint = (" - an unquoted thousands separator (e.g. 1,060.5) splits one number into "
                    "two fields: export without digit grouping, or with quoted numbers")
        raise LogFormatError(f"{path}: line {line}: {len(row)} fields; expected {n} as in the "
                             f"header (line {header_line}){hint}")
    raise LogFormatError(f"{path}: line {line}: {len(row)} field{'s' if len(row) != 1 else ''}; "
                         f"expected {n} as in the header (line {header_line}) - the row is cut "
                         f"short (truncated copy?) or a delimiter is missing")


@dataclass
class Table:
    """A located data table of a lab file (all cells still text)."""

    path: Path
    encoding: str
    delimiter: str
    decimal: str
    header_line: int  #: 1-based line of the header row
    names: list[str]  #: column names without units
    units: list[str | None]  #: unit per column (None when the header gives none)
    rows: list[list[str]]  #: data rows (text cells)
    row_lines: list[int]  #: 1-based file line of each data row
    pre_rows: list[tuple[int, list[str]]] = field(default_factory=list)  #: rows before header


def locate_table(path: str | Path, *, encoding: str | None = None) -> Table:
    """Decode ``path`` and find its data table (see the module docstring for the rule)."""
    path = Path(path)
    text, used = decode_text(path, encoding)
    lines = text.splitlines()
    if not any(ln.strip() for ln in lines):
        raise LogFormatError(f"{path}: the file is empty; expected a header row and data rows")
    delim = sniff_delimiter(lines)
    rows = split_rows(path, lines, delim)
    cells = [[c.strip() for c in r] for r in rows]
    nonblank = [(i, r) for i, r in enumerate(cells) if any(r)]
    data_cells = [c for _, r in nonblank[-50:] for c in r if c]
    # the decimal separator is read from cells that are numbers, not from free text
    # ("unload, end" in a notes column says nothing about how the numbers are written)
    decimal = ("," if delim != "," and any(_COMMA_NUMBER.fullmatch(_SPACES.sub("", c))
                                          for c in data_cells) else ".")

    def is_text_row(r):
        filled = [c for c in r if c]
        return len(filled) >= 2 and not any(_numeric_like(c, decimal) for c in filled)

    def is_unit_row(r):
        filled = [c for c in r if c]
        return bool(filled) and all(_UNIT_CELL.match(c) for c in filled)

    def is_numeric_row(r):
        filled = [c for c in r if c]
        return bool(filled) and sum(_numeric_like(c, decimal) for c in filled) >= len(filled) / 2

    def find_header(allow_last: bool):
        for k in range(len(nonblank) - 1, -1, -1):
            i, r = nonblank[k]
            if not is_text_row(r) or is_unit_row(r):
                continue
            nxt = nonblank[k + 1][1] if k + 1 < len(nonblank) else None
            if nxt is not None and is_unit_row(nxt):
                nxt = nonblank[k + 2][1] if k + 2 < len(nonblank) else None
            if (nxt is None and allow_last) or (nxt is not None and is_numeric_row(nxt)):
                return k
        return None

    # a header with data under it; a footer line after the data ("End of test,<date>") is
    # no header. Only a file without any data falls back to its last text row (an error below)
    header = find_header(False)
    if header is None:
        header = find_header(True)
    if header is None:
        raise LogFormatError(f"{path}: no header row found; expected a row of column names "
                             f"(e.g. 'Time,Extension,Load') followed by numeric data rows")
    hi, hrow = nonblank[header]
    hrow = _trim_trailing(hrow)
    names, units = zip(*(split_unit(c) for c in hrow)) if hrow else ((), ())
    names, units = list(names), list(units)
    first = header + 1
    if first < len(nonblank) and is_unit_row(nonblank[first][1]):
        urow = nonblank[first][1]
        for j, c in enumerate(urow[:len(names)]):
            m = _UNIT_CELL.match(c)
            if m:
                units[j] = m.group("unit")
        first += 1
    _refuse_second_table(path, nonblank, header, hrow, is_numeric_row)
    body = nonblank[first:]
    footer = []
    while body and not any(_numeric_like(c, decimal) for c in body[-1][1] if c):
        footer.insert(0, body.pop())  # trailing text lines: a footer, not data
    if footer:
        log.warning("%s: %d line(s) of text after the data ignored as a footer (line %d: %r)",
                    path, len(footer), footer[0][0] + 1, delim.join(footer[0][1])[:60])
    n = len(names)
    data = [(i, r if len(r) == n else _check_width(path, i + 1, r, n, hi + 1, delim))
            for i, r in body]
    return Table(path=path, encoding=used, delimiter=delim, decimal=decimal, header_line=hi + 1,
                 names=names, units=units, rows=[r for _, r in data],
                 row_lines=[i + 1 for i, _ in data], pre_rows=[(i + 1, r) for i, r in nonblank[:header]])


def _refuse_second_table(path: Path, nonblank, header: int, hrow: list[str],
                         is_numeric_row) -> None:
    """An earlier row with the chosen header's column names, followed by numbers, is a second
    data table (two specimens, or a run restarted into the same file): which one belongs to
    the test is not for the reader to guess. A results table before the data (other names)
    is skipped as the module docstring says."""
    names = [c.casefold() for c in hrow]
    for k in range(header):
        i, r = nonblank[k]
        if [c.casefold() for c in _trim_trailing(r)] != names:
            continue
        nxt = [row for _, row in nonblank[k + 1:k + 3]]
        if any(is_numeric_row(row) for row in nxt):
            raise LogFormatError(
                f"{path}: line {i + 1} and line {nonblank[header][0] + 1}: two data tables with "
                f"the same header {', '.join(hrow)!r}; expected one table per file (a "
                f"multi-specimen export or a restarted run: keep only this test's table)")


def parse_column(table: Table, j: int) -> np.ndarray:
    """Column ``j`` of the table as float64; empty / NaN-like cells become NaN.

    Raises LogFormatError naming the line, the column and the text when a cell is not a
    number, is infinite (``inf``, ``1e400``), has digit grouping not in threes, or when a
    row is too short to have column ``j``.
    """
    name = table.names[j]
    cells = []
    for line, r in zip(table.row_lines, table.rows):
        if j >= len(r):
            raise LogFormatError(f"{table.path}: line {line}: row has {len(r)} fields but column "
                                 f"{name!r} is field {j + 1}; expected {len(table.names)} fields "
                                 f"as in the header (line {table.header_line})")
        cells.append(r[j])
    group = "." if table.decimal == "," else ","
    raw = pd.Series(cells, dtype=object).astype(str)
    grouped = raw.str.replace(_SPACES, group, regex=True)
    has_group = grouped.str.contains(group, regex=False)
    if has_group.any():
        # the first group of a grouped number never is 0: "0,200" is a decimal comma
        pat = (r"[+-]?[1-9]\d{0,2}(?:\.\d{3})+(?:,\d*)?" if group == "." else
               r"[+-]?[1-9]\d{0,2}(?:,\d{3})+(?:\.\d*)?(?:[eE][+-]?\d+)?")
        digits_only = grouped.str.fullmatch(r"[+-]?[\d.,]+(?:[eE][+-]?\d+)?")
        wrong = has_group & digits_only & ~grouped.str.fullmatch(pat)
        if wrong.any():
            k = int(np.flatnonzero(wrong.to_numpy())[0])
            if re.match(r"[+-]?0[.,]", grouped[k]):  # "0,200": no grouped number starts so
                mark, rule = (("a decimal comma", "decimal points in a comma-separated file, or "
                               "decimal commas with a ';' or tab delimiter") if group == "," else
                              ("a decimal point", "decimal commas throughout, as in the rest of "
                               "the file"))
                raise LogFormatError(
                    f"{table.path}: line {table.row_lines[k]}: column {name!r}: {cells[k]!r} "
                    f"has {mark}, but the numbers of this file are read with decimal "
                    f"separator {table.decimal!r}; expected {rule}")
            raise LogFormatError(f"{table.path}: line {table.row_lines[k]}: column {name!r}: "
                                 f"{cells[k]!r} has digit grouping that is not in threes; "
                                 f"expected a number like "
                                 f"{'1.424,86 or 1424,86' if group == '.' else '1,424.86 or 1424.86'} "
                                 f"(decimal separator {table.decimal!r} in this file)")
    s = raw.str.replace(_SPACES, "", regex=True)
    if table.decimal == ",":
        s = s.str.replace(".", "", regex=False).str.replace(",", ".", regex=False)
    else:
        s = s.str.replace(",", "", regex=False)
    nan_like = pd.Series([c.strip() in NAN_TEXTS for c in cells], dtype=bool)
    values = pd.to_numeric(s.where(~nan_like, "nan"), errors="coerce").to_numpy(dtype=float, copy=True)
    bad = np.flatnonzero(np.isnan(values) & ~nan_like.to_numpy())
    if bad.size:
        k = int(bad[0])
        example = "1424.86 or \"1,424.86\"" if table.decimal == "." else "1424,86"
        raise LogFormatError(f"{table.path}: line {table.row_lines[k]}: column {name!r}: cannot "
                             f"read {cells[k]!r} as a number; expected a number like {example}"
                             + (f" ({bad.size} such cells)" if bad.size > 1 else ""))
    inf = np.flatnonzero(np.isinf(values))
    if inf.size:
        k = int(inf[0])
        raise LogFormatError(f"{table.path}: line {table.row_lines[k]}: column {name!r}: "
                             f"{cells[k]!r} is not a finite number; expected a finite value "
                             f"(an overflow or 'inf' marks a broken export)")
    return values


def dropped_lines(table: Table, bad: np.ndarray) -> list[int]:
    """File lines of the data rows flagged ``bad`` (an empty/NaN value in a used column), each
    reader's rows to drop; a warning names them (the first ten)."""
    lines = np.asarray(table.row_lines)[np.asarray(bad, dtype=bool)].tolist()
    if lines:
        log.warning("%s: dropped %d row(s) with an empty/NaN value (lines %s)", table.path,
                    len(lines), ", ".join(map(str, lines[:10])) + (" ..." if len(lines) > 10 else ""))
    return lines


def check_time(path: Path, time: np.ndarray, lines: list[int], name: str = "time") -> None:
    """Require strictly increasing time; name the first offending line."""
    if time.size == 0:
        return
    d = np.diff(time)
    bad = np.flatnonzero(d <= 0)
    if bad.size:
        k = int(bad[0])
        if d[k] == 0:
            raise LogFormatError(f"{path}: line {lines[k + 1]}: {name} {time[k + 1]:g} s repeats "
                                 f"line {lines[k]}; expected strictly increasing time "
                                 f"(duplicated rows must be removed at the source)")
        raise LogFormatError(f"{path}: line {lines[k + 1]}: {name} goes backwards from "
                             f"{time[k]:g} s (line {lines[k]}) to {time[k + 1]:g} s; expected "
                             f"strictly increasing time")
