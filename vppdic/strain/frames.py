"""The one conversion from the image frame (px, y down) to the specimen frame (mm, y up).

Specimen frame (docs/design.md §3): X along the beam axis from midspan, Y up from mid-height, mm::

    X = (x - x0) p,   Y = -(y - y0) p,   U = u p,   V = -v p

with ``p`` the pixel size [mm/px] and ``(x0, y0)`` the frame-0 pixel of midspan at mid-height.
Strains follow from the chain rule with dX = p dx and dY = -p dy:

    dU/dX = du/dx,  dV/dY = dv/dy,  dU/dY = -du/dy,  dV/dX = -dv/dx

so exx and eyy are unchanged and the shear exy = (dU/dY + dV/dX)/2 changes sign. The same
holds for Green-Lagrange strains (Exx = UX + (UX^2 + VX^2)/2 keeps its value; every term of
Exy has exactly one y-derivative or one V factor pair giving an odd count of sign flips).
Also here: which DIC rows lie on the beam face (:func:`face_rows`, :func:`mask_off_face`).
"""
from __future__ import annotations

import logging

import numpy as np
import xarray as xr

from vppdic import units
from vppdic.status import Status, flag_attrs

__all__ = ["face_rows", "mask_off_face", "pixel_to_specimen", "specimen_to_pixel",
           "to_specimen_frame"]

log = logging.getLogger(__name__)


def _check(pixel_size_mm: float) -> None:
    if not (np.isfinite(pixel_size_mm) and pixel_size_mm > 0):
        raise ValueError(f"pixel_size_mm must be a positive number of mm per px, got "
                         f"{pixel_size_mm}")


def pixel_to_specimen(x_px, y_px, *, pixel_size_mm: float, origin_x_px: float,
                      origin_y_px: float):
    """Image pixel position -> specimen-frame (X, Y) in mm."""
    _check(pixel_size_mm)
    x = (np.asarray(x_px, dtype=float) - origin_x_px) * pixel_size_mm
    y = -(np.asarray(y_px, dtype=float) - origin_y_px) * pixel_size_mm
    return x, y


def specimen_to_pixel(x_mm, y_mm, *, pixel_size_mm: float, origin_x_px: float,
                      origin_y_px: float):
    """Inverse of :func:`pixel_to_specimen`: specimen (X, Y) mm -> image (x, y) px."""
    _check(pixel_size_mm)
    x = np.asarray(x_mm, dtype=float) / pixel_size_mm + origin_x_px
    y = -np.asarray(y_mm, dtype=float) / pixel_size_mm + origin_y_px
    return x, y


def to_specimen_frame(ds: xr.Dataset, *, pixel_size_mm: float, origin_x_px: float,
                      origin_y_px: float) -> xr.Dataset:
    """Convert a displacement and/or strain Dataset on dims (..., "y", "x") [px] to the
    specimen frame.

    Returns a new Dataset with the same dims; coordinates ``x``/``y`` become X/Y in mm (the
    pixel positions are kept as ``x_px``/``y_px``); ``u``, ``v`` [px] become ``u``, ``v``
    [mm] with V = -v p (likewise the window-centroid offsets ``centroid_dx/dy``); ``exx``, ``eyy`` are unchanged and ``exy`` flips sign (see the module
    docstring). Other variables are carried unchanged. Pure: no I/O, input not modified.
    """
    X, Y = pixel_to_specimen(ds["x"].values, ds["y"].values, pixel_size_mm=pixel_size_mm,
                             origin_x_px=origin_x_px, origin_y_px=origin_y_px)
    out = ds.drop_vars(["x", "y"]).copy()
    out = out.assign_coords(
        x=("x", X, {"units": units.MILLIMETRE, "long_name": "specimen X along the beam from midspan"}),
        y=("y", Y, {"units": units.MILLIMETRE, "long_name": "specimen Y up from mid-height"}),
        x_px=("x", np.asarray(ds["x"].values, float), {"units": units.PIXEL,
                                                       "long_name": "image column (frame 0)"}),
        y_px=("y", np.asarray(ds["y"].values, float), {"units": units.PIXEL,
                                                       "long_name": "image row (frame 0)"}))

    def put(name, values, attrs):
        out[name] = (ds[name].dims, np.asarray(values), attrs)

    if "u" in ds:
        put("u", ds["u"].values * pixel_size_mm,
            {"units": units.MILLIMETRE, "long_name": "displacement along specimen X"})
    if "v" in ds:
        put("v", -ds["v"].values * pixel_size_mm,
            {"units": units.MILLIMETRE, "long_name": "displacement along specimen Y (up)"})
    for name, long_name in (("exx", "normal strain along the beam axis X"),
                            ("eyy", "normal strain through the height Y")):
        if name in ds:
            put(name, ds[name].values.copy(), dict(ds[name].attrs, long_name=long_name
                                                   + " (specimen frame)"))
    if "centroid_dx" in ds:
        put("centroid_dx", ds["centroid_dx"].values * pixel_size_mm,
            {"units": units.MILLIMETRE, "long_name": "X offset of the strain window centroid"})
    if "centroid_dy" in ds:
        put("centroid_dy", -ds["centroid_dy"].values * pixel_size_mm,
            {"units": units.MILLIMETRE, "long_name": "Y offset of the strain window centroid"})
    if "exy" in ds:
        put("exy", -ds["exy"].values, dict(ds["exy"].attrs,
                                           long_name="tensor shear strain (specimen frame)"))
    out.attrs.update({"frame": "specimen", "pixel_size_mm": float(pixel_size_mm),
                      "origin_x_px": float(origin_x_px), "origin_y_px": float(origin_y_px)})
    return out


def face_rows(y_px, *, subset_px: float, pixel_size_mm: float, origin_y_px: float,
              height_mm: float) -> np.ndarray:
    """Boolean per grid row: True when a subset centred on that frame-0 row lies wholly on the
    beam face, i.e. ``|Y| + ((subset - 1)/2) p <= h/2`` (outermost pixel centres) with the edges at Y = +-h/2 about the
    mid-height origin (manifest ``height_mm``, ``specimen_origin_px``). Subsets that straddle
    the edge see the background, whose motion biases V at the edge rows (measured: +0.007 mm
    of apparent thinning on a camera-scale synthetic beam)."""
    _check(pixel_size_mm)
    Y = -(np.asarray(y_px, dtype=float) - origin_y_px) * pixel_size_mm
    return np.abs(Y) + 0.5 * (subset_px - 1) * pixel_size_mm <= 0.5 * height_mm + 1e-9


def mask_off_face(dic: xr.Dataset, *, height_mm: float, pixel_size_mm: float,
                  origin_y_px: float) -> xr.Dataset:
    """Flag MASKED (and NaN) the DIC points whose subset crosses the beam face edges
    (:func:`face_rows`). Uses the per-point ``subset_px`` variable when
    the DIC shrank its subsets at the faces, else the ``subset_px`` attr."""
    if "subset_px" in dic.data_vars:  # per point: |Y| + (size - 1) p / 2 beyond h / 2
        size, Y = dic["subset_px"].fillna(0.0), -(dic.y - origin_y_px) * pixel_size_mm
        off = (np.abs(Y) + 0.5 * (size - 1) * pixel_size_mm > 0.5 * height_mm + 1e-9) & (size > 0)
        n_off = int(off.any(dim=[d for d in off.dims if d != "y"]).sum())
    else:
        subset = dic.attrs.get("subset_px")
        if subset is None:
            log.warning("DIC result has no subset_px attr: edge subsets are not masked")
            return dic
        rows = face_rows(dic.y.values, subset_px=float(subset), pixel_size_mm=pixel_size_mm,
                         origin_y_px=origin_y_px, height_mm=height_mm)
        if rows.all():
            return dic
        off = xr.DataArray(~rows, dims=("y",), coords={"y": dic.y})
        n_off = int((~rows).sum())
    out = dic.copy()
    out["u"] = dic.u.where(~off)
    out["v"] = dic.v.where(~off)
    status = dic["status"] if "status" in dic else xr.zeros_like(dic.u, dtype=np.uint8)
    out["status"] = xr.where(off & (status == Status.OK), np.uint8(Status.MASKED),
                             status).astype(np.uint8).transpose(*dic.u.dims)
    out["status"].attrs = flag_attrs()
    for name in out.coords:  # xr.where drops the coordinates' units
        out[name].attrs = dict(dic[name].attrs)
    out.attrs["edge_rows_masked"] = n_off
    return out
