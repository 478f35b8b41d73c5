"""Strain and profiles stages (docs/design.md §4.4; paper Sec. II.B, Figs. 6-7).

``run_strain``: ``results/dic/<test>.nc`` -> ``results/strain/<test>.nc`` (image frame).
``run_profiles``: strain + DIC + ingest -> ``results/profiles/<test>.nc`` (specimen frame,
dims ``(frame, height)`` and ``(frame,)``, plus virtual extensometers on ``(frame, gauge)``)
and the Figs. 6-7 style PNGs.
"""
from __future__ import annotations

import json
import logging
from itertools import chain
from pathlib import Path

import numpy as np
import xarray as xr
from tqdm import tqdm

from vppdic import units
from vppdic.config import StrainConfig
from vppdic.io import write_dataset
from vppdic.io.framestream import write_frame_blocks
from vppdic.io.provenance import atomic_path, provenance_attrs
from vppdic.io.stage_files import (check_output_folder, check_output_path, load_stage_file,
                                    open_stage_file)
from vppdic.mechanics.fourpoint import moment_constant_region, shear_span_mm
from vppdic.status import Status, flag_attrs
from vppdic.strain import profiles as pr
from vppdic.strain.extensometer import (GaugeLine, clip_to_grid, default_lines, line_strain,
                                        relative_error)
from vppdic.strain.field import strain_field
from vppdic.strain.frames import mask_off_face, to_specimen_frame

log = logging.getLogger(__name__)

__all__ = ["run_strain", "run_profiles", "compute_profiles"]


def _as_sequence(ds: xr.Dataset) -> xr.Dataset:
    key = "u" if "u" in ds else "exx"
    return ds if "frame" in ds[key].dims else ds.expand_dims(frame=[0])


def run_strain(dic_nc, out_nc, *, config: StrainConfig, ingest_nc=None,
               frames_per_chunk: int = 16) -> Path:
    """Strain field of every DIC frame (local affine fit, :func:`strain_field`).

    With ``ingest_nc`` (manifest height and origin) and ``config.mask_edge_subsets``, DIC
    points whose subset crosses the beam face edge are masked first (:func:`mask_off_face`).
    Frames are read, processed and written ``frames_per_chunk`` at a time
    (:func:`vppdic.io.framestream.write_frame_blocks`), so memory does not grow with the
    number of frames of a camera-scale sequence.
    """
    check_output_path(out_nc, [dic_nc, ingest_nc], kind="strain")
    face = None
    inputs = [dic_nc]
    if ingest_nc is not None and config.mask_edge_subsets:
        with open_stage_file(ingest_nc, "ingest") as g:
            a = dict(g.attrs)
        face = dict(height_mm=float(a["height_mm"]), pixel_size_mm=float(a["pixel_size_mm"]),
                    origin_y_px=float(a["origin_y_px"]))
        inputs.append(ingest_nc)
    with open_stage_file(dic_nc, "dic") as src:
        src = _as_sequence(src)
        n = src.sizes["frame"]
        log.info("strain of %s: %s points x %d frames", dic_nc, src.sizes["y"] * src.sizes["x"], n)
        keep = [k for k in ("u", "v", "status", "subset_px") if k in src]

        def blocks():
            for start in tqdm(range(0, n, frames_per_chunk), desc="strain", unit="chunk",
                              disable=None):
                dic = src[keep].isel(frame=slice(start, start + frames_per_chunk)).load()
                dic.attrs = dict(src.attrs)
                if face is not None:
                    dic = mask_off_face(dic, **face)
                part = strain_field(dic, window=config.window_points, measure=config.measure,
                                    min_valid_fraction=config.min_valid_fraction)
                part["valid"] = part["valid"].astype(np.int16)
                for name in ("centroid_dx", "centroid_dy"):
                    part[name] = part[name].astype(np.float32)
                part.attrs.update({k: dic.attrs[k] for k in ("edge_rows_masked",)
                                   if k in dic.attrs})
                yield part

        parts = blocks()
        first = next(parts)  # the field's attributes are known after the first block
        attrs = dict(first.attrs)
        for key in ("test_id", "step_px", "shape_function"):
            if key in src.attrs:
                attrs.setdefault(key, src.attrs[key])
        attrs.update(provenance_attrs({"strain": config.to_dict()}, inputs))
        times = src["frame_time_s"].values if "frame_time_s" in src else None
        with atomic_path(out_nc) as tmp:
            write_frame_blocks(tmp, chain([first], parts), frames=src["frame"].values,
                               attrs=attrs, frame_time_s=times)
    return Path(out_nc)


def _gauge_lines(manifest: dict, height_mm: float) -> list[GaugeLine]:
    vg = manifest.get("video_gauge") or {}
    lines = vg.get("lines") or []
    if not lines:
        return default_lines(height_mm)
    return [GaugeLine(str(ln["name"]), float(ln["y_mm"]), float(ln["x_from_mm"]),
                      float(ln["x_to_mm"]), ln.get("column")) for ln in lines]


def _video_gauge(manifest: dict, test_folder: str | None):
    """The video-gauge export as a DataFrame (time_s + one column per line), or None."""
    vg = manifest.get("video_gauge") or {}
    if not vg.get("file") or not test_folder:
        return None, None
    path = Path(test_folder) / vg["file"]
    if not path.exists():
        log.warning("video-gauge file %s named in the manifest is missing", path)
        return None, None
    from vppdic.io.videogauge import read_video_gauge
    return read_video_gauge(path, vg), path


def compute_profiles(strain: xr.Dataset, dic: xr.Dataset, *, height_mm: float,
                     pixel_size_mm: float, origin_x_px: float, origin_y_px: float,
                     config: StrainConfig, lines: list[GaugeLine] | None = None,
                     clip_lines: bool = True) -> xr.Dataset:
    """Profiles, neutral axis, curvature, fibre strains, thinning and virtual extensometers.

    No I/O. ``strain``/``dic`` on ``(frame, y, x)``. With ``config.mask_edge_subsets`` the DIC
    points whose subset crosses the beam face edge are not used (as in :func:`run_strain`
    given the ingest file). See :mod:`vppdic.strain.profiles` for
    definitions; profile rows are sorted by height (bottom first). The profile fit places each
    row at its band-mean window-centroid height (exact for edge rows with half windows).
    """
    conv = dict(pixel_size_mm=pixel_size_mm, origin_x_px=origin_x_px, origin_y_px=origin_y_px)
    sp = to_specimen_frame(_as_sequence(strain), **conv)
    dic = _as_sequence(dic)
    if config.mask_edge_subsets:
        dic = mask_off_face(dic, height_mm=height_mm, pixel_size_mm=pixel_size_mm,
                            origin_y_px=origin_y_px)
    if "status" in dic:
        dic = dic.assign(u=dic.u.where(dic.status == Status.OK),
                         v=dic.v.where(dic.status == Status.OK))
    dsp = to_specimen_frame(dic[["u", "v"]], **conv)
    order = np.argsort(sp.y.values)
    sp, dsp = sp.isel(y=order), dsp.isel(y=order)
    Y, X = sp.y.values, sp.x.values
    band = config.band_mm
    exx_m, exx_s, n = pr.band_profiles(sp.exx.values, X, band)
    eyy_m, eyy_s, _ = pr.band_profiles(sp.eyy.values, X, band)
    cy = pr.band_profiles(sp.centroid_dy.values, X, band)[0]
    y_eff = Y[None, :] + np.where(np.isfinite(cy), cy, 0.0)
    fit = pr.fit_profile(y_eff, exx_m, n, correlated_rows=float(config.window_points))
    na, na_std, na_status = pr.neutral_axis(fit, height_mm, flat_sigma=config.flat_sigma,
                                            min_slope_per_mm=config.min_slope_per_mm)
    top, bottom = pr.fibre_strains(fit, height_mm)
    cols = np.abs(dsp.x.values) <= 0.5 * band + 1e-9
    thin_e, y_top, y_bot = pr.thinning_from_edges(dsp.v.values[..., cols], Y, height_mm)
    thin_i = pr.thinning_from_integral(y_eff, eyy_m, height_mm)
    frames = sp.frame.values

    def fvar(a, u, name):
        return xr.DataArray(np.asarray(a, float), dims=("frame",), attrs={"units": u, "long_name": name})

    def pvar(a, name):
        return xr.DataArray(a, dims=("frame", "height"),
                            attrs={"units": units.DIMENSIONLESS, "long_name": name})

    out = xr.Dataset(
        {"exx_profile": pvar(exx_m, f"band mean of exx over |X| <= {band / 2} mm"),
         "eyy_profile": pvar(eyy_m, f"band mean of eyy over |X| <= {band / 2} mm"),
         "exx_std": pvar(exx_s, "std of exx over the band"),
         "eyy_std": pvar(eyy_s, "std of eyy over the band"),
         "profile_height_mm": xr.DataArray(y_eff, dims=("frame", "height"), attrs={
             "units": units.MILLIMETRE, "long_name": "height the row's band-mean strain belongs "
             "to (window centroid; differs from height only in the rows within half a window "
             "of an edge or hole)"}),
         "profile_points": xr.DataArray(n.astype(np.int32), dims=("frame", "height"), attrs={
             "units": units.DIMENSIONLESS, "long_name": "valid strain points per row in the band"}),
         "neutral_axis_mm": fvar(na, units.MILLIMETRE, "neutral-axis height (zero of the linear "
                                                       "fit of exx(Y)), up from mid-height"),
         "neutral_axis_std_mm": fvar(na_std, units.MILLIMETRE, "neutral-axis standard uncertainty"),
         "neutral_axis_status": xr.DataArray(na_status, dims=("frame",), attrs=flag_attrs()),
         "curvature_per_mm": fvar(-fit["slope"], units.PER_MM, "curvature kappa = -d(exx)/dY"),
         "curvature_std_per_mm": fvar(np.sqrt(fit["var_slope"]), units.PER_MM,
                                      "curvature standard uncertainty"),
         "top_strain": fvar(top, units.DIMENSIONLESS, "axial strain at Y = +h/2 (fit extrapolated)"),
         "bottom_strain": fvar(bottom, units.DIMENSIONLESS,
                               "axial strain at Y = -h/2 (fit extrapolated)"),
         "profile_rows": xr.DataArray(fit["rows"].astype(np.int32), dims=("frame",), attrs={
             "units": units.DIMENSIONLESS, "long_name": "profile rows used by the linear fit"}),
         "thinning_edges_mm": fvar(thin_e, units.MILLIMETRE, "thinning h0 - h from the V of the "
                                   "outermost rows extrapolated to +-h/2, positive = thinner"),
         "thinning_integral_mm": fvar(thin_i, units.MILLIMETRE, "thinning h0 - h = -integral of "
                                      "eyy over the height, positive = thinner"),
         "thinning_difference_mm": fvar(thin_e - thin_i, units.MILLIMETRE,
                                        "thinning_edges_mm - thinning_integral_mm"),
         "edge_row_top_mm": fvar(y_top, units.MILLIMETRE, "height of the top valid row"),
         "edge_row_bottom_mm": fvar(y_bot, units.MILLIMETRE, "height of the bottom valid row")},
        coords={"frame": ("frame", frames, {"units": units.DIMENSIONLESS,
                                             "long_name": "frame index"}),
                "height": ("height", Y, {
            "units": units.MILLIMETRE, "long_name": "specimen Y up from mid-height"})})
    lines = lines if lines is not None else default_lines(height_mm)
    if clip_lines:
        lines = _clip_lines(lines, dsp)
    gs = np.stack([line_strain(g, dsp.u.values, dsp.v.values, dsp.x.values, dsp.y.values)
                   for g in lines], axis=1) if lines else np.zeros((frames.size, 0))
    out = out.assign_coords(
        gauge=("gauge", [g.name for g in lines]),
        gauge_y_mm=("gauge", [g.y_mm for g in lines], {"units": units.MILLIMETRE,
                                                        "long_name": "gauge line height"}),
        gauge_x_from_mm=("gauge", [g.x_from_mm for g in lines], {"units": units.MILLIMETRE,
                                                                 "long_name": "gauge start X (clipped to the DIC grid)"}),
        gauge_x_to_mm=("gauge", [g.x_to_mm for g in lines], {"units": units.MILLIMETRE,
                                                             "long_name": "gauge end X (clipped to the DIC grid)"}))
    out["gauge_strain"] = xr.DataArray(gs, dims=("frame", "gauge"), attrs={
        "units": units.DIMENSIONLESS,
        "long_name": "virtual extensometer engineering strain (L - L0)/L0 from the DIC"})
    out.attrs.update({
        "band_mm": float(band), "window_points": int(config.window_points),
        "vsg_px": float(strain.attrs.get("vsg_px", np.nan)), "measure": str(strain.attrs.get(
            "measure", config.measure)), "height_mm": float(height_mm),
        "pixel_size_mm": float(pixel_size_mm), "origin_x_px": float(origin_x_px),
        "origin_y_px": float(origin_y_px), "flat_sigma": float(config.flat_sigma),
        "min_slope_per_mm": float(config.min_slope_per_mm),
        "edges": "beam edges at Y = +-height_mm/2 about specimen_origin_px (mid-height); "
                 "fibre strains extrapolate the linear exx fit; thinning_edges extrapolates the "
                 "outermost rows' V (quadratic over 5 rows), thinning_integral extends eyy "
                 "linearly (3 rows) to the edges",
    })
    return out


def _clip_line(line: GaugeLine, dsp: xr.Dataset) -> GaugeLine:
    """Clip a gauge line to the columns valid in every frame on the rows around its height
    (less one grid step), so the tracked end points stay inside the measured field."""
    y = dsp.y.values
    j = int(np.argmin(np.abs(y - line.y_mm)))
    rows = [r for r in (j - 1, j, j + 1) if 0 <= r < y.size]
    ok = np.isfinite(dsp.v.values[:, rows, :]).all(axis=(0, 1))
    ok &= np.isfinite(dsp.u.values[:, rows, :]).all(axis=(0, 1))
    if ok.sum() < 4:
        return line
    x = dsp.x.values[ok]
    c = 0.5 * (line.x_from_mm + line.x_to_mm)
    if not x.min() < c < x.max():
        return line
    return clip_to_grid(line, x, margin_points=1)


def _clip_lines(lines: list[GaugeLine], dsp: xr.Dataset) -> list[GaugeLine]:
    clipped = [_clip_line(g, dsp) for g in lines]
    for g, c in zip(lines, clipped):
        if c != g:
            log.warning("gauge line %s shortened to X in [%.2f, %.2f] mm to fit the DIC grid",
                        g.name, c.x_from_mm, c.x_to_mm)
    return clipped


def _clip_lines_lazy(lines: list[GaugeLine], dic: xr.Dataset, conv: dict) -> list[GaugeLine]:
    """:func:`_clip_lines` reading only the DIC rows around the gauge heights (all frames)."""
    if not lines:
        return lines
    y_mm = -(dic.y.values - conv["origin_y_px"]) * conv["pixel_size_mm"]
    idx = set()
    for g in lines:
        j = int(np.argmin(np.abs(y_mm - g.y_mm)))
        idx.update(r for r in (j - 1, j, j + 1) if 0 <= r < y_mm.size)
    keep = [k for k in ("u", "v", "status") if k in dic]
    sub = dic[keep].isel(y=sorted(idx)).load()
    if "status" in sub:
        sub = sub.assign(u=sub.u.where(sub.status == Status.OK), v=sub.v.where(sub.status == Status.OK))
    dsp = to_specimen_frame(sub[["u", "v"]], **conv)
    return _clip_lines(lines, dsp.isel(y=np.argsort(dsp.y.values)))


def _frame_log(ingest: xr.Dataset, frames: np.ndarray, name: str) -> np.ndarray:
    if name not in ingest:
        return np.full(frames.size, np.nan)
    vals = np.asarray(ingest[name].values, float)
    idx = np.asarray(frames, int)
    if idx.size and (idx.min() < 0 or idx.max() >= vals.size):
        raise ValueError(f"DIC frame numbers {idx.min()}..{idx.max()} do not index the "
                         f"{vals.size} ingested frames; re-run the dic stage")
    return vals[idx]


def run_profiles(strain_nc, dic_nc, ingest_nc, out_nc, *, config: StrainConfig,
                 figures_dir=None, test_id: str | None = None,
                 frames_per_chunk: int = 32) -> Path:
    """Midspan kinematics of one test -> ``results/profiles/<test>.nc`` (+ figures).

    Frames are read ``frames_per_chunk`` at a time (gauge lines are clipped once, from the DIC
    rows around their heights over all frames), so memory stays bounded on long sequences.
    Figures (when ``figures_dir`` is given): ``<test_id>_strain_maps.png`` and
    ``<test_id>_profiles.png``; ``test_id`` defaults to the ingest file's ``test_id``.
    """
    check_output_path(out_nc, [strain_nc, dic_nc, ingest_nc], kind="profiles")
    if figures_dir is not None:
        check_output_folder(figures_dir, [ingest_nc])
    ingest = load_stage_file(ingest_nc, "ingest")
    a = ingest.attrs
    manifest = json.loads(a.get("manifest_json", "{}"))
    height = float(a["height_mm"])
    conv = dict(pixel_size_mm=float(a["pixel_size_mm"]), origin_x_px=float(a["origin_x_px"]),
                origin_y_px=float(a["origin_y_px"]))
    lines = _gauge_lines(manifest, height)
    with open_stage_file(strain_nc, "strain") as s_file, \
            open_stage_file(dic_nc, "dic") as d_file:
        strain, dic = _as_sequence(s_file), _as_sequence(d_file)
        clipped = _clip_lines_lazy(lines, dic, conv)
        keep_s = [k for k in ("exx", "eyy", "exy", "valid", "status", "centroid_dy") if k in strain]
        keep_d = [k for k in ("u", "v", "status", "subset_px") if k in dic]
        parts = []
        n = strain.sizes["frame"]
        for start in tqdm(range(0, n, frames_per_chunk), desc="profiles", unit="chunk",
                          disable=None):
            sl = slice(start, start + frames_per_chunk)
            sc = strain[keep_s].isel(frame=sl).load()
            dc = dic[keep_d].isel(frame=sl).load()
            sc.attrs, dc.attrs = dict(strain.attrs), dict(dic.attrs)
            parts.append(compute_profiles(sc, dc, height_mm=height, config=config,
                                          lines=clipped, clip_lines=False, **conv))
        out = parts[0] if len(parts) == 1 else xr.concat(
            parts, dim="frame", data_vars="minimal", coords="minimal", compat="override")
        out, inputs = _finish_profiles(out, ingest, manifest, lines, a, strain_nc, dic_nc,
                                       ingest_nc, out_nc, test_id)
        path = write_dataset(out, out_nc, config={"strain": config.to_dict()}, inputs=inputs)
        if figures_dir is not None:
            from vppdic.report.kinematics_figures import write_kinematics_figures
            write_kinematics_figures(strain, out, figures_dir, test_id=out.attrs["test_id"], **conv)
    return path


def _finish_profiles(out, ingest, manifest, lines, a, strain_nc, dic_nc, ingest_nc, out_nc,
                     test_id):
    """Load, moment, times and the video-gauge comparison of a profiles Dataset; returns it
    with the list of input files read."""
    frames = out.frame.values
    load = _frame_log(ingest, frames, "frame_load_N")
    out["frame_load_N"] = ("frame", load, {"units": units.NEWTON, "long_name": "load at the frame"})
    out["frame_displacement_mm"] = ("frame", _frame_log(ingest, frames, "frame_displacement_mm"),
                                    {"units": units.MILLIMETRE, "long_name": "crosshead "
                                     "displacement at the frame"})
    times = _frame_log(ingest, frames, "frame_time_s")
    out["frame_time_s"] = ("frame", times, {"units": units.SECOND, "long_name": "frame time"})
    a_mm = shear_span_mm(float(a["support_span_mm"]), float(a["load_span_mm"]))
    out["moment_Nmm"] = ("frame", moment_constant_region(load, a_mm), {
        "units": units.N_MM, "long_name": "moment in the constant region M = P a / 2"})
    inputs = [strain_nc, dic_nc, ingest_nc]
    vg, vg_path = _video_gauge(manifest, a.get("test_folder"))
    if vg is not None:
        inputs.append(vg_path)
        ref = np.stack([np.interp(times, vg["time_s"].to_numpy(), vg[g.name].to_numpy(),
                                  left=np.nan, right=np.nan) for g in lines], axis=1)
        rel = np.empty_like(ref)
        summary = []
        for j in range(len(lines)):
            rel[:, j], m = relative_error(out["gauge_strain"].values[:, j], ref[:, j])
            summary.append(m)
        out["videogauge_strain"] = (("frame", "gauge"), ref, {
            "units": units.DIMENSIONLESS, "long_name": "video-gauge strain at the frame times"})
        out["gauge_relative_error"] = (("frame", "gauge"), rel, {
            "units": units.DIMENSIONLESS,
            "long_name": "(DIC - video gauge) / video gauge, where |video gauge| >= 1e-3"})
        out["gauge_median_abs_relative_error"] = ("gauge", np.array(summary), {
            "units": units.DIMENSIONLESS, "long_name": "median |relative error| over frames"})
    out.attrs["test_id"] = str(test_id or a.get("test_id", Path(out_nc).stem))
    return out, inputs
