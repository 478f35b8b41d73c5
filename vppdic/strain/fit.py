"""Strain from a displacement grid by a local least-squares affine (plane) fit (docs/design.md §4.4).

Each point's strain comes from fitting ``u = a + b dx + c dy`` (and the same for ``v``) to the
valid points of the ``window x window`` neighbourhood centred on it, with ``dx, dy`` the offsets
from the centre in px. The normal equations of every point need only *masked moment sums*
(sums of ``w``, ``w dx``, ``w dy``, ``w dx^2``, ``w dx dy``, ``w dy^2``, ``w u``, ``w u dx``,
``w u dy`` over the window, ``w`` = 1 for a valid point, 0 otherwise). Each such sum is a
separable correlation of the grid with ``1``, ``k`` or ``k^2`` along x and y (``k`` = offsets),
so the whole field costs a handful of 1-D correlations (:func:`scipy.ndimage.correlate1d`),
never a loop per point. Points outside the grid count as invalid (zero padding), so a window
at the ROI edge uses only the valid points it covers.

The per-point 3x3 system is reduced by centring on the window's valid centroid to a 2x2 system
for the gradient ``[b, c]``, solved in closed form vectorised over all points.

The paper's DIC reports strain from a 9x9 window over 8 px steps of 25 px subsets: virtual
strain gauge VSG = (9 - 1) * 8 + 25 = 89 px (Table III, iDICs VSG definition).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import ndimage

from vppdic.strain.options import StrainMeasure, StrainOptions
from vppdic.status import Status

__all__ = ["PlaneFit", "StrainComponents", "displacement_gradients", "strain_from_gradients",
           "vsg_px"]


class PlaneFit(NamedTuple):
    """Result of :func:`displacement_gradients`; arrays of the grid's shape."""

    ux: np.ndarray  #: du/dx [1]
    uy: np.ndarray  #: du/dy [1]
    vx: np.ndarray  #: dv/dx [1]
    vy: np.ndarray  #: dv/dy [1]
    count: np.ndarray  #: valid displacement points in each window (int32)
    ok: np.ndarray  #: window had ``min_valid`` points, not all on one line (bool)
    centroid_dx: np.ndarray  #: x offset of the window's valid-point centroid [px] (NaN if empty)
    centroid_dy: np.ndarray  #: y offset of the window's valid-point centroid [px] (NaN if empty)


class StrainComponents(NamedTuple):
    """In-plane strain tensor components [1]; ``exy`` is the tensor (half engineering) shear."""

    exx: np.ndarray
    eyy: np.ndarray
    exy: np.ndarray


def vsg_px(window: int, step_px: float, subset_px: float) -> float:
    """Virtual strain gauge size (window - 1) * step + subset [px]."""
    return (window - 1) * step_px + subset_px


def _corr(a: np.ndarray, kernel: np.ndarray, axis: int) -> np.ndarray:
    return ndimage.correlate1d(a, kernel, axis=axis, mode="constant", cval=0.0)


def displacement_gradients(u: np.ndarray, v: np.ndarray, *, step_x: float, step_y: float,
                           window: int = StrainOptions.window_points,
                           min_valid: int | None = None) -> PlaneFit:
    """Gradients ``ux, uy, vx, vy`` of a gridded displacement by local plane fits.

    Parameters
    ----------
    u, v : ndarray, shape (..., ny, nx)
        Displacement along image x (columns) and y (rows) [px]; NaN marks invalid points.
    step_x, step_y : float
        Grid spacing along columns and rows [px].
    window : int
        Grid points along each edge of the square fitting window, odd (N x N; paper: 9).
    min_valid : int, optional
        Minimum count of valid points in a window (default: half the window, rounded up;
        never fewer than 3).

    Returns
    -------
    PlaneFit
        ``ux, uy, vx, vy`` [1], NaN where ``ok`` is False; ``count`` of valid points per
        window; ``ok``, the windows that met ``min_valid`` and are not degenerate (valid points
        not all on one line); ``centroid_dx, centroid_dy`` [px], the offset of each window's
        valid-point centroid from its grid point: a plane fitted over an asymmetric window
        (ROI edge, hole) measures the gradient of a curved field at that centroid. Exact (to
        rounding) for any affine field.

    References
    ----------
    Virtual strain gauge of the paper's Table III (9 x 9 points, 8 px step, 25 px subsets);
    docs/design.md §4.4.
    """
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    if u.shape != v.shape or u.ndim < 2:
        raise ValueError(f"u and v must share a shape (..., y, x); got {u.shape} and {v.shape}")
    if window < 3 or window % 2 == 0:
        raise ValueError(f"window must be an odd number of points >= 3, got {window}")
    if not (step_x > 0 and step_y > 0):
        raise ValueError(f"step_x and step_y must be > 0 px, got {step_x}, {step_y}")
    if min_valid is None:
        min_valid = (window * window + 1) // 2
    min_valid = max(int(min_valid), 3)
    ax_y, ax_x = u.ndim - 2, u.ndim - 1
    half = window // 2
    idx = np.arange(-half, half + 1, dtype=float)
    one = np.ones(window)
    kx, ky = idx * step_x, idx * step_y

    w = (np.isfinite(u) & np.isfinite(v)).astype(float)
    uw = np.where(w > 0, u, 0.0)
    vw = np.where(w > 0, v, 0.0)

    # moments of the weights: separable products (y kernel) x (x kernel)
    w_y1 = _corr(w, one, ax_y)
    w_yk = _corr(w, ky, ax_y)
    w_yk2 = _corr(w, ky * ky, ax_y)
    n = _corr(w_y1, one, ax_x)
    sx = _corr(w_y1, kx, ax_x)
    sxx = _corr(w_y1, kx * kx, ax_x)
    sy = _corr(w_yk, one, ax_x)
    sxy = _corr(w_yk, kx, ax_x)
    syy = _corr(w_yk2, one, ax_x)

    with np.errstate(invalid="ignore", divide="ignore"):
        nz = np.where(n > 0, n, 1.0)
        mx, my = sx / nz, sy / nz
        cxx = sxx - sx * mx
        cyy = syy - sy * my
        cxy = sxy - sx * my
        det = cxx * cyy - cxy * cxy
        scale = (window * window) * (half * step_x) ** 2 * (half * step_y) ** 2
        ok = (n >= min_valid) & (det > 1e-9 * scale)
        inv_det = np.where(ok, 1.0 / np.where(ok, det, 1.0), np.nan)

        out = []
        for f in (uw, vw):
            f_y1 = _corr(f, one, ax_y)
            s0 = _corr(f_y1, one, ax_x)
            sfx = _corr(f_y1, kx, ax_x) - s0 * mx
            sfy = _corr(_corr(f, ky, ax_y), one, ax_x) - s0 * my
            gx = (cyy * sfx - cxy * sfy) * inv_det
            gy = (cxx * sfy - cxy * sfx) * inv_det
            out.extend((gx, gy))
    ux, uy, vx, vy = out
    count = np.rint(n).astype(np.int32)
    return PlaneFit(ux, uy, vx, vy, count, ok, np.where(n > 0, mx, np.nan),
                    np.where(n > 0, my, np.nan))


def strain_from_gradients(ux, uy, vx, vy,
                          measure: StrainMeasure | str = StrainMeasure.SMALL) -> StrainComponents:
    """In-plane strain tensor components ``(exx, eyy, exy)`` from displacement gradients.

    ``exy`` is the tensor shear strain (half the engineering shear). ``small``:
    ``exx = ux, eyy = vy, exy = (uy + vx)/2``. ``green-lagrange``:
    ``Exx = ux + (ux^2 + vx^2)/2``, ``Eyy = vy + (uy^2 + vy^2)/2``,
    ``Exy = (uy + vx + ux uy + vx vy)/2``.
    """
    measure = StrainMeasure(measure)
    if measure is StrainMeasure.SMALL:
        return StrainComponents(ux, vy, 0.5 * (uy + vx))
    exx = ux + 0.5 * (ux * ux + vx * vx)
    eyy = vy + 0.5 * (uy * uy + vy * vy)
    exy = 0.5 * (uy + vx + ux * uy + vx * vy)
    return StrainComponents(exx, eyy, exy)


def status_of_points(point_valid: np.ndarray, window_ok: np.ndarray,
                     dic_status: np.ndarray | None = None) -> np.ndarray:
    """Status per strain point: the DIC flag where the point itself failed, MASKED for a NaN
    point with an OK DIC flag, TOO_FEW_POINTS where the window fit was impossible, else OK."""
    status = np.full(point_valid.shape, Status.OK, dtype=np.uint8)
    status[~window_ok] = Status.TOO_FEW_POINTS
    bad_point = ~point_valid
    if dic_status is not None:
        ds = np.asarray(dic_status, dtype=np.uint8)
        carried = np.where(ds != Status.OK, ds, np.uint8(Status.MASKED))
        status[bad_point] = carried[bad_point]
    else:
        status[bad_point] = Status.MASKED
    return status
