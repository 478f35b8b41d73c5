"""``strain_field``: the Dataset face of :mod:`vppdic.strain.fit` (no file I/O)."""
from __future__ import annotations

import logging
import math

import numpy as np
import xarray as xr

from vppdic import units
from vppdic.strain.options import StrainMeasure, StrainOptions
from vppdic.status import Status, flag_attrs
from vppdic.strain.fit import (displacement_gradients, status_of_points, strain_from_gradients,
                               vsg_px)

log = logging.getLogger(__name__)

__all__ = ["grid_step", "strain_field"]


def grid_step(coord: np.ndarray, name: str) -> float:
    """Uniform spacing of a grid coordinate [px]; ValueError if it is not uniform."""
    c = np.asarray(coord, dtype=float)
    if c.size < 2:
        raise ValueError(f"displacement coordinate {name!r} needs at least 2 points, got {c.size}")
    d = np.diff(c)
    step = float(np.median(d))
    if step <= 0 or not np.allclose(d, step, rtol=1e-6, atol=1e-9):
        raise ValueError(f"displacement coordinate {name!r} must be uniformly increasing "
                         f"(a regular DIC grid); got steps {np.unique(d)[:5]}")
    return step


def strain_field(displacement: xr.Dataset, *, window: int = StrainOptions.window_points,
                 measure: StrainMeasure | str = StrainOptions.measure,
                 min_valid_fraction: float = StrainOptions.min_valid_fraction) -> xr.Dataset:
    """Strain of a DIC displacement Dataset by local least-squares affine fits.

    Parameters
    ----------
    displacement : xarray.Dataset
        ``u``, ``v`` [px] on dims ``(..., "y", "x")`` with pixel coordinates ``y``, ``x`` (the
        output of :func:`vppdic.dic.correlate`, or a sequence on ``("frame", "y", "x")``); an
        optional ``status`` variable excludes non-OK points.
    window : int
        Grid points along each edge of the square fitting window, odd (N x N; paper: 9).
    measure : StrainMeasure or str
        ``"small"`` or ``"green-lagrange"``.
    min_valid_fraction : float
        A window with fewer than ``min_valid_fraction * window**2`` valid points, or with
        collinear valid points, gives NaN + ``TOO_FEW_POINTS``.

    Returns
    -------
    xarray.Dataset
        On the same grid: ``exx``, ``eyy``, ``exy`` [1] (image frame: x along columns, y along
        rows (down); exy is the tensor shear), ``valid`` (valid points in the window),
        ``status`` (a point whose own displacement is invalid keeps NaN with its DIC flag,
        MASKED if it had none), ``centroid_dx``/``centroid_dy`` [px] (offset of each window's
        valid-point centroid from its grid point: 0 for a full window; at the ROI edge or
        beside a hole the fitted strain is the strain at that centroid, which the profile fit
        uses as the row's true position). Attrs: ``window_points``, ``vsg_px`` = (window - 1)
        * step + subset, ``measure``, ``min_valid_fraction``, ``step_px``.

    References
    ----------
    "Flexural Models for Vacuum-Packed Particles as a Variable-Stiffness Mechanism in Smart
    Structures", Sec. II.B and Table III (strain window, virtual strain gauge);
    docs/design.md §4.4.
    """
    for name in ("u", "v"):
        if name not in displacement:
            raise ValueError(f"displacement Dataset lacks {name!r}; pass the output of "
                             "vppdic.dic.correlate (u, v in px on dims ('y', 'x'))")
    u_da = displacement["u"]
    if u_da.dims[-2:] != ("y", "x"):
        raise ValueError(f"displacement u must end with dims ('y', 'x'), got {u_da.dims}")
    if window < 3 or window % 2 == 0:
        raise ValueError(f"window must be an odd number of points >= 3 (paper: 9), got {window}")
    if not 0 < min_valid_fraction <= 1:
        raise ValueError(f"min_valid_fraction must be in (0, 1], got {min_valid_fraction}")
    measure = StrainMeasure(measure)
    v_da = displacement["v"].transpose(*u_da.dims)
    step_x = grid_step(displacement["x"].values, "x")
    step_y = grid_step(displacement["y"].values, "y")

    u = np.array(u_da.values, dtype=float)
    v = np.array(v_da.values, dtype=float)
    dic_status = None
    if "status" in displacement:
        dic_status = displacement["status"].transpose(*u_da.dims).values
        bad = dic_status != Status.OK
        u[bad] = np.nan
        v[bad] = np.nan
    point_valid = np.isfinite(u) & np.isfinite(v)
    min_valid = math.ceil(min_valid_fraction * window * window - 1e-9)
    ny, nx = u.shape[-2:]
    if min(window, ny) * min(window, nx) < min_valid:
        raise ValueError(f"strain window of {window} x {window} points needs {min_valid} valid "
                         f"points (min_valid_fraction {min_valid_fraction}), but the DIC grid "
                         f"has only {ny} x {nx} points, so no window could hold them and every "
                         f"strain would be NaN; use a smaller window (strain.window_points)")
    fit = displacement_gradients(u, v, step_x=step_x, step_y=step_y, window=window,
                                 min_valid=min_valid)
    exx, eyy, exy = strain_from_gradients(fit.ux, fit.uy, fit.vx, fit.vy, measure)
    ok, count, cx, cy = fit.ok, fit.count, fit.centroid_dx, fit.centroid_dy
    good = ok & point_valid
    for a in (exx, eyy, exy):
        a[~good] = np.nan
    status = status_of_points(point_valid, ok, dic_status)

    subset = displacement.attrs.get("subset_px")
    step_px = step_x if step_x == step_y else float("nan")
    vsg = vsg_px(window, step_x, float(subset)) if subset is not None else float("nan")
    if subset is None:
        log.warning("displacement has no subset_px attr: vsg_px is NaN")
    dims = u_da.dims
    coords = {k: c for k, c in displacement.coords.items() if set(c.dims) <= set(dims)}
    name = "green-lagrange" if measure is StrainMeasure.GREEN_LAGRANGE else "small"

    def var(a, long_name):
        return xr.DataArray(a, dims=dims, attrs={"units": units.DIMENSIONLESS,
                                                  "long_name": f"{long_name} ({name} strain, "
                                                               "image frame)"})

    ds = xr.Dataset(
        {"exx": var(exx, "normal strain along image x (columns)"),
         "eyy": var(eyy, "normal strain along image y (rows, down)"),
         "exy": var(exy, "tensor shear strain in the image frame"),
         "valid": xr.DataArray(count, dims=dims, attrs={
             "units": units.DIMENSIONLESS, "long_name": "valid displacement points in the window"}),
         "status": xr.DataArray(status, dims=dims, attrs=flag_attrs()),
         "centroid_dx": xr.DataArray(np.where(good, cx, np.nan), dims=dims, attrs={
             "units": units.PIXEL, "long_name": "image-x offset of the window's valid-point "
                                               "centroid from the grid point"}),
         "centroid_dy": xr.DataArray(np.where(good, cy, np.nan), dims=dims, attrs={
             "units": units.PIXEL, "long_name": "image-y offset of the window's valid-point "
                                               "centroid from the grid point"})},
        coords=coords)
    ds.attrs.update({
        "window_points": int(window), "vsg_px": float(vsg), "measure": name,
        "min_valid_fraction": float(min_valid_fraction), "min_valid_points": int(min_valid),
        "step_px": float(step_px), "step_x_px": float(step_x), "step_y_px": float(step_y),
        "subset_px": float(subset) if subset is not None else float("nan"),
        "method": "local least-squares affine fit of u, v over window x window points",
    })
    for key in ("pixel_size_mm", "origin_x_px", "origin_y_px"):
        if key in displacement.attrs:
            ds.attrs[key] = displacement.attrs[key]
    return ds
