"""Stiffness stage: EI_i, EI_p of one test from its load log and its DIC moment-curvature.

``results/ingest/<test>.nc`` + ``results/profiles/<test>.nc`` -> ``results/stiffness/<test>.nc``
(docs/design.md §1, §4.5; Table II). Scalar variables, for each source ``ld`` (load-displacement log,
:func:`vppdic.mechanics.fit_flexural_stiffness`) and ``mk`` (DIC moment-curvature,
:func:`vppdic.mechanics.fit_moment_curvature`):
``EI_i_<src>_Nmm2``, ``EI_p_<src>_Nmm2`` (tangent reading), ``EI_p_secant_<src>_Nmm2``
(secant at the end of loading), their ``_se_`` standard errors,
``status_i_<src>``, ``status_p_<src>`` (uint8 Status flags), windows on dim ``bound`` (2):
``window_i_ld_mm``, ``window_p_ld_mm``, ``window_i_mk_per_mm``, ``window_p_mk_per_mm``, and
``origin_ld_mm`` (toe-corrected zero). The curves behind them are kept for Figs. 3-4: dim
``sample`` ``displacement_mm``, ``load_N`` (sign-corrected whole log), dim ``frame``
``moment_Nmm``, ``curvature_per_mm``. Root attrs: test_id, vacuum_kPa, spans, measured_at.

:func:`table_ii` builds the campaign Table II from many such files.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Iterable

import numpy as np
import pandas as pd
import xarray as xr

from vppdic import units
from vppdic.config import StiffnessConfig
from vppdic.io import write_dataset
from vppdic.io.stage_files import check_output_path, load_stage_file, open_stage_file
from vppdic.mechanics import fit_flexural_stiffness, fit_moment_curvature
from vppdic.mechanics.loadlog import detect_signs
from vppdic.mechanics.stiffness import StiffnessResult
from vppdic.status import Status, flag_attrs

log = logging.getLogger(__name__)

_SOURCES = {"ld": "load-displacement log", "mk": "DIC moment-curvature"}
#: Table II columns: EI_<reading> -> the status flag that governs it (i or p)
TABLE_II_READINGS = {"i": "i", "p": "p", "p_secant": "p"}


def _scalar(value, units, long_name, **attrs):
    return xr.DataArray(np.float64(value), attrs=dict(units=units, long_name=long_name, **attrs))


def _status(value, long_name):
    a = flag_attrs()
    a["long_name"] = long_name
    return xr.DataArray(np.uint8(int(value)), attrs=a)


def result_variables(res: StiffnessResult, src: str) -> dict[str, xr.DataArray]:
    """Variables of one source (``ld`` or ``mk``) for the stiffness file."""
    what = _SOURCES[src]
    wunit, wname = ("mm", "mm") if src == "ld" else ("1/mm", "per_mm")
    out = {
        f"EI_i_{src}_Nmm2": _scalar(res.EI_i_Nmm2, units.N_MM2, f"initial flexural stiffness EI_i ({what})",
                                    method=res.method_i),
        f"EI_p_{src}_Nmm2": _scalar(res.EI_p_Nmm2, units.N_MM2, f"plastic flexural stiffness EI_p read as the tangent ({what})",
                                    definition="least-squares slope over the last plastic_fraction "
                                               "of the toe-corrected loading branch"),
        f"EI_p_secant_{src}_Nmm2": _scalar(res.EI_p_secant_Nmm2, units.N_MM2,
                                           f"plastic flexural stiffness EI_p read as the secant ({what})",
                                           definition="load (moment) at the end of loading over the "
                                                      "toe-corrected displacement (curvature) there",
                                           read_at=float(res.secant_end_mm)),
        f"EI_i_se_{src}_Nmm2": _scalar(res.EI_i_se_Nmm2, units.N_MM2, f"standard error of EI_i ({what})"),
        f"EI_p_se_{src}_Nmm2": _scalar(res.EI_p_se_Nmm2, units.N_MM2, f"standard error of EI_p ({what})"),
        f"EI_p_secant_se_{src}_Nmm2": _scalar(res.EI_p_secant_se_Nmm2, units.N_MM2,
                                              f"standard error of the secant EI_p ({what})"),
        f"status_i_{src}": _status(res.status_i, f"status of EI_i ({what})"),
        f"status_p_{src}": _status(res.status_p, f"status of EI_p ({what})"),
    }
    for reg, win in (("i", res.window_i_mm), ("p", res.window_p_mm)):
        out[f"window_{reg}_{src}_{wname}"] = xr.DataArray(
            np.asarray(win, float), dims=("bound",),
            attrs=dict(units=wunit, long_name=f"EI_{reg} fit window ({what})"))
    if src == "ld":
        out["origin_ld_mm"] = _scalar(res.origin_mm, "mm", "toe-corrected zero of displacement")
    return out


def _nan_result(status: Status, reason: str) -> StiffnessResult:
    nan = float("nan")
    return StiffnessResult(nan, nan, nan, nan, (nan, nan), (nan, nan), nan, status, status,
                           "curvature", "none", {"reason": reason})


def run_stiffness(ingest_nc, profiles_nc, out_nc, *, config: StiffnessConfig) -> Path:
    """Fit EI_i / EI_p of one test from both sources and write ``out_nc``."""
    check_output_path(out_nc, [ingest_nc, profiles_nc], kind="stiffness")
    ing = load_stage_file(ingest_nc, "ingest")
    need = [k for k in ("test_id", "vacuum_kPa", "support_span_mm", "load_span_mm") if k not in ing.attrs]
    if need or "displacement_mm" not in ing or "load_N" not in ing:
        raise ValueError(f"{ingest_nc}: not an ingest file (missing {need or 'load log'}); re-run ingest")
    L, ls = float(ing.attrs["support_span_mm"]), float(ing.attrs["load_span_mm"])
    d = np.asarray(ing["displacement_mm"].values, float)
    p = np.asarray(ing["load_N"].values, float)
    ld = fit_flexural_stiffness(d, p, support_span_mm=L, load_span_mm=ls,
                                measured_at=str(config.measured_at), window_mm=config.window_mm,
                                plastic_fraction=config.plastic_fraction,
                                max_plastic_ratio=config.max_plastic_ratio)
    ok = np.isfinite(d) & np.isfinite(p)
    sd, sp = detect_signs(d[ok], p[ok]) if ok.sum() else (1.0, 1.0)
    inputs = [ingest_nc]
    if profiles_nc is not None and Path(profiles_nc).is_file():
        prof = load_stage_file(profiles_nc, "profiles")
        m = np.asarray(prof["moment_Nmm"].values, float)
        k = np.asarray(prof["curvature_per_mm"].values, float)
        fd = prof["frame_displacement_mm"].values if "frame_displacement_mm" in prof else None
        mk = fit_moment_curvature(m, k, displacement_mm=fd,
                                  window_fraction=config.mk_window_fraction,
                                  plastic_fraction=config.plastic_fraction,
                                  max_plastic_ratio=config.max_plastic_ratio,
                                  min_frames=config.mk_min_frames)
        inputs.append(profiles_nc)
    else:
        what = f"profiles file {profiles_nc} not found" if profiles_nc else "no profiles file given"
        log.warning("%s: moment-curvature EI is NaN + TOO_FEW_POINTS", what)
        m = k = np.zeros(0)
        mk = _nan_result(Status.TOO_FEW_POINTS, "no profiles file")
    variables = {**result_variables(ld, "ld"), **result_variables(mk, "mk")}
    variables["displacement_mm"] = xr.DataArray(d * sd, dims=("sample",), attrs=dict(
        units="mm", long_name="logged displacement (sign-corrected)"))
    variables["load_N"] = xr.DataArray(p * sp, dims=("sample",), attrs=dict(
        units="N", long_name="logged load (sign-corrected)"))
    variables["moment_Nmm"] = xr.DataArray(m, dims=("frame",), attrs=dict(
        units="N mm", long_name="constant-region moment per DIC frame"))
    variables["curvature_per_mm"] = xr.DataArray(k, dims=("frame",), attrs=dict(
        units="1/mm", long_name="DIC curvature per frame"))
    diag_ld = {f"ld_{key}": (int(v) if isinstance(v, (bool, np.bool_)) else v)
               for key, v in ld.diagnostics.items() if isinstance(v, (int, float, bool, np.bool_, str))}
    out = xr.Dataset(variables, attrs=dict(
        test_id=str(ing.attrs["test_id"]), vacuum_kPa=float(ing.attrs["vacuum_kPa"]),
        support_span_mm=L, load_span_mm=ls, measured_at=str(config.measured_at),
        window_mm=config.window_mm, plastic_fraction=config.plastic_fraction,
        max_plastic_ratio=config.max_plastic_ratio, mk_window_fraction=config.mk_window_fraction,
        **diag_ld))
    log.info("%s: EI_i = %.4g +- %.2g, EI_p = %.4g +- %.2g N mm^2 (load-displacement)",
             out.attrs["test_id"], ld.EI_i_Nmm2, ld.EI_i_se_Nmm2, ld.EI_p_Nmm2, ld.EI_p_se_Nmm2)
    return write_dataset(out, out_nc, config={"stiffness": config.to_dict()}, inputs=inputs)


def table_ii(stiffness_files: Iterable) -> pd.DataFrame:
    """Campaign Table II: per nominal vacuum [kPa], mean and std over repeats of EI_i, EI_p
    [N mm^2] from both sources (only fits with status OK), and the number of tests.

    Columns: ``n_tests``, then ``EI_{i,p,p_secant}_{ld,mk}_mean_Nmm2`` (p: tangent reading,
    p_secant: secant at the end of loading), ``..._std_Nmm2`` (sample std,
    ddof=1; NaN for a single test) and ``..._n`` (OK fits). Index ``vacuum_kPa``, ascending.
    """
    rows = []
    for f in stiffness_files:
        with open_stage_file(f, "stiffness") as ds:
            row = {"test_id": str(ds.attrs["test_id"]),
                   "vacuum_kPa": round(float(ds.attrs["vacuum_kPa"]), 1)}
            for src in _SOURCES:
                for reg, status in TABLE_II_READINGS.items():
                    name = f"EI_{reg}_{src}_Nmm2"
                    v = float(ds[name]) if name in ds else np.nan
                    okv = int(ds[f"status_{status}_{src}"]) == Status.OK and np.isfinite(v)
                    row[f"EI_{reg}_{src}"] = v if okv else np.nan
        rows.append(row)
    cols = [f"EI_{reg}_{src}" for src in _SOURCES for reg in TABLE_II_READINGS]
    if not rows:
        return pd.DataFrame(columns=["n_tests"] + [f"{c}_{s}" for c in cols for s in
                                                   ("mean_Nmm2", "std_Nmm2", "n")])
    df = pd.DataFrame(rows)
    g = df.groupby("vacuum_kPa")
    table = pd.DataFrame({"n_tests": g.size()})
    for c in cols:
        table[f"{c}_mean_Nmm2"] = g[c].mean()
        table[f"{c}_std_Nmm2"] = g[c].std(ddof=1)
        table[f"{c}_n"] = g[c].count()
    return table.sort_index()
