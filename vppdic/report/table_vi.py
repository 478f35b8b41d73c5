"""Table VI: average and maximum Eq. 30 error per model and vacuum level, across repeats."""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from vppdic.report.errors import ErrorCurve


@dataclass(frozen=True)
class TableVI:
    """Arrays on (model, vacuum_kPa); statistics over the repeat tests at each level."""

    models: tuple[str, ...]
    vacuum_kPa: np.ndarray
    average_error_pct: np.ndarray  #: mean over tests of each test's mean |E_r|
    maximum_error_pct: np.ndarray  #: mean over tests of each test's max |E_r|
    average_error_std_pct: np.ndarray  #: spread (sample std, 0 for a single test)
    maximum_error_std_pct: np.ndarray
    worst_maximum_error_pct: np.ndarray  #: largest max |E_r| of any test at that level
    rms_over_peak_pct: np.ndarray
    n_tests: np.ndarray


def _std(values: list[float]) -> float:
    return float(np.std(values, ddof=1)) if len(values) > 1 else 0.0


def build_table_vi(curves: dict[tuple[str, str], ErrorCurve], vacuum_of_test: dict[str, float]) -> TableVI:
    """Aggregate per-test error curves keyed by (model, test_id) into Table VI.

    Vacuum levels are the tests' nominal vacuum rounded to 0.1 kPa.
    """
    models = tuple(sorted({m for m, _ in curves}))
    levels = sorted({round(float(vacuum_of_test[t]), 1) for _, t in curves})
    shape = (len(models), len(levels))
    out = {k: np.full(shape, np.nan) for k in
           ("avg", "mx", "avg_sd", "mx_sd", "worst", "rms")}
    n = np.zeros(shape, dtype=np.int64)
    groups: dict[tuple[int, int], list[ErrorCurve]] = defaultdict(list)
    for (model, test), curve in curves.items():
        groups[models.index(model), levels.index(round(float(vacuum_of_test[test]), 1))].append(curve)
    for (i, j), cs in groups.items():
        avg = [c.average_abs_pct for c in cs]
        mx = [c.maximum_abs_pct for c in cs]
        out["avg"][i, j], out["mx"][i, j] = np.mean(avg), np.mean(mx)
        out["avg_sd"][i, j], out["mx_sd"][i, j] = _std(avg), _std(mx)
        out["worst"][i, j] = np.max(mx)
        out["rms"][i, j] = np.mean([c.rms_over_peak_pct for c in cs])
        n[i, j] = len(cs)
    return TableVI(models, np.array(levels), out["avg"], out["mx"], out["avg_sd"], out["mx_sd"],
                   out["worst"], out["rms"], n)


def table_vi_rows(table: TableVI) -> list[dict[str, object]]:
    """Long-form rows (model, vacuum, average, maximum, ...) for CSV and Markdown."""
    rows = []
    for i, model in enumerate(table.models):
        for j, vac in enumerate(table.vacuum_kPa):
            if table.n_tests[i, j] == 0:
                continue
            rows.append({
                "model": model, "vacuum_kPa": float(vac),
                "average_error_pct": float(table.average_error_pct[i, j]),
                "maximum_error_pct": float(table.maximum_error_pct[i, j]),
                "average_error_std_pct": float(table.average_error_std_pct[i, j]),
                "worst_maximum_error_pct": float(table.worst_maximum_error_pct[i, j]),
                "rms_over_peak_pct": float(table.rms_over_peak_pct[i, j]),
                "n_tests": int(table.n_tests[i, j]),
            })
    return rows


def markdown_table(rows: list[dict[str, object]], columns: list[tuple[str, str, str]]) -> str:
    """A GitHub-style Markdown table; ``columns`` are (key, header, format)."""
    head = "| " + " | ".join(h for _, h, _ in columns) + " |"
    rule = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(format(r[k], f) for k, _, f in columns) + " |" for r in rows]
    return "\n".join([head, rule, *body]) + "\n"
