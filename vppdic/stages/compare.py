"""Compare stage: vppdic's DIC against DaVis's own DIC result of the same test.

``results/dic/<test>.nc`` + ``results/ingest/<test>.nc`` + the test folder's DaVis ``.vc7``
fields (manifest ``davis_vectors``) -> ``results/compare/<test>.nc`` and
``results/figures/<test>_compare.png``. DaVis field k belongs to frame
``davis_vectors.first_frame + k``; each field is interpolated bilinearly onto vppdic's grid of
frame-0 subset centres (:mod:`vppdic.compare.fields`) and the difference
``d = vppdic - DaVis`` is written in px and mm with, per frame, its RMS, bias (mean) and the
fraction of vppdic's grid compared. This is how a lab checks vppdic against the commercial
result it already has.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from vppdic.compare.fields import frame_stats, interpolate_onto
from vppdic.io import davis, sha256_file, write_dataset
from vppdic.io.stage_files import check_output_path, load_stage_file
from vppdic.status import Status

log = logging.getLogger(__name__)

__all__ = ["compare_fields", "run_compare"]


def _var(dims, values, units: str, long_name: str) -> xr.Variable:
    return xr.Variable(dims, values, {"units": units, "long_name": long_name})


def compare_fields(dic: xr.Dataset, refs: list[davis.DavisVectors], frames: list[int], *,
                   pixel_size_mm: float) -> xr.Dataset:
    """Difference ``vppdic - reference`` of the DIC frames ``frames`` (one per ref field).

    ``dic`` holds ``u, v`` [px] on dims (frame, y, x) (and optionally ``status``: points not OK
    are not compared). Returns dims (frame, y, x) and per-frame statistics (module docstring).
    """
    if len(refs) != len(frames):
        raise ValueError(f"compare_fields: {len(refs)} reference fields for {len(frames)} frames")
    n_dic = dic.sizes["frame"]
    x, y = dic["x"].values.astype(float), dic["y"].values.astype(float)
    shape = (len(frames), y.size, x.size)
    du, dv = np.full(shape, np.nan), np.full(shape, np.nan)
    ru, rv = np.full(shape, np.nan), np.full(shape, np.nan)
    stats = []
    for k, (ref, f) in enumerate(zip(refs, frames)):
        if not 0 <= f < n_dic:
            raise ValueError(f"{ref.path}: belongs to frame {f} (davis_vectors.first_frame + "
                             f"{k}) but the DIC result has frames 0..{n_dic - 1}; expected at "
                             f"most {n_dic} vector fields, or a smaller first_frame")
        u = dic["u"].values[f].astype(float)
        v = dic["v"].values[f].astype(float)
        if "status" in dic:
            bad = dic["status"].values[f] != int(Status.OK)
            u, v = np.where(bad, np.nan, u), np.where(bad, np.nan, v)
        ru[k] = interpolate_onto(ref.x_px, ref.y_px, ref.u_px, x, y)
        rv[k] = interpolate_onto(ref.x_px, ref.y_px, ref.v_px, x, y)
        du[k], dv[k] = u - ru[k], v - rv[k]
        stats.append(frame_stats(du[k], dv[k]))
    p = float(pixel_size_mm)
    fyx = ("frame", "y", "x")

    def col(name):
        return np.array([getattr(s, name) for s in stats], dtype=float)

    data = {
        "du_px": _var(fyx, du, "px", "u difference vppdic - DaVis (image columns)"),
        "dv_px": _var(fyx, dv, "px", "v difference vppdic - DaVis (image rows, down)"),
        "du_mm": _var(fyx, du * p, "mm", "u difference vppdic - DaVis"),
        "dv_mm": _var(fyx, dv * p, "mm", "v difference vppdic - DaVis"),
        "davis_u_px": _var(fyx, ru, "px", "DaVis u interpolated onto the vppdic grid"),
        "davis_v_px": _var(fyx, rv, "px", "DaVis v interpolated onto the vppdic grid"),
        "n_compared": _var("frame", np.array([s.n_compared for s in stats], dtype=np.int64), "1",
                           "grid points compared (both valid)"),
        "fraction_compared": _var("frame", col("fraction_compared"), "1",
                                  "fraction of the vppdic grid compared"),
    }
    for comp in ("u", "v"):
        for stat, label in (("rms", "RMS"), ("bias", "mean (bias)")):
            vals = col(f"{stat}_{comp}")
            data[f"{stat}_d{comp}_px"] = _var("frame", vals, "px", f"{label} of d{comp}")
            data[f"{stat}_d{comp}_mm"] = _var("frame", vals * p, "mm", f"{label} of d{comp}")
    ds = xr.Dataset(data, coords={"frame": np.asarray(frames, dtype=np.int64),
                                  "y": _var("y", y, "px", "row of the frame-0 subset centre"),
                                  "x": _var("x", x, "px", "column of the frame-0 subset centre")})
    ds.attrs.update({"pixel_size_mm": p, "interpolation": "bilinear (no extrapolation)",
                     "difference": "vppdic - DaVis",
                     "davis_files_json": json.dumps([str(r.path) for r in refs])})
    return ds


def _vector_spec(ingest: xr.Dataset, source: str | Path) -> tuple[Path, dict[str, Any]]:
    manifest = json.loads(ingest.attrs["manifest_json"])
    spec = manifest.get("davis_vectors")
    if not spec:
        raise ValueError(f"{source}: the test's manifest has no davis_vectors; expected the DaVis "
                         f".vc7 fields to compare with (manifest field davis_vectors)")
    return Path(ingest.attrs["test_folder"]), dict(spec)


def run_compare(dic_nc: str | Path, ingest_nc: str | Path, out_nc: str | Path, *,
                figure: str | Path | None = None) -> Path:
    """Compare one test's DIC result with its DaVis vector fields; write ``out_nc`` (+ PNG)."""
    check_output_path(out_nc, [dic_nc, ingest_nc], kind="compare")
    if figure is not None:
        check_output_path(figure, [dic_nc, ingest_nc, out_nc])
    ing = load_stage_file(ingest_nc, "ingest")
    dic = load_stage_file(dic_nc, "dic")
    test_dir, spec = _vector_spec(ing, ingest_nc)
    files = davis.vector_files(test_dir, spec)
    p = float(ing.attrs["pixel_size_mm"])
    refs = [davis.read_vectors(f, pixel_size_mm=p) for f in files]
    first = int(spec.get("first_frame", 0))
    ds = compare_fields(dic, refs, list(range(first, first + len(refs))), pixel_size_mm=p)
    test_id = str(ing.attrs.get("test_id", Path(out_nc).stem))
    ds.attrs["test_id"] = test_id
    inputs = {str(f): sha256_file(f) for f in files}
    inputs.update({str(dic_nc): sha256_file(dic_nc), str(ingest_nc): sha256_file(ingest_nc)})
    write_dataset(ds, out_nc, config={"compare": {"first_frame": first,
                                                  "interpolation": "bilinear"}}, inputs=inputs)
    if figure is not None:
        from vppdic.compare.figure import plot_comparison

        plot_comparison(ds, figure, title=f"{test_id}: vppdic - DaVis")
    log.info("compare %s: %d DaVis fields, median RMS du %.4g px, dv %.4g px", test_id,
             len(refs), np.nanmedian(ds["rms_du_px"]), np.nanmedian(ds["rms_dv_px"]))
    return Path(out_nc)
